#include "bezga/robot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "bezga/error.hpp"

namespace bezga {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kStructureTolerance = 1e-9;
constexpr const char* kToleranceText = "1e-09";  // as messages say it (the stream prints 17 digits)

const char* const kJointNumber[kJoints] = {"1", "2", "3", "4", "5", "6"};

std::string field(const char* table, int j) { return detail::concat("robot.", table, "[", j, "] (joint ", kJointNumber[j], ")"); }

// |cos| rather than |sin| - 1: near +-pi/2 the sine is flat, so the latter would let alpha be 4e-5 rad off.
bool is_quarter_turn(double alpha) { return std::abs(std::cos(alpha)) < kStructureTolerance; }

void require_zero(const Joints& values, const char* table, int j, const char* why) {
  if (std::abs(values[j]) > kStructureTolerance)
    throw_invalid(field(table, j), " must be 0 ", why, " (to within the tolerance ", kToleranceText, "), got ", values[j]);
}

Pose dh_transform(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  Pose t;
  t << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,   //
      0, sa, ca, d,                    //
      0, 0, 0, 1;
  return t;
}

void validate(const DHTable& dh, const JointLimits& limits) {
  for (int j = 0; j < kJoints; ++j) {
    const std::pair<const char*, double> entries[] = {{"alpha", dh.alpha[j]}, {"a", dh.a[j]},           {"d", dh.d[j]},
                                                      {"offset", dh.offset[j]}, {"lower", limits.lower[j]}, {"upper", limits.upper[j]}};
    for (const auto& [name, value] : entries)
      if (!std::isfinite(value)) throw_invalid(field(name, j), " must be finite, got ", value);
    for (const auto& [name, value] : {entries[1], entries[2]})
      if (std::abs(value) > kMaxLinkLength)
        throw_invalid(field(name, j), " must be at most ", kMaxLinkLength, " m in magnitude, got ", value);
    if (limits.lower[j] > limits.upper[j])
      throw_invalid(field("lower", j), " = ", limits.lower[j], " is above robot.upper[", j, "] = ", limits.upper[j]);
  }
  // The closed form decouples position (joints 1-3) from orientation (joints 4-6): the last
  // three axes must meet in one point, and joints 2 and 3 must be parallel.
  require_zero(dh.a, "a", 3, "for a spherical wrist");
  require_zero(dh.a, "a", 4, "for a spherical wrist");
  require_zero(dh.d, "d", 4, "for a spherical wrist");
  for (int j : {0, 2, 3, 4})
    if (!is_quarter_turn(dh.alpha[j]))
      throw_invalid(field("alpha", j), " must be +pi/2 or -pi/2 for the closed-form IK (|cos| within the tolerance ",
                    kToleranceText, "), got ", dh.alpha[j]);
  if (std::abs(std::sin(dh.alpha[1])) > kStructureTolerance || std::cos(dh.alpha[1]) < 0)
    throw_invalid(field("alpha", 1), " must be 0 (joints 2 and 3 parallel) for the closed-form IK (|sin| within the tolerance ",
                  kToleranceText, "), got ", dh.alpha[1]);
  if (!(dh.a[1] > kStructureTolerance)) throw_invalid(field("a", 1), " (upper arm length) must be positive: above the tolerance ", kToleranceText,
                  " m, got ", dh.a[1]);
  if (std::hypot(dh.a[2], dh.d[3]) <= kStructureTolerance)
    throw_invalid("robot.a[2] and robot.d[3] (forearm) must not both be 0 (their hypot must be above the tolerance ",
                  kToleranceText, " m), got ", dh.a[2], " and ", dh.d[3]);
}

Robot::Geometry derive_geometry(const DHTable& dh) {
  Robot::Geometry g{};
  g.sigma1 = std::sin(dh.alpha[0]) > 0 ? 1.0 : -1.0;
  g.sigma3 = std::sin(dh.alpha[2]) > 0 ? 1.0 : -1.0;
  g.sigma4 = std::sin(dh.alpha[3]) > 0 ? 1.0 : -1.0;
  g.sigma5 = std::sin(dh.alpha[4]) > 0 ? 1.0 : -1.0;
  g.d1 = dh.d[0];
  g.a1 = dh.a[0];
  g.a2 = dh.a[1];
  g.lateral = dh.d[1] + dh.d[2];
  g.forearm = std::hypot(dh.a[2], dh.d[3]);
  g.forearm_angle = std::atan2(-g.sigma3 * dh.d[3], dh.a[2]);
  // o6 = o5 + R06 * (a6 e_x + d6 (0, sin alpha6, cos alpha6)).
  g.tool_in_wrist = Eigen::Vector3d(dh.a[5], dh.d[5] * std::sin(dh.alpha[5]), dh.d[5] * std::cos(dh.alpha[5]));
  // The wrist centre is at most |d1| + |a1| + |d2 + d3| + a2 + L3 from the base origin.
  g.reach_bound = 2 * (std::abs(g.d1) + std::abs(g.a1) + std::abs(g.lateral) + g.a2 + g.forearm) + 1;
  return g;
}

JointLimits limits_from_degrees(const Joints& lower_deg, const Joints& upper_deg) {
  JointLimits l;
  for (int j = 0; j < kJoints; ++j) {
    l.lower[j] = lower_deg[j] * kPi / 180.0;
    l.upper[j] = upper_deg[j] * kPi / 180.0;
  }
  return l;
}

DHTable paper_table() {
  DHTable dh;
  dh.alpha = {kPi / 2, 0, kPi / 2, -kPi / 2, kPi / 2, 0};
  dh.a = {0.100, 0.300, 0.11136, 0, 0, 0};
  dh.d = {0.370, 0, 0, 0.300, 0, 0.105};
  return dh;
}

// Capsule radii of the presets' links (m): base column and shoulder 0.08, upper arm 0.07,
// elbow housing 0.06, forearm 0.05, wrist 0.04, flange and tool 0.03. About a quarter of each
// link's length, tapering towards the tool as industrial arms of the KR 15 class do; the paper
// arm is about half a KR 15's size, so these are about half a KR 15's casing radii.
constexpr Joints kPresetLinkRadii = {0.08, 0.07, 0.06, 0.05, 0.04, 0.03};

}  // namespace

double wrap_angle(double angle) {
  double y = std::remainder(angle, kTwoPi);  // [-pi, pi]
  if (y <= -kPi) y += kTwoPi;
  return y;
}

Robot::Robot(const DHTable& dh, const JointLimits& limits, std::string name)
    : dh_(dh), limits_(limits), name_(std::move(name)) {
  validate(dh_, limits_);
  geometry_ = derive_geometry(dh_);
}

std::vector<std::string> Robot::preset_names() { return {"paper", "paper-limited"}; }

Robot Robot::preset(const std::string& name) {
  if (name == "paper")
    return Robot(paper_table(), limits_from_degrees({-180, -180, -180, -180, -180, -180}, {180, 180, 180, 180, 180, 180}), name)
        .with_link_radii(kPresetLinkRadii);
  if (name == "paper-limited")
    return Robot(paper_table(), limits_from_degrees({-170, -135, -170, -180, -125, -180}, {170, 35, 155, 180, 125, 180}), name)
        .with_link_radii(kPresetLinkRadii);
  std::string known;
  for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
  throw_invalid("unknown robot preset '", name, "'; known presets: ", known);
}

Robot Robot::with_link_radii(const Joints& radii) const {
  for (int j = 0; j < kJoints; ++j)
    if (!std::isfinite(radii[j]) || radii[j] < 0)
      throw_invalid("robot.link_radii[", j, "] (link ", kJointNumber[j], ") must be finite and at least 0, got ", radii[j]);
  Robot copy = *this;
  copy.link_radii_ = radii;
  return copy;
}

Pose Robot::fk(const Vector6d& q) const { return frames(q)[kJoints]; }

std::array<Pose, kJoints + 1> Robot::frames(const Vector6d& q) const {
  std::array<Pose, kJoints + 1> f;
  f[0].setIdentity();
  for (int j = 0; j < kJoints; ++j) f[j + 1] = f[j] * dh_transform(q[j] + dh_.offset[j], dh_.d[j], dh_.a[j], dh_.alpha[j]);
  return f;
}

void Robot::fk_batch(const double* q, std::size_t n, double* poses) const {
  for (std::size_t i = 0; i < n; ++i) {
    const Pose t = fk(Eigen::Map<const Vector6d>(q + 6 * i));
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(poses + 16 * i) = t;
  }
}

bool Robot::joint_within_limits(int j, double angle) const {
  const double lo = limits_.lower[j] - kLimitTolerance, hi = limits_.upper[j] + kLimitTolerance;
  if (angle >= lo && angle <= hi) return true;
  // The smallest alternative angle + 2*pi*k at or above the lower limit.
  const double lifted = angle + kTwoPi * std::ceil((lo - angle) / kTwoPi);
  return lifted <= hi;
}

bool Robot::within_limits(const Vector6d& q) const {
  for (int j = 0; j < kJoints; ++j)
    if (!joint_within_limits(j, q[j])) return false;
  return true;
}

Vector6d Robot::nearest_alternative(const Vector6d& q, const Vector6d& reference) const {
  Vector6d out = q;
  for (int j = 0; j < kJoints; ++j) {
    if (!std::isfinite(q[j])) continue;
    const double lo = limits_.lower[j] - kLimitTolerance, hi = limits_.upper[j] + kLimitTolerance;
    const double k_min = std::ceil((lo - q[j]) / kTwoPi), k_max = std::floor((hi - q[j]) / kTwoPi);
    if (k_min > k_max) continue;  // no alternative within limits
    const double k = std::min(k_max, std::max(k_min, std::round((reference[j] - q[j]) / kTwoPi)));
    out[j] = q[j] + kTwoPi * k;
  }
  return out;
}

Eigen::Vector3d Robot::wrist_center(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& position) const {
  return position - rotation * geometry_.tool_in_wrist;
}

double Robot::reach_excess(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& position) const {
  const Geometry& g = geometry_;
  const Eigen::Vector3d c = wrist_center(rotation, position);
  // hypot, not a sum of squares: a far point's excess is large, not infinite.
  const double rho = std::hypot(c.x(), c.y());
  const double k = std::abs(g.lateral);
  // Outside the lateral cylinder around the base axis: no theta1 at all.
  if (rho < k) return k - rho;
  const double inplane = std::sqrt(rho - k) * std::sqrt(rho + k);
  double best = std::numeric_limits<double>::infinity();
  for (double reach_out : {inplane, -inplane}) {  // front and back shoulder
    const double r = std::hypot(reach_out - g.a1, c.z() - g.d1);
    const double outer = g.a2 + g.forearm, inner = std::abs(g.a2 - g.forearm);
    best = std::min(best, std::max({0.0, r - outer, inner - r}));
  }
  return best;
}

Eigen::Matrix3d rpy_to_rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

void check_pose(const Pose& pose, const std::string& what) {
  if (!pose.allFinite()) throw_invalid(what, " must be finite, got a NaN or infinite entry");
  if (std::abs(pose(3, 0)) > 0 || std::abs(pose(3, 1)) > 0 || std::abs(pose(3, 2)) > 0 || pose(3, 3) != 1.0)
    throw_invalid(what, " must have last row (0, 0, 0, 1), got (", pose(3, 0), ", ", pose(3, 1), ", ", pose(3, 2), ", ", pose(3, 3), ")");
  const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
  const double orthogonality = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > kRotationTolerance)
    throw_invalid(what, " rotation part is not orthonormal: |R^T R - I| = ", orthogonality, " exceeds ", kRotationTolerance);
  const double det = r.determinant();
  if (det < 0) throw_invalid(what, " rotation part is a reflection (determinant ", det, "), not a rotation");
}

}  // namespace bezga
