#pragma once
// Private: the seven-joint arms' solvers behind a sub-arm (RedundantArm::sub_arm, robot.hpp
// SubArmIk), declared here so that the batch kernels' setup (simd/setup.cpp) can read the
// arm-angle solver's constants.
#include "bezga/kinematics/redundant_arm.hpp"

namespace bezga {

// An S-R-S arm's closed form at joint 7 held (solve_arm_angle_at_joint7): frame 7 in frame 0 is
// (frame 6 in frame 0) * link7, and the canonical angles map back to the user's by the signs.
class ArmAngleSubArmIk final : public SubArmIk {
 public:
  ArmAngleSubArmIk(const DHTable7& dh, const Joints7& signs, const Pose& link7)
      : dh_(dh), signs_(signs), link7_(link7) {}

  void solve(const Pose& canonical, std::array<Vector6d, kBranches>& q, std::array<bool, kBranches>& reachable,
             std::array<std::uint8_t, kBranches>& singular) const override;

  const DHTable7& dh() const { return dh_; }
  // Link 7 at q7 = 0 (A_7 with theta_7 = offset_7), without the flange.
  const Pose& link7() const { return link7_; }

 private:
  DHTable7 dh_;
  Joints7 signs_;
  Pose link7_;
};

// The Panda's solver at q7 = 0 (ik_panda.cpp solve_panda_at_q7) on the sub-arm's canonical pose:
// the flange in the arm's base frame is mount * (frame 6 in frame 0) * flange, flange = A_7(0)
// times the arm's flange, and each branch goes to its slot.
class PandaSubArmIk final : public SubArmIk {
 public:
  PandaSubArmIk(const Pose& mount, const Pose& flange) : mount_(mount), flange_(flange) {}

  void solve(const Pose& canonical, std::array<Vector6d, kBranches>& q, std::array<bool, kBranches>& reachable,
             std::array<std::uint8_t, kBranches>& singular) const override;

  const Pose& mount() const { return mount_; }
  const Pose& flange() const { return flange_; }

 private:
  Pose mount_, flange_;
};

}  // namespace bezga
