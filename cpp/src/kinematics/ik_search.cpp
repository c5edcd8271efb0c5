// The IK of a 6R arm whose axes 2 and 3 are parallel and whose axes 5 and 6 meet, with no closed
// form (robot.hpp, IkFamily::kSearchTwoIntersecting): a one-dimensional search on joint 1 with the
// other five joints from geometric subproblems, the approach of Elias & Wen, "IK-Geo: Unified
// robot inverse kinematics using subproblem decomposition" (arXiv 2211.05737), worked out here
// for this pair of axes.
//
// The arm as product of exponentials at theta = 0 (canonical D-H angles): joint i turns about the
// line (h_i, p_i), the z axis of frame i-1 through its origin, and T(theta) = G1 ... G6 T(0) with
// G_i the rigid motion about that line. W0, frame 5's origin at theta = 0, lies on axes 5 and 6,
// so G5 and G6 leave it where it is: for the pose F, E = F T(0)^-1 = G1 ... G6 carries W0 to
// W = E W0, and axis 6 to z6 = R_E h6. Given theta1:
//  1. W1 = G1^-1 W must equal G2 G3 G4 W0. G2 and G3 turn about lines parallel to h2 and so keep
//     every point's component along h2: h2 . G4 W0 = h2 . W1, a circle (about axis 4) meeting a
//     plane, two theta4 (subproblem 4).
//  2. X = G4 W0 then moves in the plane normal to h2: its distance from axis 2 after G3 must be
//     W1's (subproblem 3), two theta3, and theta2 turns the one onto the other (subproblem 1).
//  3. Joint 5 turns about h5 and so keeps the angle between h5 and axis 6: the one equation left,
//     e(theta1) = (R1 R23 R4 h5) . z6 - h5 . h6 = 0 on each of the four branches of 1 and 2.
// e and its slope are sampled on kSamples angles theta1 around the circle on all four
// sub-branches. Between two neighbours where both subproblems are met, a sign change is one root
// (regula falsi, bracketed), and e turning back towards 0 (the slopes at the two ends say so, and
// the tangents there allow it to reach 0) is searched for its extreme: two roots when it crosses 0,
// a double (tangential) root when it touches it. Where a subproblem's cosine passes +-1 its two
// solutions meet (a fold): there the sub-branch joins its partner and e is steep, like the square
// root of the distance to the fold, so a root can lie between the fold and the last sample before
// it with no sign change between samples; a subproblem can also lose or gain its solutions twice
// between two samples (a gap or an island of solutions narrower than the samples). Both lost
// configurations, so each fold is found (a sign change of the subproblem's slack 1 - |cosine|, or
// its extreme across 0 between samples of one sign) and each piece between folds on which both
// subproblems are met is sampled again, evenly in the square root of the distance to its folds,
// where e is smooth. theta5 and theta6 follow from the orientation (subproblem 1 twice). Every
// solution then takes up to kSearchNewtonSteps Newton steps on the whole pose (the search assumes
// axes 2 and 3 exactly parallel, the table only to 1e-9) and is kept when it meets the pose to
// kSearchResidual; duplicates (every angle within kSameSolution) are merged.
//
// The branches of ik.hpp: a general 6R arm has up to 16 solutions, the branch arrays 8. Slot
// b = 4 * (theta4 root) + 2 * (theta3 root) + (e falling through the root): on a branch whose e
// has two roots on the circle (the common case) one rises and one falls, so a slot follows its
// solution as the pose moves, until two roots meet (a singular pose). A slot claimed by several
// solutions keeps the one nearest the reference (without one: nearest 0, the joints' distance
// wrapped to (-pi, pi]); the others fill the free slots in the same order, and what is left is not
// returned (search_ik_solutions has them all). No singularity flags are set.
#include "kinematics/ik_search.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "bezga/core/math.hpp"
#include "kinematics/ik_shared.hpp"

namespace bezga {
namespace {

using SearchVec = Eigen::Vector3d;
using SearchMat = Eigen::Matrix3d;

constexpr int kSamples = 360;             // theta1 every degree
constexpr int kRootSteps = 100;           // regula falsi's bound (it takes about 10)
constexpr double kRootBracket = 1e-15;    // rad
constexpr double kSlopeStep = 1e-7;       // rad: e's slope from the difference over this step
constexpr int kFoldSamples = 16;          // the piece beside a fold, evenly in the root of the distance
constexpr int kGoldenSteps = 48;          // a local minimum's search, to about 1e-12 rad
constexpr int kSearchNewtonSteps = 4;     // on the whole pose, from the search's solution
constexpr double kSameSolution = 1e-6;    // rad: two solutions this close in every joint are one
constexpr double kInfeasible = 1e-6;      // how far a subproblem's cosine may pass 1 and count as met
constexpr int kSubBranches = 4;           // 2 theta4 x 2 theta3
constexpr int kSignChangeSplits = 4;      // a sign change's interval searched again in this many parts
constexpr double kFoldSlopeStep = 1e-12;  // rad: e's slope at a fold, where e turns within 1e-7 rad

double search_wrapped(double angle) { return wrap_angle(angle); }

// The arm's joint lines at theta = 0, and what the search needs from them.
struct ZeroChain {
  std::array<SearchVec, kJoints> h, p;  // axis i + 1: direction, a point on it
  SearchVec wrist;                      // W0: where axes 5 and 6 meet
  Pose flange_inverse;                  // T(0)^-1
};

ZeroChain zero_chain(const DHTable& dh) {
  ZeroChain z;
  Pose t = Pose::Identity();
  for (int i = 0; i < kJoints; ++i) {
    z.h[i] = t.block<3, 1>(0, 2);
    z.p[i] = t.block<3, 1>(0, 3);
    t = t * dh_transform(0, dh.d[i], dh.a[i], dh.alpha[i]);
    if (i == 4) z.wrist = t.block<3, 1>(0, 3);
  }
  z.flange_inverse = rigid_inverse(t);
  return z;
}

// cos and sin of atan2(b, a) + sign * acos(x), x clamped to [-1, 1], without trigonometry, given
// rho = |(a, b)|. `excess` is how far |x| passed 1.
struct Root {
  double c, s, excess;
};
Root circle_root(double a, double b, double rho, double x, int sign) {
  const double excess = std::max(0.0, std::abs(x) - 1);
  x = std::max(-1.0, std::min(1.0, x));
  const double cp = rho > 0 ? a / rho : 1, sp = rho > 0 ? b / rho : 0, sq = std::sqrt(std::max(0.0, 1 - x * x));
  const double ss = sign > 0 ? sq : -sq;  // sin of the acos term, signed
  return {cp * x - sp * ss, sp * x + cp * ss, excess};
}

// The pose's constants: W and z6 in frame 0, E's rotation.
struct Target {
  SearchVec w, z6;
  SearchMat r;
  Pose flange;
};

// Joints 2-4 on sub-branch k at theta1 = (c1, s1), and e there.
struct Remainder {
  double c4, s4, c23, s23, c3, s3, c2, s2;
  double e;
  double slack4, slack3;  // 1 - |cosine| of subproblems 4 and 3: negative where one has no solution
  bool met;               // both subproblems met within kInfeasible
};

class Search {
 public:
  Search(const DHTable& dh, const Pose& flange) : dh_(dh), z_(zero_chain(dh)) {
    const Pose e = flange * z_.flange_inverse;
    t_.r = e.topLeftCorner<3, 3>();
    t_.w = t_.r * z_.wrist + e.topRightCorner<3, 1>();
    t_.z6 = t_.r * z_.h[5];
    t_.flange = flange;
    h56_ = z_.h[4].dot(z_.h[5]);
    const SearchVec &h1 = z_.h[0], &h2 = z_.h[1], &h4 = z_.h[3], &h5 = z_.h[4];
    const SearchVec u = z_.wrist - z_.p[3];
    const SearchVec d = z_.p[2] - z_.p[1];
    d_perp_ = d - h2.dot(d) * h2;
    n_perp_ = d_perp_.cross(h2);
    const double hu = h4.dot(u);
    a4_ = h2.dot(u - hu * h4), b4_ = h2.dot(h4.cross(u)), c4_ = hu * h2.dot(h4);
    rho4_ = std::sqrt(a4_ * a4_ + b4_ * b4_);
    // W and z6 turned back by joint 1 (Rodrigues), as fixed vectors times c1 and s1.
    v_ = t_.w - z_.p[0], hv_ = h1.cross(v_), dv_ = h1.dot(v_);
    hz_ = h1.cross(t_.z6), dz_ = h1.dot(t_.z6);
    // X = G4 W0 - p3 = x0 + c4 xc + s4 xs, and its part normal to h2.
    const auto perp = [&](const SearchVec& a) -> SearchVec { return a - h2.dot(a) * h2; };
    x_perp0_ = perp(z_.p[3] - z_.p[2] + hu * h4), x_perpc_ = perp(u - hu * h4), x_perps_ = perp(h4.cross(u));
    // R4 h5 = c4 (h5 - (h4 . h5) h4) + s4 (h4 x h5) + (h4 . h5) h4.
    h5c_ = h5 - h4.dot(h5) * h4, h5s_ = h4.cross(h5), h5_0_ = h4.dot(h5) * h4;
  }

  // Sub-branches k_begin to k_end - 1 (k = 2 * theta4 root + theta3 root) at theta1, into out[k].
  // The rotations are written out with their sines and cosines, so that a sample costs one sin
  // and cos and a few dot products per sub-branch.
  void evaluate(double theta1, int k_begin, int k_end, Remainder* out) const {
    const SearchVec &h1 = z_.h[0], &h2 = z_.h[1];
    const double c1 = std::cos(theta1), s1 = std::sin(theta1);
    const SearchVec w1 = z_.p[0] + c1 * v_ - s1 * hv_ + ((1 - c1) * dv_) * h1;
    const SearchVec z61 = c1 * t_.z6 - s1 * hz_ + ((1 - c1) * dz_) * h1;
    // 1. theta4: h2 . (p4 + R4 u) = h2 . W1.
    const double x4 = (h2.dot(w1 - z_.p[3]) - c4_) / rho4_;
    const SearchVec w_rel = w1 - z_.p[1];
    const SearchVec w_perp = w_rel - h2.dot(w_rel) * h2;
    const SearchVec m = w_perp.cross(h2), z61_h2 = z61.cross(h2);
    const double dw = d_perp_.dot(w_perp), dm = d_perp_.dot(m), hz61 = h2.dot(z61);
    const double k3_part = 0.5 * (w_perp.squaredNorm() - d_perp_.squaredNorm());
    for (int i4 = k_begin / 2; i4 <= (k_end - 1) / 2; ++i4) {
      const Root r4 = circle_root(a4_, b4_, rho4_, x4, i4 == 0 ? 1 : -1);
      const SearchVec x_perp = x_perp0_ + r4.c * x_perpc_ + r4.s * x_perps_;
      const SearchVec hx = h2.cross(x_perp);
      // 2. theta3: |d + R3 x| = |W1 - p2| in the plane normal to h2.
      const double a3 = d_perp_.dot(x_perp), b3 = n_perp_.dot(x_perp);
      const double k3 = k3_part - 0.5 * x_perp.squaredNorm();
      const double rho3 = std::sqrt(a3 * a3 + b3 * b3);
      const double x3 = k3 / rho3;
      // y = d + R3 x: its dot and cross with w_perp, and e's parts, as c3 and s3 times these.
      const double xw = x_perp.dot(w_perp), hw = hx.dot(w_perp), xm = x_perp.dot(m), hm = hx.dot(m);
      const SearchVec h5_after4 = r4.c * h5c_ + r4.s * h5s_ + h5_0_;
      const double e_c = h5_after4.dot(z61), e_s = h5_after4.dot(z61_h2), e_0 = h2.dot(h5_after4) * hz61;
      for (int k = std::max(k_begin, 2 * i4); k < std::min(k_end, 2 * i4 + 2); ++k) {
        const Root r3 = circle_root(a3, b3, rho3, x3, k % 2 == 0 ? 1 : -1);
        const double yc = dw + r3.c * xw + r3.s * hw, ys = dm + r3.c * xm + r3.s * hm;
        const double yn = std::sqrt(yc * yc + ys * ys);
        Remainder& r = out[k];
        r.c4 = r4.c, r.s4 = r4.s, r.c3 = r3.c, r.s3 = r3.s;
        r.c2 = yn > 0 ? yc / yn : 1, r.s2 = yn > 0 ? ys / yn : 0;
        r.c23 = r.c2 * r.c3 - r.s2 * r.s3, r.s23 = r.s2 * r.c3 + r.c2 * r.s3;
        r.e = r.c23 * e_c + r.s23 * e_s + (1 - r.c23) * e_0 - h56_;
        r.slack4 = 1 - std::abs(x4), r.slack3 = 1 - std::abs(x3);
        r.met = r4.excess <= kInfeasible && r3.excess <= kInfeasible;
      }
    }
  }

  Remainder evaluate(double theta1, int k) const {
    Remainder r[kSubBranches];
    evaluate(theta1, k, k + 1, r);
    return r[k];
  }

  double error(double theta1, int k) const { return evaluate(theta1, k).e; }

  // The whole solution at a root theta1 of sub-branch k, polished; false when it misses the pose.
  bool finish(double theta1, int k, int slot, SearchSolution& out) const {
    const Remainder r = evaluate(theta1, k);
    const SearchVec &h1 = z_.h[0], &h2 = z_.h[1], &h4 = z_.h[3], &h5 = z_.h[4], &h6 = z_.h[5];
    Vector6d theta;
    theta[0] = theta1;
    theta[1] = std::atan2(r.s2, r.c2);
    theta[2] = std::atan2(r.s3, r.c3);
    theta[3] = std::atan2(r.s4, r.c4);
    const SearchMat r04 = Eigen::AngleAxisd(theta1, h1).toRotationMatrix() *
                          Eigen::AngleAxisd(theta[1] + theta[2], h2).toRotationMatrix() *
                          Eigen::AngleAxisd(theta[3], h4).toRotationMatrix();
    // theta5 turns h6 about h5 onto R04^T z6; theta6 turns about h6 what is left of R_E.
    const SearchVec v = r04.transpose() * t_.z6;
    const SearchVec a = h6 - h5.dot(h6) * h5, b = v - h5.dot(v) * h5;
    theta[4] = std::atan2(h5.dot(a.cross(b)), a.dot(b));
    const SearchMat r6 = (r04 * Eigen::AngleAxisd(theta[4], h5).toRotationMatrix()).transpose() * t_.r;
    const SearchVec x = h6.unitOrthogonal(), y = r6 * x;
    theta[5] = std::atan2(h6.dot(x.cross(y)), x.dot(y));
    for (int j = 0; j < kJoints; ++j) theta[j] = search_wrapped(theta[j]);
    double residual = pose_error(theta);
    for (int step = 0; step < kSearchNewtonSteps && residual > 1e-14; ++step) {
      Vector6d next = theta;
      if (!newton_step(next)) break;
      const double e = pose_error(next);
      if (!(e < residual)) break;
      theta = next, residual = e;
    }
    if (!(residual <= kSearchResidual)) return false;
    for (int j = 0; j < kJoints; ++j) theta[j] = search_wrapped(theta[j]);
    out.theta = theta, out.slot = slot, out.residual = residual;
    return true;
  }

 private:
  std::array<Pose, kJoints + 1> frames(const Vector6d& theta) const {
    std::array<Pose, kJoints + 1> f;
    f[0] = Pose::Identity();
    for (int j = 0; j < kJoints; ++j) f[j + 1] = f[j] * dh_transform(theta[j], dh_.d[j], dh_.a[j], dh_.alpha[j]);
    return f;
  }

  // Position error and rotation vector of target * fk^-1 (in frame 0).
  Vector6d twist_error(const Pose& fk) const {
    Vector6d e;
    e.head<3>() = t_.flange.topRightCorner<3, 1>() - fk.topRightCorner<3, 1>();
    const Eigen::AngleAxisd aa(SearchMat(t_.flange.topLeftCorner<3, 3>() * fk.topLeftCorner<3, 3>().transpose()));
    e.tail<3>() = aa.angle() * aa.axis();
    return e;
  }

  double pose_error(const Vector6d& theta) const {
    const Vector6d e = twist_error(frames(theta)[kJoints]);
    return e.head<3>().norm() + e.tail<3>().norm();
  }

  bool newton_step(Vector6d& theta) const {
    const auto f = frames(theta);
    const SearchVec p = f[kJoints].topRightCorner<3, 1>();
    Eigen::Matrix<double, 6, 6> j;
    for (int i = 0; i < kJoints; ++i) {
      const SearchVec z = f[i].block<3, 1>(0, 2), o = f[i].block<3, 1>(0, 3);
      j.block<3, 1>(0, i) = z.cross(p - o);
      j.block<3, 1>(3, i) = z;
    }
    const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(j);
    if (!lu.isInvertible()) return false;
    theta += lu.solve(twist_error(f[kJoints]));
    return theta.allFinite();
  }

  const DHTable& dh_;
  ZeroChain z_;
  Target t_;
  double h56_ = 0;
  SearchVec d_perp_, n_perp_;                   // p3 - p2 normal to h2, and that times h2
  double a4_ = 0, b4_ = 0, c4_ = 0, rho4_ = 0;  // subproblem 4's circle: a cos + b sin = x rho + c
  SearchVec v_, hv_, hz_;                       // W - p1, h1 x (W - p1), h1 x z6
  double dv_ = 0, dz_ = 0;                      // h1 . (W - p1), h1 . z6
  SearchVec x_perp0_, x_perpc_, x_perps_;       // X normal to h2: x0 + c4 xc + s4 xs
  SearchVec h5c_, h5s_, h5_0_;                  // R4 h5 = c4 h5c + s4 h5s + h5_0
};

double joint_distance(const Vector6d& a, const Vector6d& b) {
  double d = 0;
  for (int j = 0; j < kJoints; ++j) d = std::max(d, std::abs(search_wrapped(a[j] - b[j])));
  return d;
}

// Whether a smooth function, of one sign at two neighbouring samples and turning back towards 0
// between them (its slopes say so), can reach 0 there: not when each end's value exceeds twice what
// its slope could take off over the interval (a turning, locally convex piece lies above the
// tangents at its ends).
bool may_reach_zero(double side, double value_a, double slope_a, double value_b, double slope_b, double width) {
  if (!(side * slope_a < 0 && side * slope_b > 0)) return false;
  return side * value_a <= 2 * std::abs(slope_a) * width || side * value_b <= 2 * std::abs(slope_b) * width;
}

// A root of f in [lo, hi], where f changes sign (f_lo, f_hi at the ends): regula falsi with the
// Illinois modification, the bracket kept, to a bracket of about 1e-15 rad. Returns the final
// bracket's end where f has the sign of f_lo when `lo_side`, else the end nearer 0.
template <class F>
double bracketed(const F& f, double lo, double hi, double f_lo, double f_hi, bool lo_side = false) {
  const double sign_lo = f_lo < 0 ? -1 : 1;
  int kept_side = 0;  // the end kept twice in a row has its value halved (Illinois)
  for (int i = 0; i < kRootSteps && hi - lo > kRootBracket; ++i) {
    double x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
    const double v = f(x);
    if (v == 0 && !lo_side) return x;
    if ((v < 0) == (sign_lo < 0) && v != 0) {
      lo = x, f_lo = v;
      if (kept_side == 1) f_hi *= 0.5;
      kept_side = 1;
    } else {
      hi = x, f_hi = v;
      if (kept_side == -1) f_lo *= 0.5;
      kept_side = -1;
    }
  }
  if (lo_side) return lo;
  return std::abs(f_lo) < std::abs(f_hi) ? lo : hi;
}

// The root of e on sub-branch k in [lo, hi], where e changes sign.
double bracketed_root(const Search& s, int k, double lo, double hi, double e_lo, double e_hi) {
  return bracketed([&](double x) { return s.error(x, k); }, lo, hi, e_lo, e_hi);
}

// e and the two subproblems' slacks on sub-branch k at a point of the search, with their slopes.
struct Sample {
  double theta1, e, slope;
  double slack[2], slack_slope[2];  // subproblem 4's, subproblem 3's
  bool met;
};

Sample sample_of(double theta1, const Remainder& r, const Remainder& n, double step) {
  return {theta1,
          r.e,
          (n.e - r.e) / step,
          {r.slack4, r.slack3},
          {(n.slack4 - r.slack4) / step, (n.slack3 - r.slack3) / step},
          r.met};
}

Sample sample_at(const Search& s, int k, double theta1, double step = kSlopeStep) {
  return sample_of(theta1, s.evaluate(theta1, k), s.evaluate(theta1 + step, k), step);
}

double slack_of(const Search& s, int k, int which, double theta1) {
  const Remainder r = s.evaluate(theta1, k);
  return which == 0 ? r.slack4 : r.slack3;
}

// The edge of where a subproblem has a solution between lo and hi, whose slacks have opposite
// signs: bisection, returning the end on the side with a solution.
double fold_between(const Search& s, int k, int which, double lo, double hi, double slack_lo, double slack_hi) {
  const auto slack = [&](double x) { return slack_of(s, k, which, x); };
  if (slack_lo >= 0) return bracketed(slack, lo, hi, slack_lo, slack_hi, true);
  // The side with a solution is hi's: the bracket from hi's end.
  return -bracketed([&](double x) { return slack(-x); }, -hi, -lo, slack_hi, slack_lo, true);
}

// The angles in (a, b) where subproblem `which` gains or loses its solutions (its slack crosses 0):
// one where the slack changes sign, two where it turns back across 0 between two samples of one
// sign (a gap in the subproblem's solutions, or an island of them, narrower than the samples).
void folds_between(const Search& s, int k, int which, const Sample& a, const Sample& b, std::vector<double>& out) {
  const double sa = a.slack[which], sb = b.slack[which];
  if ((sa < 0) != (sb < 0)) {
    out.push_back(fold_between(s, k, which, a.theta1, b.theta1, sa, sb));
    return;
  }
  const double side = sa < 0 ? -1.0 : 1.0;
  if (!may_reach_zero(side, sa, a.slack_slope[which], sb, b.slack_slope[which], b.theta1 - a.theta1)) return;
  double x0 = a.theta1, x1 = b.theta1;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double xa = x1 - g * (x1 - x0), xb = x0 + g * (x1 - x0);
  double fa = side * slack_of(s, k, which, xa), fb = side * slack_of(s, k, which, xb);
  for (int step = 0; step < kGoldenSteps && fa >= 0 && fb >= 0; ++step) {
    if (fa < fb) {
      x1 = xb, xb = xa, fb = fa, xa = x1 - g * (x1 - x0), fa = side * slack_of(s, k, which, xa);
    } else {
      x0 = xa, xa = xb, fa = fb, xb = x0 + g * (x1 - x0), fb = side * slack_of(s, k, which, xb);
    }
  }
  const double xm = fa < fb ? xa : xb, fm = std::min(fa, fb);
  if (!(fm < 0)) return;
  out.push_back(fold_between(s, k, which, a.theta1, xm, sa, side * fm));
  out.push_back(fold_between(s, k, which, xm, b.theta1, side * fm, sb));
}

}  // namespace

std::vector<SearchSolution> search_ik_solutions(const DHTable& dh, const Pose& flange) {
  const Search s(dh, flange);
  std::vector<SearchSolution> found;
  if (!flange.allFinite()) return found;
  const auto keep = [&](double theta1, int k, bool falling) {
    SearchSolution sol;
    if (!s.finish(theta1, k, 4 * (k / 2) + 2 * (k % 2) + (falling ? 1 : 0), sol)) return;
    for (SearchSolution& other : found)
      if (joint_distance(other.theta, sol.theta) < kSameSolution) {
        if (sol.residual < other.residual) other = sol;
        return;
      }
    found.push_back(sol);
  };
  // The roots of e on sub-branch k between two points where both subproblems are met: a sign
  // change is one root; without one, e turning back towards 0 inside (the slopes at the ends say
  // so) is searched for its extreme, which is two roots when it crosses 0 and a double root when
  // it touches it.
  const auto roots_between = [&](int k, const Sample& a, const Sample& b) {
    if (a.e == 0) {
      keep(a.theta1, k, a.slope < 0);
      return;
    }
    if (b.e == 0) return;  // the next interval's
    if ((a.e < 0) != (b.e < 0)) {
      keep(bracketed_root(s, k, a.theta1, b.theta1, a.e, b.e), k, a.e > 0);
      return;
    }
    const double side = a.e > 0 ? 1.0 : -1.0;
    if (!may_reach_zero(side, a.e, a.slope, b.e, b.slope, b.theta1 - a.theta1)) return;
    double x0 = a.theta1, x1 = b.theta1;
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    double xa = x1 - g * (x1 - x0), xb = x0 + g * (x1 - x0);
    double fa = side * s.error(xa, k), fb = side * s.error(xb, k);
    for (int step = 0; step < kGoldenSteps && fa > 0 && fb > 0; ++step) {
      if (fa < fb) {
        x1 = xb, xb = xa, fb = fa, xa = x1 - g * (x1 - x0), fa = side * s.error(xa, k);
      } else {
        x0 = xa, xa = xb, fa = fb, xb = x0 + g * (x1 - x0), fb = side * s.error(xb, k);
      }
    }
    const double xm = fa < fb ? xa : xb, fm = std::min(fa, fb);
    if (fm < 0) {  // two roots: one on each side of the crossing point
      keep(bracketed_root(s, k, a.theta1, xm, a.e, side * fm), k, a.e > 0);
      keep(bracketed_root(s, k, xm, b.theta1, side * fm, b.e), k, a.e < 0);
    } else {
      keep(xm, k, false);  // a double root, if the pose is met there
    }
  };
  // e on every sub-branch at every sample, with its slope.
  const double h = kTwoPi / kSamples;
  std::vector<Sample> samples(static_cast<std::size_t>(kSubBranches) * (kSamples + 1));
  const auto sample = [&](int k, int i) -> Sample& {
    return samples[static_cast<std::size_t>(k) * (kSamples + 1) + i];
  };
  for (int i = 0; i < kSamples; ++i) {
    Remainder r[kSubBranches], n[kSubBranches];
    const double theta1 = -kPi + h * i;
    s.evaluate(theta1, 0, kSubBranches, r);
    s.evaluate(theta1 + kSlopeStep, 0, kSubBranches, n);
    for (int k = 0; k < kSubBranches; ++k) sample(k, i) = sample_of(theta1, r[k], n[k], kSlopeStep);
  }
  std::vector<double> folds;
  for (int k = 0; k < kSubBranches; ++k) {
    sample(k, kSamples) = sample(k, 0);
    sample(k, kSamples).theta1 += kTwoPi;
    for (int i = 0; i < kSamples; ++i) {
      const Sample &a = sample(k, i), &b = sample(k, i + 1);
      folds.clear();
      folds_between(s, k, 0, a, b, folds);
      folds_between(s, k, 1, a, b, folds);
      if (folds.empty()) {
        if (!(a.met && b.met)) continue;
        if ((a.e < 0) == (b.e < 0) || a.e == 0 || b.e == 0) {
          roots_between(k, a, b);
          continue;
        }
        // A sign change is one root or three (e may cross back and forth within one sample):
        // the interval is searched again in parts, each part's roots as above.
        Sample prev = a;
        for (int m = 1; m <= kSignChangeSplits; ++m) {
          const Sample next =
              m < kSignChangeSplits ? sample_at(s, k, a.theta1 + (b.theta1 - a.theta1) * m / kSignChangeSplits) : b;
          roots_between(k, prev, next);
          prev = next;
        }
        continue;
      }
      // A subproblem's two solutions meet at a fold, where e is steep (a square root of the
      // distance to it) and may cross 0 right beside it: each piece between folds on which both
      // subproblems are met is sampled evenly in that square root towards its folds.
      std::sort(folds.begin(), folds.end());
      folds.insert(folds.begin(), a.theta1);
      folds.push_back(b.theta1);
      for (std::size_t j = 0; j + 1 < folds.size(); ++j) {
        const double u = folds[j], v = folds[j + 1];
        if (!(v > u) || !s.evaluate(0.5 * (u + v), k).met) continue;
        const bool fold_u = j > 0, fold_v = j + 2 < folds.size();
        const auto at = [&](double t) {
          if (fold_u && fold_v) return u + (v - u) * 0.5 * (1 - std::cos(kPi * t));
          if (fold_u) return u + (v - u) * t * t;
          return v - (v - u) * (1 - t) * (1 - t);
        };
        // At a fold e's slope is taken over a step far shorter than kSlopeStep: e may turn back
        // within 1e-7 rad of the fold (two roots there), which a longer step would step over.
        Sample prev = fold_u ? sample_at(s, k, u, kFoldSlopeStep) : a;
        for (int m = 1; m <= kFoldSamples; ++m) {
          const Sample next = m < kFoldSamples ? sample_at(s, k, at(static_cast<double>(m) / kFoldSamples))
                              : fold_v         ? sample_at(s, k, v, -kFoldSlopeStep)
                                               : b;
          roots_between(k, prev, next);
          prev = next;
        }
      }
    }
  }
  for (SearchSolution& sol : found) sol.theta[0] = search_wrapped(sol.theta[0]);
  std::sort(found.begin(), found.end(),
            [](const SearchSolution& a, const SearchSolution& b) { return a.theta[0] < b.theta[0]; });
  return found;
}

IkSolution solve_search_ik(const Robot& robot, const Pose& pose, const Vector6d* reference) {
  const DHTable& dh = robot.dh();
  const Joints& sign = robot.signs();
  IkSolution out;
  for (auto& q : out.q) q.setConstant(std::numeric_limits<double>::quiet_NaN());
  const Pose flange = robot.canonical_pose(pose);
  if (!flange.allFinite()) return out;
  const Eigen::Vector3d c = flange.topRightCorner<3, 1>();
  if (!(c.cwiseAbs().maxCoeff() <= robot.geometry().reach_bound + std::abs(dh.d[5]) + std::abs(dh.a[5]))) return out;
  const Vector6d ref = reference ? *reference : Vector6d::Zero();
  const std::vector<SearchSolution> found = search_ik_solutions(dh, flange);
  // User angles, and the order in which solutions claim slots: nearest the reference first.
  std::vector<std::pair<double, Vector6d>> ranked;
  std::vector<int> slots;
  for (const SearchSolution& s : found) {
    Vector6d q;
    for (int j = 0; j < kJoints; ++j) q[j] = search_wrapped(sign[j] * (s.theta[j] - dh.offset[j]));
    ranked.push_back({joint_distance(q, ref), q});
    slots.push_back(s.slot);
  }
  std::vector<int> order(ranked.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return ranked[a].first < ranked[b].first; });
  std::vector<int> left;
  const auto place = [&](int b, const Vector6d& solution) {
    Vector6d q = solution;
    if (reference) q = robot.nearest_alternative(q, ref);
    out.valid[b] = robot.within_limits(q);
    if (!reference) q = in_limit_equivalent(robot, q);
    out.q[b] = q;
    out.reachable[b] = true;
  };
  for (int i : order) {
    if (out.reachable[slots[i]]) {
      left.push_back(i);
      continue;
    }
    place(slots[i], ranked[i].second);
  }
  int b = 0;
  for (int i : left) {
    while (b < kBranches && out.reachable[b]) ++b;
    if (b == kBranches) break;
    place(b, ranked[i].second);
  }
  return out;
}

}  // namespace bezga
