#include "bezga/planning/freedom_genes.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "bezga/kinematics/ik.hpp"

namespace bezga {
namespace {

// [-1, 1] -> itself, reflected beyond: period 4, continuous.
double triangle(double x) {
  const double m = std::fmod(x + 1, 4.0);
  const double r = m < 0 ? m + 4 : m;  // [0, 4)
  return r <= 2 ? r - 1 : 3 - r;
}

bool has_tilt(const Scenario& s) { return s.tilt_tolerance > 0; }

// The angle's range as (mid, half).
std::pair<double, double> angle_range(const Scenario& s) {
  const auto [lo, hi] = *s.free_axis_rotation;
  return {0.5 * (lo + hi), 0.5 * (hi - lo)};
}

}  // namespace

int freedom_gene_count(const Scenario& scenario, int order) {
  if (!has_orientation_freedom(scenario)) return 0;
  return (order + 1) * ((scenario.free_axis_rotation ? 1 : 0) + (has_tilt(scenario) ? 2 : 0));
}

void decode_freedom(const Scenario& s, int order, const double* genes, Points& cp) {
  cp.setZero(order + 1, 3);
  const double* g = genes;
  if (s.free_axis_rotation) {
    const auto [mid, half] = angle_range(s);
    for (int j = 0; j <= order; ++j) cp(j, 0) = mid + half * triangle(*g++ / kFreedomGeneScale);
  }
  if (has_tilt(s))
    for (int j = 0; j <= order; ++j) {
      const double ux = triangle(g[0] / kFreedomGeneScale), uy = triangle(g[1] / kFreedomGeneScale);
      g += 2;
      const double norm = std::hypot(ux, uy);
      if (norm == 0) continue;
      const double scale = std::max(std::abs(ux), std::abs(uy)) / norm * s.tilt_tolerance;
      cp(j, 1) = ux * scale;
      cp(j, 2) = uy * scale;
    }
}

std::vector<double> encode_freedom(const Scenario& s, const Points& cp) {
  std::vector<double> genes;
  const int order = static_cast<int>(cp.rows()) - 1;
  if (s.free_axis_rotation) {
    const auto [mid, half] = angle_range(s);
    for (int j = 0; j <= order; ++j)
      genes.push_back(half > 0 ? kFreedomGeneScale * std::clamp((cp(j, 0) - mid) / half, -1.0, 1.0) : 0.0);
  }
  if (has_tilt(s))
    for (int j = 0; j <= order; ++j) {
      double tx = cp(j, 1), ty = cp(j, 2);
      const double r = std::hypot(tx, ty);
      if (r > s.tilt_tolerance) tx *= s.tilt_tolerance / r, ty *= s.tilt_tolerance / r;
      // The inverse of the square-to-disc map: (tx, ty) / tol * |t| / max(|tx|, |ty|).
      const double m = std::max(std::abs(tx), std::abs(ty));
      const double back = m > 0 ? std::hypot(tx, ty) / m / s.tilt_tolerance : 0.0;
      genes.push_back(kFreedomGeneScale * tx * back);
      genes.push_back(kFreedomGeneScale * ty * back);
    }
  return genes;
}

std::vector<Eigen::Matrix3d> free_rotations(const OrientationPath& nominal, const Points& freedom) {
  const std::size_t n = static_cast<std::size_t>(freedom.rows());
  std::vector<Eigen::Matrix3d> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    out[i] = free_orientation(nominal.at(i, n), freedom(row, 0), freedom(row, 1), freedom(row, 2));
  }
  return out;
}

double best_endpoint_angle(const Robot& robot, const Scenario& s) {
  if (!s.free_axis_rotation) return 0;
  const auto [lo, hi] = *s.free_axis_rotation;
  std::vector<double> candidates;
  if (lo <= 0 && 0 <= hi) candidates.push_back(0.0);
  constexpr int kSteps = 36;
  for (int k = 0; k <= kSteps; ++k) candidates.push_back(lo + (hi - lo) * k / kSteps);
  const auto valid_at = [&](const Eigen::Matrix3d& nominal, const Eigen::Vector3d& p, double angle) {
    Pose pose = Pose::Identity();
    pose.topLeftCorner<3, 3>() = free_orientation(nominal, angle);
    pose.topRightCorner<3, 1>() = p;
    const IkSolution sol = solve_ik(robot, pose);
    int count = 0;
    for (int b = 0; b < kBranches; ++b) count += sol.valid[b] ? 1 : 0;
    return count;
  };
  double best = candidates.front();
  int best_count = -1;
  for (const double a : candidates) {
    const int count = valid_at(tool_rotation(s), s.start, a) + valid_at(goal_rotation(s), s.goal, a);
    if (count > best_count || (count == best_count && std::abs(a) < std::abs(best))) best = a, best_count = count;
  }
  return best;
}

Points seed_freedom(const Robot& robot, const Scenario& s, int order, const Points& polyline, const Points& profile) {
  Points cp = Points::Zero(order + 1, 3);
  const Eigen::Index k = profile.rows();
  if (k >= 2 && polyline.rows() == k) {
    Eigen::VectorXd t(k);
    t[0] = 0;
    for (Eigen::Index i = 1; i < k; ++i) t[i] = t[i - 1] + (polyline.row(i) - polyline.row(i - 1)).norm();
    if (t[k - 1] > 0) {
      t /= t[k - 1];
      const RowMatrixXd b = bernstein_matrix(order, t);
      const Eigen::MatrixXd solved = b.colPivHouseholderQr().solve(Eigen::MatrixXd(profile));
      cp = solved;
      return cp;
    }
  }
  cp.col(0).setConstant(best_endpoint_angle(robot, s));
  return cp;
}

namespace {

// Control points made rising within [0, 1], the ends 0 and 1: each clamped, then no lower than the one before.
void make_rising(Eigen::VectorXd& cp) {
  const Eigen::Index last = cp.size() - 1;
  cp[0] = 0;
  cp[last] = 1;
  for (Eigen::Index j = 1; j < last; ++j) cp[j] = std::clamp(cp[j], cp[j - 1], 1.0);
}

}  // namespace

int fraction_gene_count(int order) { return order; }

void decode_fraction(int order, const double* genes, Eigen::VectorXd& cp) {
  cp.resize(order + 1);
  double total = 0;
  cp[0] = 0;
  for (int j = 1; j <= order; ++j) {
    const double rise = 0.5 * (1 + triangle(genes[j - 1] / kFreedomGeneScale));
    total += rise;
    cp[j] = total;
  }
  if (total > 0)
    for (int j = 1; j < order; ++j) cp[j] /= total;
  else
    for (int j = 1; j < order; ++j) cp[j] = static_cast<double>(j) / order;
  cp[order] = 1;
}

std::vector<double> encode_fraction(const Eigen::VectorXd& control_points) {
  Eigen::VectorXd cp = control_points;
  make_rising(cp);
  const Eigen::Index order = cp.size() - 1;
  double largest = 0;
  for (Eigen::Index j = 1; j <= order; ++j) largest = std::max(largest, cp[j] - cp[j - 1]);
  std::vector<double> genes;
  // The largest rise decodes to 1 (its gene at the scale), the others in proportion: the same
  // control points after the normalisation.
  for (Eigen::Index j = 1; j <= order; ++j)
    genes.push_back(largest > 0 ? kFreedomGeneScale * (2 * (cp[j] - cp[j - 1]) / largest - 1) : 0.0);
  return genes;
}

Eigen::VectorXd seed_fraction(int order, const Points& polyline, const Eigen::VectorXd& fractions) {
  Eigen::VectorXd cp(order + 1);
  for (int j = 0; j <= order; ++j) cp[j] = static_cast<double>(j) / order;
  const Eigen::Index k = fractions.size();
  if (k < 2 || polyline.rows() != k || order < 2) return cp;
  Eigen::VectorXd t(k);
  t[0] = 0;
  for (Eigen::Index i = 1; i < k; ++i) t[i] = t[i - 1] + (polyline.row(i) - polyline.row(i - 1)).norm();
  if (!(t[k - 1] > 0)) return cp;
  t /= t[k - 1];
  // The ends are 0 and 1; the inner control points by least squares on what remains.
  const RowMatrixXd b = bernstein_matrix(order, t);
  const Eigen::MatrixXd inner = b.middleCols(1, order - 1);
  const Eigen::VectorXd rhs = fractions - b.col(order);
  const Eigen::VectorXd solved = inner.colPivHouseholderQr().solve(rhs);
  for (int j = 1; j < order; ++j) cp[j] = solved[j - 1];
  make_rising(cp);
  return cp;
}

AxisTilt largest_axis_tilt(
    const Scenario& scenario,
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor>>& orientations,
    const Eigen::VectorXd& fraction) {
  AxisTilt out;
  const Eigen::Index n = orientations.rows();
  const OrientationPath nominal = orientation_path(scenario);
  const Eigen::Quaterniond q_a(nominal.start()), q_b(nominal.goal());
  const auto nominal_axis = [&](Eigen::Index i) -> Eigen::Vector3d {
    if (fraction.size() == n && !nominal.fixed())
      return q_a.slerp(std::clamp(fraction[i], 0.0, 1.0), q_b).toRotationMatrix().col(2);
    return nominal.at(static_cast<std::size_t>(i), static_cast<std::size_t>(n)).col(2);
  };
  const auto rotation = [&](Eigen::Index i) {
    return Eigen::Matrix3d(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(orientations.row(i).data()));
  };
  const auto angle = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    const double here = angle(rotation(i).col(2), nominal_axis(i));
    if (here > out.largest || out.index < 0) out.largest = here, out.index = static_cast<int>(i);
  }
  return out;
}

}  // namespace bezga
