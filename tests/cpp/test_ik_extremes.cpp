// Regression tests for the core bugs that fuzzing found (docs/reliability.md):
// inputs at the extremes of scale and at two singularities at once, in solve_ik, the SIMD
// validity kernels and Robot.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/robot.hpp"
#include "test_support.hpp"

namespace bezga {
namespace {

using testing_support::pose_error;

constexpr double kHalfPi = 1.57079632679489661923;

// Runs `check` once for each SIMD variant this build and CPU can run (BEZGA_SIMD caps it).
template <class Check>
void on_every_variant(Check check) {
  const char* old = std::getenv("BEZGA_SIMD");
  const std::string saved = old ? old : "";
  for (const char* v : {"scalar", "sse2", "avx2", "avx512"}) {
    setenv("BEZGA_SIMD", v, 1);
    if (std::string(simd_variant()) == v) check(std::string(v));
  }
  if (old)
    setenv("BEZGA_SIMD", saved.c_str(), 1);
  else
    unsetenv("BEZGA_SIMD");
}

// Squared distances of ~1e154 m and beyond overflow to inf; the kernels once took such
// points for reachable.
TEST(IkExtremes, FarPointsAreUnreachableOnEveryVariant) {
  const Robot robot = Robot::preset("paper");
  const std::vector<double> far_points = {
      1e300, 1e300, 0.0, 1e160, 0.0, 0.0,   -7.5e299, 7.5e299, 0.05,
      1e154, 1e154, 0.0, 0.0,   0.0, 1e200, 3.0,      0.0,     0.5};  // the last: 3 m, out of reach
  std::vector<double> positions;
  for (int copies = 0; copies < 4; ++copies) positions.insert(positions.end(), far_points.begin(), far_points.end());
  const std::size_t n = positions.size() / 3;
  on_every_variant([&](const std::string& variant) {
    std::vector<std::uint8_t> valid(kBranches * n, 1);
    branch_validity(robot, Eigen::Matrix3d::Identity(), positions.data(), n, valid.data());
    for (std::size_t i = 0; i < valid.size(); ++i)
      ASSERT_EQ(valid[i], 0) << variant << ": point " << i / kBranches << " branch " << i % kBranches;
  });
  // The same points one by one through the reference IK.
  for (std::size_t i = 0; i < n; ++i) {
    Pose pose = Pose::Identity();
    pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(&positions[3 * i]);
    const IkSolution s = solve_ik(robot, pose);
    for (int b = 0; b < kBranches; ++b) EXPECT_FALSE(s.reachable[b]) << "point " << i;
  }
}

TEST(IkExtremes, ReachExcessOfAFarPointIsFiniteAndAboutItsDistance) {
  const Robot robot = Robot::preset("paper");
  const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
  for (const double x : {1e200, 1e300, -1e160}) {
    const double excess = robot.reach_excess(identity, Eigen::Vector3d(x, 0.0, 0.0));
    ASSERT_TRUE(std::isfinite(excess)) << x;
    EXPECT_NEAR(excess / std::abs(x), 1.0, 1e-9) << x;
  }
  // Unchanged for ordinary points: 0 inside, about distance minus reach outside.
  EXPECT_EQ(robot.reach_excess(identity, Eigen::Vector3d(0.3, 0.1, 0.5)), 0.0);
  EXPECT_GT(robot.reach_excess(identity, Eigen::Vector3d(2.0, 0.0, 0.5)), 1.0);
}

// A huge reference at a wrist singularity: theta4 comes from it, and theta6 from theta4. Both
// must use one and the same angle (std::cos reduces by the true pi, wrap_angle by the double
// 2*pi; for 1e300 those differ completely).
TEST(IkExtremes, HugeReferenceAtAWristSingularityStillReproducesThePose) {
  const Robot robot = Robot::preset("paper");
  const Pose pose = robot.fk(Vector6d::Zero());  // theta5 = 0
  for (const double r : {1e300, -3e200, 1e12, 123456.789}) {
    const Vector6d reference = Vector6d::Constant(r);
    const IkSolution s = solve_ik(robot, pose, &reference);
    int valid = 0;
    for (int b = 0; b < kBranches; ++b) {
      if (!s.valid[b]) continue;
      ++valid;
      EXPECT_LT(pose_error(robot.fk(s.q[b]), pose), 1e-9) << "reference " << r << ", " << kBranchNames[b];
    }
    EXPECT_GT(valid, 0) << r;
  }
}

TEST(IkExtremes, RobotRefusesAbsurdLinkLengthsNamingTheParameter) {
  const Robot paper = Robot::preset("paper");
  auto message = [&](DHTable dh) -> std::string {
    try {
      Robot robot(dh, paper.limits());
    } catch (const InvalidArgument& e) {
      return e.what();
    }
    return "";
  };
  DHTable dh = paper.dh();
  dh.a[1] = 3e154;
  EXPECT_NE(message(dh).find("robot.a[1] (joint 2) must be at most 10000 m"), std::string::npos) << message(dh);
  EXPECT_NE(message(dh).find(", got 3.0000000000000003e+154"), std::string::npos) << message(dh);
  dh = paper.dh();
  dh.d[5] = -2e4;
  EXPECT_NE(message(dh).find("robot.d[5] (joint 6)"), std::string::npos) << message(dh);
  // The bound itself is accepted, and the robot works at that scale.
  dh = paper.dh();
  for (double& a : dh.a) a *= kMaxLinkLength / 0.3;
  for (double& d : dh.d) d *= kMaxLinkLength / 0.37;
  const Robot big(dh, paper.limits());
  const Vector6d q = (Vector6d() << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6).finished();
  const IkSolution s = solve_ik(big, big.fk(q));
  int valid = 0;
  for (int b = 0; b < kBranches; ++b) {
    if (!s.valid[b]) continue;
    ++valid;
    EXPECT_LT(pose_error(big.fk(s.q[b]), big.fk(q)), 1e-9 * kMaxLinkLength) << kBranchNames[b];
  }
  EXPECT_GT(valid, 0);
}

// Arm stretched (elbow singular) with theta5 = 0 (wrist singular): the elbow's sqrt(eps) error
// makes |sin theta5| ~ 3e-8, which once hid the wrist singularity, so theta4 was noise instead
// of the reference's and the only solution within the limits was missed.
TEST(IkExtremes, ElbowAndWristSingularAtOnceFindsTheSolutionWithinLimits) {
  DHTable dh;
  dh.alpha = {kHalfPi, 0, kHalfPi, kHalfPi, kHalfPi, 0};
  dh.a = {0, 18.641172293407017, 0, 0, 0, 0};
  dh.d = {0, 0, 0, -1, 0, 0};
  dh.offset = {0, 0, kHalfPi, kHalfPi, 0, 0};
  JointLimits limits;
  limits.lower = {-1, 0, -1, -1, -1, -4};
  limits.upper = {1, 2, 1, 1, 1, -3};
  const Robot robot(dh, limits);
  const Vector6d q0 = (Vector6d() << 0, 1, 0, 0, 0, -kPi).finished();
  ASSERT_TRUE(robot.within_limits(q0));
  const Pose pose = robot.fk(q0);
  const IkSolution s = solve_ik(robot, pose, &q0);
  int valid = 0;
  for (int b = 0; b < kBranches; ++b) {
    if (!s.valid[b]) continue;
    ++valid;
    EXPECT_TRUE(s.singular[b] & kElbowSingular) << kBranchNames[b];
    EXPECT_TRUE(s.singular[b] & kWristSingular) << kBranchNames[b];
    EXPECT_LT(pose_error(robot.fk(s.q[b]), pose), 1e-6) << kBranchNames[b];
  }
  EXPECT_GT(valid, 0);
  // The kernels decide that pose the same way (zero reference there, as without one here).
  const IkSolution no_reference = solve_ik(robot, pose);
  std::vector<double> positions;
  for (int i = 0; i < 16; ++i) positions.insert(positions.end(), {pose(0, 3), pose(1, 3), pose(2, 3)});
  on_every_variant([&](const std::string& variant) {
    std::vector<std::uint8_t> kernel(kBranches * 16);
    branch_validity(robot, pose.topLeftCorner<3, 3>(), positions.data(), 16, kernel.data());
    for (int i = 0; i < 16; ++i)
      for (int b = 0; b < kBranches; ++b)
        ASSERT_EQ(kernel[i * kBranches + b], no_reference.valid[b]) << variant << " branch " << kBranchNames[b];
  });
}

// A rotation orthonormal only to ~5e-9 (check_pose accepts 1e-6) with theta5 ~ 4e-9, just
// above the singular threshold: theta4 and theta6 each came from a small row or column of M,
// so each carried an independent error of ~1 rad and FK missed the pose by 0.96 (found by
// the hypothesis profile "long").
TEST(IkExtremes, NearlyOrthonormalPoseNearAWristSingularityIsMet) {
  const Robot robot = Robot::preset("paper");
  const double e = 2.5e-9;
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() << 1, e, e, e, -1 + 2e-9, e, e, e, -1 + 2e-9;
  pose.topRightCorner<3, 1>() << 0.51136, 0.0, -0.035;
  check_pose(pose, "T");
  const IkSolution s = solve_ik(robot, pose);
  int reachable = 0;
  for (int b = 0; b < kBranches; ++b) {
    if (!s.reachable[b]) continue;
    ++reachable;
    EXPECT_EQ(s.singular[b] & kWristSingular, 0) << kBranchNames[b];  // above the threshold: the general formula
    EXPECT_LT(pose_error(robot.fk(s.q[b]), pose), 1e-7) << kBranchNames[b];
  }
  EXPECT_GT(reachable, 0);
}

}  // namespace
}  // namespace bezga
