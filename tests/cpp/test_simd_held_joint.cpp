// The SIMD kernels of the seven-joint arms' sub-arms with joint 7 held (simd/arm_angle_kernel.hpp
// for the iiwa, simd/panda_kernel.hpp for the Panda) against their scalar closed forms (solve_ik ->
// solve_arm_angle_at_joint7, ik_arm_angle.cpp; solve_panda_at_q7, ik_panda.cpp), on every variant
// this build and CPU run: the iiwa presets' and the Panda URDF's sub-arms (each arm once more with
// a tool and a base frame), random in-limit configurations, with and without a reference, and the
// fixed-rotation entries.
//
// What "equal" means: branch for branch the same reachability, validity and singularity flags,
// and the same angles to 1e-12. Both solve the same formulas with different rounding (the AVX
// variants with fused multiply-adds besides), so a decision may differ only where the pose sits
// within rounding of the decision's threshold (a joint within 1e-12 of a limit edge, the held
// theta7 missed by about the scalar solver's 1e-6, a singularity test at its threshold): those are
// counted and must be rare. Angles may differ by more than 1e-12 only where the pose fixes them no
// better: near a singularity (the stretched elbow, where the arm angle is nearly free; the wrist)
// the pose fixes q only to about 1e-15 / sigma^2, sigma the Jacobian's smallest singular value,
// the Euler angles of the wrist only to about 1e-15 / |sin theta6|, and the scalar solver's own
// Newton steps stop at a theta7 miss of 1e-14. There the kernel's
// branch must still reach the pose (1e-10) and differ by no more than that; such branches are
// counted and must be rare.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "bezga/core/math.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/redundant_arm.hpp"
#include "forced_variant.hpp"
#include "test_support.hpp"

namespace bezga {
namespace {

using testing_support::ForcedVariant;
using testing_support::pose_error;
using testing_support::random_within_limits;
using testing_support::runnable_variants;

constexpr double kArmAngleKernelTolerance = 1e-12;
constexpr double kArmAngleReach = 1e-10;  // an ill-conditioned branch still meets the pose to this
using ArmAngleRowMajor4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

// The smallest singular value of the tool's 6 x 6 Jacobian (position and rotation) at q, by
// central differences (as test_sub_arm.cpp's).
double held_smallest_singular_value(const Robot& robot, const Vector6d& q) {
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

const std::string kHeldPandaUrdf = std::string(BEZGA_SOURCE_DIR) + "/examples/robots/non-spherical/panda.urdf";

std::vector<Robot> held_joint_sub_arms() {
  Pose tool = Pose::Identity();
  tool(2, 3) = 0.12;
  tool.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Pose base = Pose::Identity();
  base.topRightCorner<3, 1>() = Eigen::Vector3d(0.3, -0.2, 0.75);
  base.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const RedundantArm panda = RedundantArm::from_urdf(kHeldPandaUrdf);
  return {RedundantArm::preset("iiwa14").sub_arm(), RedundantArm::preset("iiwa7").sub_arm(),
          RedundantArm::preset("iiwa14").with_tool(tool).with_base(base).sub_arm(), panda.sub_arm(),
          panda.with_tool(tool).with_base(base).sub_arm()};
}

std::vector<double> arm_angle_poses(const Robot& robot, const std::vector<Vector6d>& qs) {
  std::vector<double> poses(16 * qs.size());
  for (std::size_t i = 0; i < qs.size(); ++i) Eigen::Map<ArmAngleRowMajor4>(poses.data() + 16 * i) = robot.fk(qs[i]);
  return poses;
}

struct ArmAngleAgreement {
  std::size_t branches = 0, reachable = 0, valid = 0, flag_differences = 0, angle_failures = 0, ill_conditioned = 0;
  double worst = 0;
};

// One branch of the kernel's answer against the scalar's.
void compare_branch(ArmAngleAgreement& a, const Robot& robot, const Pose& pose, const IkSolution& s, int b,
                    const double* q, std::uint8_t valid, std::uint8_t reachable, std::uint8_t singular,
                    bool with_reference, const std::string& what) {
  ++a.branches;
  if (reachable != s.reachable[b] || valid != s.valid[b] || singular != s.singular[b]) {
    if (++a.flag_differences <= 3)
      std::cout << what << " branch " << kBranchNames[b] << ": reachable " << int(reachable) << " vs " << s.reachable[b]
                << ", valid " << int(valid) << " vs " << s.valid[b] << ", singular " << int(singular) << " vs "
                << int(s.singular[b]) << "\n";
    return;
  }
  if (!s.reachable[b]) {
    for (int j = 0; j < kJoints; ++j) EXPECT_TRUE(std::isnan(q[j])) << what;
    return;
  }
  ++a.reachable;
  a.valid += s.valid[b];
  const Vector6d got = Eigen::Map<const Vector6d>(q);
  double err = 0;
  for (int j = 0; j < kJoints; ++j) {
    double d = std::abs(got[j] - s.q[b][j]);
    if (!with_reference) d = std::min(d, std::abs(wrap_angle(got[j] - s.q[b][j])));  // the seam at +-pi
    err = std::max(err, d);
  }
  a.worst = std::max(a.worst, err);
  if (err <= kArmAngleKernelTolerance) return;
  const double residual = pose_error(robot.fk(got), pose);
  const double sigma = held_smallest_singular_value(robot, s.q[b]);
  // The closed form's own conditioning besides the pose's: joints 5 and 7 (the iiwa's) or 4 and 6
  // (the Panda's) as Euler angles about the wrist, each to about 1e-16 / |sin theta6|.
  const double wrist_sine = std::abs(std::sin(robot.signs()[5] * s.q[b][5] + robot.dh().offset[5]));
  const double fixed = std::max(1e-15 / (sigma * sigma), 1e-15 / wrist_sine);
  if (err <= fixed && residual <= kArmAngleReach) {
    ++a.ill_conditioned;
  } else if (++a.angle_failures <= 3) {
    ADD_FAILURE() << what << " branch " << kBranchNames[b] << ": angles differ by " << err << ", FK residual "
                  << residual << ", sigma " << sigma << "\nkernel " << got.transpose() << "\nscalar "
                  << s.q[b].transpose();
  }
}

ArmAngleAgreement compare_poses(const std::string& variant, const Robot& robot, const std::vector<double>& poses,
                                const Vector6d* reference) {
  const std::size_t n = poses.size() / 16;
  std::vector<double> q(48 * n, -7.0);
  std::vector<std::uint8_t> valid(8 * n, 7), reachable(8 * n, 7), singular(8 * n, 7);
  {
    ForcedVariant forced(variant);
    EXPECT_EQ(simd_variant(), variant);
    solve_ik_batch(robot, poses.data(), n, IkBatchOutput{q.data(), valid.data(), reachable.data(), singular.data()},
                   reference ? reference->data() : nullptr);
  }
  ArmAngleAgreement a;
  for (std::size_t i = 0; i < n; ++i) {
    const Pose pose = Eigen::Map<const ArmAngleRowMajor4>(poses.data() + 16 * i);
    const IkSolution s = solve_ik(robot, pose, reference);
    for (int b = 0; b < kBranches; ++b) {
      const std::size_t k = 8 * i + b;
      compare_branch(a, robot, pose, s, b, &q[6 * k], valid[k], reachable[k], singular[k], reference != nullptr,
                     variant + " " + robot.name() + " pose " + std::to_string(i));
    }
  }
  return a;
}

TEST(SimdHeldJoint, EveryVariantEqualsTheScalarSolverOnRandomInLimitConfigurations) {
  std::mt19937_64 rng(2525);
  const std::size_t n = testing_support::kRoundTripSamples;
  for (const Robot& robot : held_joint_sub_arms()) {
    ASSERT_EQ(robot.ik_family(), IkFamily::kHeldJoint7) << robot.name();
    std::vector<Vector6d> qs(n);
    for (Vector6d& q : qs) q = random_within_limits(robot, rng);
    const std::vector<double> poses = arm_angle_poses(robot, qs);
    const Vector6d reference = random_within_limits(robot, rng);
    for (const std::string& v : runnable_variants()) {
      for (const bool with_reference : {false, true}) {
        const ArmAngleAgreement a = compare_poses(v, robot, poses, with_reference ? &reference : nullptr);
        const std::string what = v + " " + robot.name() + (with_reference ? " with reference" : "");
        EXPECT_LE(a.flag_differences, a.branches / 100000) << what;
        EXPECT_EQ(a.angle_failures, 0u) << what;
        EXPECT_LE(a.ill_conditioned, a.branches / 50) << what;  // near singular poses only
        EXPECT_GE(a.valid, n) << what << ": every configuration's pose has a valid branch";
        std::cout << what << ": " << a.reachable << " reachable, " << a.valid << " valid of " << a.branches
                  << " branches, worst angle difference " << a.worst << ", " << a.ill_conditioned
                  << " ill-conditioned, " << a.flag_differences << " flags differ\n";
      }
    }
  }
}

// From in-limit q, q is among the kernel's valid branches (without a reference: the in-limit
// angles) to 1e-9, or, near a singularity, a valid branch reaches the pose to 1e-9 within what the
// pose fixes of q (1e-15 / sigma^2, as SubArm's round trip): 0 misses.
TEST(SimdHeldJoint, RoundTripFromInLimitConfigurationsHasNoMiss) {
  std::mt19937_64 rng(77);
  const std::size_t n = testing_support::kRoundTripSamples;
  for (const Robot& robot : held_joint_sub_arms()) {
    std::vector<Vector6d> qs(n);
    for (Vector6d& q : qs) q = random_within_limits(robot, rng);
    const std::vector<double> poses = arm_angle_poses(robot, qs);
    for (const std::string& v : runnable_variants()) {
      if (v == "scalar") continue;
      std::vector<double> q(48 * n);
      std::vector<std::uint8_t> valid(8 * n);
      {
        ForcedVariant forced(v);
        solve_ik_batch(robot, poses.data(), n, q.data(), valid.data());
      }
      std::size_t misses = 0, near_singular = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const Pose pose = Eigen::Map<const ArmAngleRowMajor4>(poses.data() + 16 * i);
        double nearest = kPi;
        for (int b = 0; b < kBranches; ++b) {
          if (!valid[8 * i + b]) continue;
          const Vector6d got = Eigen::Map<const Vector6d>(&q[6 * (8 * i + b)]);
          if (pose_error(robot.fk(got), pose) <= 1e-9) nearest = std::min(nearest, (got - qs[i]).cwiseAbs().maxCoeff());
        }
        if (nearest <= 1e-9) continue;
        ++near_singular;
        const double sigma = held_smallest_singular_value(robot, qs[i]);
        misses += !(nearest <= 1e-15 / (sigma * sigma));
      }
      EXPECT_EQ(misses, 0u) << v << " " << robot.name();
      EXPECT_LT(near_singular, n / 100) << v << " " << robot.name();  // near singular poses only
    }
  }
}

// branch_validity and branch_angles (one rotation, many positions: the planner's and the
// roadmap's calls) on the kernel against solve_ik.
TEST(SimdHeldJoint, FixedRotationEntriesAgreeWithTheScalarSolver) {
  std::mt19937_64 rng(31);
  for (const Robot& robot : held_joint_sub_arms()) {
    const Pose start = robot.fk(random_within_limits(robot, rng));
    const Eigen::Matrix3d rotation = start.topLeftCorner<3, 3>();
    constexpr std::size_t n = 4001;  // a tail after the lanes
    std::vector<double> positions(3 * n);
    std::uniform_real_distribution<double> step(-0.25, 0.25);
    for (std::size_t i = 0; i < n; ++i)
      for (int r = 0; r < 3; ++r) positions[3 * i + r] = start(r, 3) + step(rng);
    for (const std::string& v : runnable_variants()) {
      std::vector<std::uint8_t> valid(8 * n), angle_valid(8 * n), singular(8 * n);
      std::vector<double> q(48 * n);
      {
        ForcedVariant forced(v);
        branch_validity(robot, rotation, positions.data(), n, valid.data());
        branch_angles(robot, rotation, positions.data(), n, q.data(), angle_valid.data(), singular.data());
      }
      ArmAngleAgreement a;
      std::size_t validity_differences = 0;
      for (std::size_t i = 0; i < n; ++i) {
        Pose pose = Pose::Identity();
        pose.topLeftCorner<3, 3>() = rotation;
        pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(&positions[3 * i]);
        const IkSolution s = solve_ik(robot, pose);
        for (int b = 0; b < kBranches; ++b) {
          const std::size_t k = 8 * i + b;
          validity_differences += valid[k] != s.valid[b];
          compare_branch(a, robot, pose, s, b, &q[6 * k], angle_valid[k], s.reachable[b], singular[k], false,
                         v + " " + robot.name() + " position " + std::to_string(i));
        }
      }
      EXPECT_LE(validity_differences, 1u) << v << " " << robot.name();
      EXPECT_LE(a.flag_differences, 1u) << v << " " << robot.name();
      EXPECT_EQ(a.angle_failures, 0u) << v << " " << robot.name();
      EXPECT_GT(a.valid, n / 4) << v << " " << robot.name();  // positions up to 0.25 m off a reachable one
    }
  }
}

}  // namespace
}  // namespace bezga
