// RedundantArm (redundant_arm.hpp): construction, the redundancy kind decided from the table,
// frames, FK, limits, and the IK's mapping between world poses and user angles around the
// closed forms (ik_arm_angle.cpp; the joint kind's solver through the seam below).
#include "bezga/kinematics/redundant_arm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "detail/number_format.hpp"
#include "detail/rotations.hpp"
#include "kinematics/ik_arm_angle.hpp"
#include "kinematics/ik_panda.hpp"
#include "kinematics/redundant_rows.hpp"

namespace bezga {
namespace {

// Lengths (m) and angles (rad) this close count as zero or as +-pi/2 in deciding the kind.
constexpr double kPatternTolerance = 1e-9;

std::string arm7_field(const char* name, int j) { return detail::concat("robot.", name, "[", j, "]"); }

Pose link_transform(double theta, double d, double a, double alpha) {
  Pose t = Pose::Identity();
  t.topLeftCorner<3, 3>() = detail::rot_z(theta) * detail::rot_x(alpha);
  t.topRightCorner<3, 1>() = Eigen::Vector3d(a * std::cos(theta), a * std::sin(theta), d);
  return t;
}

// The first entry of `values` (0-based rows `rows`) that breaks `zero`, in words, or "".
std::string first_miss(const Joints7& values, const char* name, std::initializer_list<int> rows, bool zero) {
  for (int j : rows) {
    const bool ok = zero ? std::abs(values[j]) <= kPatternTolerance : std::abs(values[j]) > kPatternTolerance;
    if (!ok)
      return detail::concat(name, "_", j + 1, " = ", detail::significant(values[j], 6),
                            zero ? " (must be 0)" : " (must not be 0)");
  }
  return "";
}

std::string right_angle_miss(const Joints7& alpha) {
  for (int j = 0; j < 6; ++j)
    if (std::abs(std::abs(wrap_angle(alpha[j])) - kPi / 2) > kPatternTolerance)
      return detail::concat("alpha_", j + 1, " = ", detail::significant(alpha[j], 6), " (must be +-pi/2)");
  return "";
}

// Why the table is not S-R-S, or "" when it is (redundant_arm.hpp).
std::string arm_angle_miss(const DHTable7& dh) {
  for (std::string why : {first_miss(dh.a, "a", {0, 1, 2, 3, 4, 5, 6}, true), first_miss(dh.d, "d", {1, 3, 5}, true),
                          first_miss(dh.d, "d", {2, 4}, false), right_angle_miss(dh.alpha)})
    if (!why.empty()) return why;
  return "";
}

// Why the table does not have the Panda's pattern (joint 7 held), or "".
std::string held_joint_miss(const DHTable7& dh) {
  for (std::string why : {first_miss(dh.a, "a", {0, 1, 4, 6}, true), first_miss(dh.a, "a", {2, 3, 5}, false),
                          first_miss(dh.d, "d", {1, 3, 5}, true), right_angle_miss(dh.alpha)})
    if (!why.empty()) return why;
  return "";
}

// ---------------------------------------------------------------------------------------------
// The seam of the joint kind: the solver for a table of the Panda's pattern, one case per arm.
// A solver works on the tip link's pose in the arm's base frame and the user's joint angles, so
// RedundantArm also checks (held_frames_fit) that its own FK of that pose is the solver's.
HeldJointSolver held_joint_solver_for(const DHTable7& dh) {
  // Franka's Panda (kinematics/ik_panda.hpp): its lengths, whatever the D-H signs and offsets the
  // table was derived with.
  const auto is = [](double value, double expected) {
    return std::abs(std::abs(value) - std::abs(expected)) <= kPatternTolerance;
  };
  if (is(dh.d[0], detail::kPandaD[0]) && is(dh.d[2], detail::kPandaD[2]) && is(dh.d[4], detail::kPandaD[4]) &&
      is(dh.a[2], detail::kPandaA[3]) && is(dh.a[3], detail::kPandaA[4]) && is(dh.a[5], detail::kPandaA[6]))
    return &detail::solve_panda_at_q7;
  return nullptr;
}

// Does the arm's tip link, in its base frame, move as the solver's flange does (the Panda's:
// base panda_link0, tip panda_link8)? Checked at a few joint vectors to kPoseFit.
constexpr double kPoseFit = 1e-9;
bool held_frames_fit(const RedundantArm& arm) {
  const Joints7 probes[] = {
      {0, 0, 0, -1.5, 0, 1.5, 0}, {0.3, -0.7, 1.1, -2.0, 0.4, 2.2, -0.9}, {-1.9, 1.2, -0.5, -0.6, -2.1, 0.3, 2.5}};
  for (const Joints7& q : probes) {
    const Vector7d x = Eigen::Map<const Vector7d>(q.data());
    const Pose tip = rigid_inverse(arm.base()) * arm.fk(x) * rigid_inverse(arm.tool());
    if (!((tip - detail::panda_flange_pose(q)).cwiseAbs().maxCoeff() <= kPoseFit)) return false;
  }
  return true;
}
// ---------------------------------------------------------------------------------------------

}  // namespace

const char* redundancy_kind_name(RedundancyKind kind) {
  switch (kind) {
    case RedundancyKind::kJoint:
      return "joint";
    case RedundancyKind::kArmAngle:
      break;
  }
  return "arm_angle";
}

RedundantArm::RedundantArm(const DHTable7& dh, const JointLimits7& limits, const Joints7& signs, std::string name)
    : dh_(dh), limits_(limits), signs_(signs), name_(std::move(name)) {
  for (int j = 0; j < kRedundantJoints; ++j) {
    for (const auto& [what, value] : {std::pair{"alpha", dh.alpha[j]}, std::pair{"a", dh.a[j]}, std::pair{"d", dh.d[j]},
                                      std::pair{"offset", dh.offset[j]}})
      if (!std::isfinite(value)) throw_invalid(arm7_field(what, j), " must be finite, got ", detail::shortest(value));
    for (const auto& [what, value] : {std::pair{"a", dh.a[j]}, std::pair{"d", dh.d[j]}})
      if (std::abs(value) > kMaxLinkLength)
        throw_invalid(arm7_field(what, j), " must be at most ", detail::shortest(kMaxLinkLength),
                      " m in magnitude, got ", detail::shortest(value));
    if (!std::isfinite(limits.lower[j]) || !std::isfinite(limits.upper[j]))
      throw_invalid(arm7_field(std::isfinite(limits.lower[j]) ? "upper" : "lower", j), " must be finite, got ",
                    detail::shortest(std::isfinite(limits.lower[j]) ? limits.upper[j] : limits.lower[j]));
    if (limits.lower[j] > limits.upper[j])
      throw_invalid(arm7_field("lower", j), " = ", detail::shortest(limits.lower[j]), " is above robot.upper[", j,
                    "] = ", detail::shortest(limits.upper[j]));
    if (signs[j] != 1.0 && signs[j] != -1.0)
      throw_invalid(arm7_field("signs", j), " must be +1 or -1, got ", detail::shortest(signs[j]));
    max_velocity_[j] = kDefaultMaxVelocity;
    max_acceleration_[j] = kAccelerationPerVelocity * kDefaultMaxVelocity;
  }
  const std::string not_arm_angle = arm_angle_miss(dh);
  if (not_arm_angle.empty()) {
    kind_ = RedundancyKind::kArmAngle;
  } else {
    const std::string not_held = held_joint_miss(dh);
    if (!not_held.empty())
      throw_invalid(name_, ": a seven-joint table in no redundancy kind bezga solves: not an S-R-S arm (",
                    not_arm_angle, ") and not the Panda's pattern with joint 7 held (", not_held,
                    "); see cpp/include/bezga/kinematics/redundant_arm.hpp");
    kind_ = RedundancyKind::kJoint;
    held_solver_ = held_joint_solver_for(dh);
    if (!held_solver_)
      throw_invalid(
          name_,
          ": a seven-joint arm of the Panda's pattern (joint 7 held as the redundancy) with lengths other than the "
          "Panda's: bezga's closed form for joints 1-6 at a held joint 7 is the Franka Panda's; the S-R-S arms "
          "(arm angle, e.g. RedundantArm::preset(\"iiwa14\")) are solved too");
  }
  update_frames();
}

const char* RedundantArm::ik_method() const {
  return kind_ == RedundancyKind::kArmAngle ? "closed form: arm angle (S-R-S)" : "closed form: joint 7 held";
}

void RedundantArm::update_frames() {
  world_from_frame0_ = base_ * mount_;
  frame7_to_tool_ = flange_ * tool_;
  frame0_from_world_ = rigid_inverse(world_from_frame0_);
  tool_to_frame7_ = rigid_inverse(frame7_to_tool_);
  held_frames_fit_ = kind_ == RedundancyKind::kJoint && held_frames_fit(*this);
}

RedundantArm RedundantArm::with_base(const Pose& base) const {
  check_pose(base, "robot.base");
  RedundantArm copy = *this;
  copy.base_ = base;
  copy.update_frames();
  return copy;
}

RedundantArm RedundantArm::with_tool(const Pose& tool) const {
  check_pose(tool, "robot.tool");
  RedundantArm copy = *this;
  copy.tool_ = tool;
  copy.update_frames();
  return copy;
}

RedundantArm RedundantArm::with_mount_and_flange(const Pose& mount, const Pose& flange) const {
  check_pose(mount, "robot.mount");
  check_pose(flange, "robot.flange");
  RedundantArm copy = *this;
  copy.mount_ = mount;
  copy.flange_ = flange;
  copy.update_frames();
  return copy;
}

RedundantArm RedundantArm::with_joint_speed_limits(const Joints7& velocity, const Joints7& acceleration) const {
  const auto outside = [](double value, const char* unit) {
    return detail::concat(" must be between ", detail::shortest(kMinSpeedLimit), " and ",
                          detail::shortest(kMaxSpeedLimit), " ", unit, ", got ", detail::shortest(value));
  };
  for (int j = 0; j < kRedundantJoints; ++j) {
    if (!(velocity[j] >= kMinSpeedLimit && velocity[j] <= kMaxSpeedLimit))
      throw_invalid(arm7_field("max_velocity", j), outside(velocity[j], "rad/s"));
    if (!(acceleration[j] >= kMinSpeedLimit && acceleration[j] <= kMaxSpeedLimit))
      throw_invalid(arm7_field("max_acceleration", j), outside(acceleration[j], "rad/s^2"));
  }
  RedundantArm copy = *this;
  copy.max_velocity_ = velocity;
  copy.max_acceleration_ = acceleration;
  return copy;
}

Vector7d RedundantArm::to_canonical(const Vector7d& q) const {
  Vector7d t;
  for (int j = 0; j < kRedundantJoints; ++j) t[j] = signs_[j] * q[j] + dh_.offset[j];
  return t;
}

Vector7d RedundantArm::from_canonical(const Vector7d& theta) const {
  Vector7d q;
  for (int j = 0; j < kRedundantJoints; ++j) q[j] = signs_[j] * (theta[j] - dh_.offset[j]);
  return q;
}

std::array<Pose, kRedundantJoints + 1> RedundantArm::frames(const Vector7d& q) const {
  std::array<Pose, kRedundantJoints + 1> out;
  out[0] = world_from_frame0_;
  const Vector7d theta = to_canonical(q);
  for (int j = 0; j < kRedundantJoints; ++j)
    out[j + 1] = out[j] * link_transform(theta[j], dh_.d[j], dh_.a[j], dh_.alpha[j]);
  return out;
}

Pose RedundantArm::fk(const Vector7d& q) const { return frames(q)[kRedundantJoints] * frame7_to_tool_; }

bool RedundantArm::within_limits(const Vector7d& q) const { return within_limits7(limits_, q); }

Vector7d RedundantArm::nearest_alternative(const Vector7d& q, const Vector7d& reference) const {
  Vector7d out = q;
  for (int j = 0; j < kRedundantJoints; ++j) {
    if (std::isnan(q[j])) continue;
    if (!(std::abs(q[j]) <= kMaxAlternativeAngle))
      throw_invalid("q[", j, "] (joint ", j + 1, ") must be at most ", detail::shortest(kMaxAlternativeAngle),
                    " rad in magnitude, got ", detail::shortest(q[j]));
    const double lo = limits_.lower[j] - kLimitTolerance, hi = limits_.upper[j] + kLimitTolerance;
    const double k_min = std::ceil((lo - q[j]) / kTwoPi), k_max = std::floor((hi - q[j]) / kTwoPi);
    if (k_min > k_max) continue;
    const double k = std::min(k_max, std::max(k_min, std::round((reference[j] - q[j]) / kTwoPi)));
    out[j] = q[j] + kTwoPi * k;
  }
  return out;
}

double RedundantArm::redundancy_of(const Vector7d& q) const {
  for (int j = 0; j < kRedundantJoints; ++j)
    if (!std::isfinite(q[j])) throw_invalid("q[", j, "] must be finite, got ", detail::shortest(q[j]));
  if (kind_ == RedundancyKind::kJoint) return q[held_joint()];
  const Vector7d theta = to_canonical(q);
  Joints7 t;
  for (int j = 0; j < kRedundantJoints; ++j) t[j] = theta[j];
  return arm_angle_of(dh_, t);
}

RedundantIkSolution RedundantArm::ik(const Pose& pose, double redundancy) const {
  if (!std::isfinite(redundancy)) throw_invalid("redundancy must be finite, got ", detail::shortest(redundancy));
  return solve(pose, redundancy, nullptr);
}

RedundantIkSolution RedundantArm::ik(const Pose& pose, const Vector7d& reference) const {
  for (int j = 0; j < kRedundantJoints; ++j)
    if (!std::isfinite(reference[j]))
      throw_invalid("reference[", j, "] must be finite, got ", detail::shortest(reference[j]));
  // Nearest the reference first; unreachable rows last; ties by branch index.
  return nearest_first(solve(pose, redundancy_of(reference), &reference), reference);
}

RedundantIkSolution RedundantArm::solve(const Pose& pose, double redundancy, const Vector7d* reference) const {
  check_pose(pose, "T");
  RedundantIkSolution out;
  out.redundancy = redundancy;
  for (int b = 0; b < kBranches; ++b) {
    out.q[b].setConstant(std::numeric_limits<double>::quiet_NaN());
    out.branch[b] = static_cast<std::uint8_t>(b);
  }
  std::array<Vector7d, kBranches> user;
  if (kind_ == RedundancyKind::kJoint) {
    if (!held_frames_fit_)
      throw_invalid(name_,
                    ": the Panda's closed form solves the flange (panda_link8) in the base frame panda_link0, and "
                    "this arm's tip link or base frame is another (read the URDF without tip_link, or with "
                    "tip_link = 'panda_link8', and put a tool on it with the tool argument)");
    // The seam's solver works in user angles on the tip link's pose in the arm's base frame.
    std::array<std::array<double, kRedundantJoints>, kBranches> found{};
    const int n =
        std::clamp(held_solver_(rigid_inverse(base_) * pose * rigid_inverse(tool_), redundancy, found), 0, kBranches);
    for (int b = 0; b < n; ++b) {
      out.reachable[b] = true;
      for (int j = 0; j < kRedundantJoints; ++j) user[b][j] = wrap_angle(found[b][j]);
    }
  } else {
    const Pose canonical = canonical_flange_pose(pose);
    Joints7 ref_theta{};
    if (reference) {
      const Vector7d t = to_canonical(*reference);
      for (int j = 0; j < kRedundantJoints; ++j) ref_theta[j] = wrap_angle(t[j]);
    }
    const ArmAngleBranches branches = solve_arm_angle(dh_, canonical, redundancy, reference ? &ref_theta : nullptr);
    for (int b = 0; b < kBranches; ++b) {
      out.reachable[b] = branches.reachable[b];
      out.singular[b] = branches.singular[b];
      if (!branches.reachable[b]) continue;
      for (int j = 0; j < kRedundantJoints; ++j)
        user[b][j] = wrap_angle(signs_[j] * (branches.theta[b][j] - dh_.offset[j]));
    }
  }
  finish_branches(*this, user, reference, out);
  return out;
}

Pose RedundantArm::canonical_flange_pose(const Pose& world) const {
  return frame0_from_world_ * world * tool_to_frame7_;
}

}  // namespace bezga
