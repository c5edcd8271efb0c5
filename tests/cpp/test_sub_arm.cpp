// The six-joint sub-arm of a seven-joint arm (RedundantArm::sub_arm, IkFamily::kHeldJoint7): its FK
// is the seven-joint FK at joint 7 = 0, turned about the tool axis by joint 7; its IK is the
// seven-joint closed form at q7 = 0, every branch in its slot, the batch the scalar.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "bezga/core/error.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/redundant_arm.hpp"
#include "forced_variant.hpp"
#include "test_support.hpp"

namespace bezga {
namespace {

using testing_support::pose_error;
using testing_support::random_within_limits;

const std::string kSubArmPanda = std::string(BEZGA_SOURCE_DIR) + "/examples/robots/non-spherical/panda.urdf";

// The smallest singular value of the tool's 6 x 6 Jacobian (position and rotation) at q, by
// central differences.
double sub_arm_smallest_singular_value(const Robot& robot, const Vector6d& q) {
  Eigen::Matrix<double, 6, 6> jacobian;
  const double h = 1e-6;
  const Eigen::Matrix3d at = robot.fk(q).topLeftCorner<3, 3>();
  for (int j = 0; j < kJoints; ++j) {
    const Pose ahead = robot.fk(q + h * Vector6d::Unit(j)), behind = robot.fk(q - h * Vector6d::Unit(j));
    jacobian.block<3, 1>(0, j) = (ahead.topRightCorner<3, 1>() - behind.topRightCorner<3, 1>()) / (2 * h);
    const Eigen::Matrix3d turn =
        (ahead.topLeftCorner<3, 3>() - behind.topLeftCorner<3, 3>()) / (2 * h) * at.transpose();
    jacobian.block<3, 1>(3, j) = Eigen::Vector3d(turn(2, 1), turn(0, 2), turn(1, 0));
  }
  return Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>>(jacobian).singularValues()[kJoints - 1];
}

// The arms with a sub-arm: the Panda (joint kind) and the iiwa presets (arm angle kind).
std::vector<RedundantArm> sub_arm_arms() {
  return {RedundantArm::from_urdf(kSubArmPanda), RedundantArm::preset("iiwa14"), RedundantArm::preset("iiwa7")};
}

Pose sub_arm_turned(double angle) {
  Pose t = Pose::Identity();
  t.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

TEST(SubArm, FkTimesTheTurnOfJoint7IsTheSevenJointFk) {
  for (const RedundantArm& arm : sub_arm_arms()) {
    Pose tool = Pose::Identity();
    tool(2, 3) = 0.1034;  // a gripper's TCP on the flange axis
    tool.topLeftCorner<3, 3>() = Eigen::AngleAxisd(-0.785, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (const RedundantArm& a : {arm, arm.with_tool(tool)}) {
      const Robot sub = a.sub_arm();
      EXPECT_EQ(sub.ik_family(), IkFamily::kHeldJoint7);
      EXPECT_STREQ(ik_method_name(sub.ik_family()), "closed form: joint 7 held (sub-arm of a seven-joint arm)");
      const double turn = a.sub_arm_turn();
      EXPECT_TRUE(turn == 1.0 || turn == -1.0);
      std::mt19937_64 rng(7);
      for (int k = 0; k < 1000; ++k) {
        const Vector6d q = random_within_limits(sub, rng);
        const double v = std::uniform_real_distribution<double>(a.limits().lower[6], a.limits().upper[6])(rng);
        Vector7d q7;
        q7 << q, v;
        EXPECT_LT(pose_error(sub.fk(q) * sub_arm_turned(turn * v), a.fk(q7)), 1e-12) << k;
      }
      for (int j = 0; j < kJoints; ++j) {
        EXPECT_EQ(sub.limits().lower[j], a.limits().lower[j]);
        EXPECT_EQ(sub.max_velocity()[j], a.max_velocity()[j]);
      }
    }
  }
}

TEST(SubArm, IkRoundTripOnRandomConfigurationsHasNoMiss) {
  for (const RedundantArm& arm : sub_arm_arms()) {
    const Robot sub = arm.sub_arm();
    std::mt19937_64 rng(25);
    int misses = 0, unreached = 0, near_singular = 0;
    constexpr int kConfigurations = testing_support::kRoundTripSamples;
    for (int k = 0; k < kConfigurations; ++k) {
      const Vector6d q = random_within_limits(sub, rng);
      const Pose pose = sub.fk(q);
      const IkSolution s = solve_ik(sub, pose, &q);
      bool found = false, near = false;
      for (int b = 0; b < kBranches; ++b) {
        if (!s.reachable[b]) continue;
        const double reach = pose_error(sub.fk(s.q[b]), pose);
        if (reach > 1e-9) ++unreached;
        const double off = (s.q[b] - q).cwiseAbs().maxCoeff();
        found = found || (s.valid[b] && reach <= 1e-9 && off <= 1e-9);
        near = near || (s.valid[b] && reach <= 1e-9 && off <= 1e-5);
      }
      // Near a singularity the pose fixes q only to about 1e-15 / sigma^2 (sigma the Jacobian's
      // smallest singular value): there a valid branch reaching the pose within that of q counts.
      if (!found && near) {
        ++near_singular;
        const double sigma = sub_arm_smallest_singular_value(sub, q);
        for (int b = 0; b < kBranches && !found; ++b)
          found = s.valid[b] && pose_error(sub.fk(s.q[b]), pose) <= 1e-9 &&
                  (s.q[b] - q).cwiseAbs().maxCoeff() <= 1e-15 / (sigma * sigma);
      }
      misses += !found;
    }
    EXPECT_EQ(misses, 0) << arm.name();
    EXPECT_EQ(unreached, 0) << arm.name();
    EXPECT_LT(near_singular, kConfigurations / 1000) << arm.name();  // rare: most poses meet q to 1e-9
  }
}

TEST(SubArm, BranchesKeepTheirSlotsAlongAPath) {
  // Along a short joint-space motion every branch moves a little: the slot holds the same branch.
  for (const RedundantArm& arm : sub_arm_arms()) {
    const Robot sub = arm.sub_arm();
    Vector6d q;
    q << 0.3, -0.4, 0.2, -1.9, 0.5, 1.6;
    IkSolution previous = solve_ik(sub, sub.fk(q));
    int moved = 0;
    for (int i = 1; i <= 200; ++i) {
      q += Vector6d::Constant(1e-3);
      const IkSolution s = solve_ik(sub, sub.fk(q), nullptr);
      for (int b = 0; b < kBranches; ++b) {
        if (!s.reachable[b] || !previous.reachable[b]) continue;
        Vector6d step = s.q[b] - previous.q[b];
        for (int j = 0; j < kJoints; ++j) step[j] = wrap_angle(step[j]);
        moved += step.cwiseAbs().maxCoeff() > 0.05;
      }
      previous = s;
    }
    EXPECT_EQ(moved, 0) << arm.name();
  }
}

// On the scalar variant the batch is solve_ik itself (the kernels: test_simd_held_joint.cpp).
TEST(SubArm, BatchIkIsTheScalarIk) {
  const Robot sub = RedundantArm::from_urdf(kSubArmPanda).sub_arm();
  std::mt19937_64 rng(3);
  constexpr int n = 300;
  std::vector<double> poses(16 * n);
  for (int i = 0; i < n; ++i) {
    const Pose p = sub.fk(random_within_limits(sub, rng));
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) poses[16 * i + 4 * r + c] = p(r, c);
  }
  std::vector<double> q(static_cast<std::size_t>(n) * kBranches * kJoints);
  std::vector<std::uint8_t> valid(static_cast<std::size_t>(n) * kBranches);
  {
    testing_support::ForcedVariant scalar("scalar");
    solve_ik_batch(sub, poses.data(), n, q.data(), valid.data());
  }
  for (int i = 0; i < n; ++i) {
    Pose p;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) p(r, c) = poses[16 * i + 4 * r + c];
    const IkSolution s = solve_ik(sub, p);
    for (int b = 0; b < kBranches; ++b) {
      EXPECT_EQ(valid[i * kBranches + b], s.valid[b]);
      if (!s.reachable[b]) continue;
      for (int j = 0; j < kJoints; ++j) EXPECT_EQ(q[(i * kBranches + b) * kJoints + j], s.q[b][j]);
    }
  }
}

TEST(SubArm, AToolOffJoint7sAxisIsRefusedInWords) {
  const RedundantArm arm = RedundantArm::from_urdf(kSubArmPanda);
  Pose off = Pose::Identity();
  off(0, 3) = 0.05;
  try {
    (void)arm.with_tool(off).sub_arm();
    FAIL() << "an off-axis tool was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("0.05 m off the axis"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bezga
