// RedundantArm::sub_arm: joints 1-6 of a seven-joint arm as a six-joint Robot with joint 7 held at
// 0, solved by the seven-joint arm's own closed form (robot.hpp, IkFamily::kHeldJoint7).
#include <cmath>
#include <memory>

#include "bezga/core/error.hpp"
#include "bezga/kinematics/redundant_arm.hpp"
#include "detail/number_format.hpp"
#include "detail/rotations.hpp"
#include "kinematics/ik_arm_angle.hpp"
#include "kinematics/ik_panda.hpp"
#include "kinematics/sub_arm_ik.hpp"

namespace bezga {
namespace {

// How far the tool may sit off joint 7's axis (m) or its z axis lean from it: rounding only.
constexpr double kOnAxisTolerance = 1e-9;

// Link 7 at q7 = 0 (A_7 = Rz(theta_7) Tz(d_7) Tx(a_7) Rx(alpha_7), theta_7 = offset_7) with the flange.
Pose link7_and_flange(const DHTable7& dh, const Pose& flange) {
  const double theta = dh.offset[6];
  Pose a7 = Pose::Identity();
  a7.topLeftCorner<3, 3>() = detail::rot_z(theta) * detail::rot_x(dh.alpha[6]);
  a7.topRightCorner<3, 1>() = Eigen::Vector3d(dh.a[6] * std::cos(theta), dh.a[6] * std::sin(theta), dh.d[6]);
  return a7 * flange;
}

}  // namespace

void PandaSubArmIk::solve(const Pose& canonical, std::array<Vector6d, kBranches>& q,
                          std::array<bool, kBranches>& reachable, std::array<std::uint8_t, kBranches>& singular) const {
  detail::PandaBranches found{};
  std::array<std::uint8_t, detail::kPandaBranches> why{}, slot{};
  const int n = detail::solve_panda_at_q7(mount_ * canonical * flange_, 0.0, found, why, slot);
  reachable.fill(false);
  singular.fill(0);
  for (int k = 0; k < n; ++k) {
    const int b = slot[k];
    for (int j = 0; j < kJoints; ++j) q[b][j] = wrap_angle(found[k][j]);
    reachable[b] = true;
    singular[b] = static_cast<std::uint8_t>(
        ((why[k] & detail::kPandaAxes1And3InLine) ? kShoulderSingular : 0) |
        ((why[k] & detail::kPandaElbowDouble) ? kElbowSingular : 0) |
        ((why[k] & (detail::kPandaShoulderOnAxis5 | detail::kPandaWristDouble)) ? kWristSingular : 0));
  }
}

void ArmAngleSubArmIk::solve(const Pose& canonical, std::array<Vector6d, kBranches>& q,
                             std::array<bool, kBranches>& reachable,
                             std::array<std::uint8_t, kBranches>& singular) const {
  const ArmAngleBranches found = solve_arm_angle_at_joint7(dh_, canonical * link7_, dh_.offset[6], nullptr);
  for (int b = 0; b < kBranches; ++b) {
    reachable[b] = found.reachable[b];
    singular[b] = found.singular[b];
    if (!found.reachable[b]) continue;
    for (int j = 0; j < kJoints; ++j) q[b][j] = wrap_angle(signs_[j] * (found.theta[b][j] - dh_.offset[j]));
  }
}

double RedundantArm::sub_arm_turn() const {
  // The tool frame in canonical frame 6: joint 7's axis is that frame's z axis.
  const Pose g = link7_and_flange(dh_, flange_) * tool_;
  const double off_axis = std::hypot(g(0, 3), g(1, 3));
  const double lean = std::hypot(g(0, 2), g(1, 2));
  if (!(off_axis <= kOnAxisTolerance) || !(lean <= kOnAxisTolerance))
    throw_invalid(name_, ": planning turns the tool about joint 7's axis, so the tool point must lie on that axis and ",
                  "the tool's z axis along it; this tool is ", detail::significant(off_axis, 4),
                  " m off the axis and its z axis ", detail::significant(std::asin(std::min(1.0, lean)), 4),
                  " rad from it");
  return signs_[6] * (g(2, 2) > 0 ? 1.0 : -1.0);
}

Robot RedundantArm::sub_arm() const {
  if (kind_ == RedundancyKind::kJoint && !held_frames_fit_)
    throw_invalid(name_,
                  ": the Panda's closed form solves the flange (panda_link8) in the base frame panda_link0, and "
                  "this arm's tip link or base frame is another (read the URDF without tip_link, or with "
                  "tip_link = 'panda_link8', and put a tool on it with the tool argument)");
  sub_arm_turn();  // the tool on joint 7's axis, else refused in words
  DHTable dh;
  JointLimits limits;
  Joints signs, velocity, acceleration;
  for (int j = 0; j < kJoints; ++j) {
    dh.alpha[j] = dh_.alpha[j], dh.a[j] = dh_.a[j], dh.d[j] = dh_.d[j], dh.offset[j] = dh_.offset[j];
    limits.lower[j] = limits_.lower[j], limits.upper[j] = limits_.upper[j];
    signs[j] = signs_[j];
    velocity[j] = max_velocity_[j], acceleration[j] = max_acceleration_[j];
  }
  const Pose flange = link7_and_flange(dh_, flange_);
  std::shared_ptr<const SubArmIk> ik;
  if (kind_ == RedundancyKind::kJoint)
    ik = std::make_shared<const PandaSubArmIk>(mount_, flange);
  else
    ik = std::make_shared<const ArmAngleSubArmIk>(dh_, signs_, link7_and_flange(dh_, Pose::Identity()));
  return Robot(dh, limits, signs, name_, std::move(ik))
      .with_mount_and_flange(mount_, flange)
      .with_base(base_)
      .with_tool(tool_)
      .with_joint_speed_limits(velocity, acceleration)
      .with_link_radii(paper_link_radii_for(std::abs(dh_.d[2]) + std::abs(dh_.d[4])));
}

}  // namespace bezga
