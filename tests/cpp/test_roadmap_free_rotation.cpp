// The roadmap with the rotation about the tool axis free (roadmap.hpp, plan_roadmap with
// scenario.free_axis_rotation): answers checked by the independent analysis at the rotation the
// answer's freedom gives, verdicts checked by planning every fixed rotation of the interval.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "bezga/analysis/executable.hpp"
#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/geometry/orientation.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/roadmap.hpp"
#include "test_support.hpp"

namespace bezga {
namespace {

using testing_support::resample;

constexpr double kDeg = kPi / 180;

Pose tool_pose(const Eigen::Matrix3d& r, const Eigen::Vector3d& p) {
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = r;
  pose.topRightCorner<3, 1>() = p;
  return pose;
}

// The paper's arm with joint 6 allowed only `width` around `centre`.
Robot narrow_wrist(double centre, double width) {
  const Robot p = Robot::preset("paper-limited");
  JointLimits limits = p.limits();
  limits.lower[5] = centre - width / 2;
  limits.upper[5] = centre + width / 2;
  return Robot(p.dh(), limits, p.signs(), "narrow-wrist");
}

// The tool point of a configuration of the paper's arm at R = I (its wrist centre plus d6 along z).
Eigen::Vector3d tool_at(const Robot& robot, double q1, double q2, double q3) {
  Vector6d q;
  q << q1, q2, q3, 0, 0, 0;
  return robot.frames(q)[4].topRightCorner<3, 1>() + Eigen::Vector3d(0, 0, robot.dh().d[5]);
}

TEST(RoadmapFreeRotation, SampledAnglesCoverTheIntervalNearestZeroFirst) {
  const std::vector<double> turn = roadmap_free_angles(-kPi, kPi);
  ASSERT_EQ(turn.size(), 36u);  // -180 .. 170 every 10 deg: +180 is -180's rotation
  EXPECT_EQ(turn[0], 0.0);
  for (std::size_t i = 0; i < turn.size(); ++i) {
    const double k = turn[i] / (10 * kDeg);
    EXPECT_NEAR(k, std::round(k), 1e-9) << turn[i];
    EXPECT_GE(turn[i], -kPi - 1e-12);
    EXPECT_LT(turn[i], kPi - 1e-9);
    if (i > 0) EXPECT_GE(std::abs(turn[i]), std::abs(turn[i - 1]));
  }
  const std::vector<double> part = roadmap_free_angles(0.1, 0.5);  // 5.7 .. 28.6 deg: the ends and 10, 20 deg
  ASSERT_EQ(part.size(), 4u);
  EXPECT_EQ(part.front(), 0.1);
  EXPECT_EQ(part.back(), 0.5);
  EXPECT_NEAR(part[1], 10 * kDeg, 1e-15);
  const std::vector<double> one = roadmap_free_angles(0.3, 0.3);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0], 0.3);
}

// Joint 6 limited to 150 deg centred a quarter turn away from where the fixed rotation puts it at A:
// infeasible at the fixed rotation, solvable once the tool may turn about its axis.
TEST(RoadmapFreeRotation, WristLimitOutOfReachFixedIsPlannedWithTheRotationFree) {
  const Robot paper = Robot::preset("paper-limited");
  Scenario s;  // the paper's A -> B at R = I
  const IkSolution at_a = solve_ik(paper, tool_pose(tool_rotation(s), s.start));
  int b0 = -1;
  for (int b = 0; b < kBranches && b0 < 0; ++b)
    if (at_a.valid[b]) b0 = b;
  ASSERT_GE(b0, 0);
  const Robot robot = narrow_wrist(std::remainder(at_a.q[b0][5] + kPi / 2, kTwoPi), 150 * kDeg);
  RoadmapOptions o;
  o.resolution = 0.05;
  const RoadmapResult fixed = plan_roadmap(robot, s, o);
  EXPECT_FALSE(fixed.solvable);
  EXPECT_EQ(fixed.freedom.rows(), 0);

  s.free_axis_rotation = std::array<double, 2>{-kPi, kPi};
  const RoadmapResult r = plan_roadmap(robot, s, o);
  ASSERT_TRUE(r.solvable) << to_string(r.code) << ": " << r.reason;
  ASSERT_EQ(r.freedom.rows(), r.path.rows());
  const double angle = r.freedom(0, 0);
  for (Eigen::Index i = 0; i < r.freedom.rows(); ++i) {
    EXPECT_EQ(r.freedom(i, 0), angle);  // one rotation along the path: continuous
    EXPECT_EQ(r.freedom(i, 1), 0.0);
    EXPECT_EQ(r.freedom(i, 2), 0.0);
  }
  EXPECT_NE(r.reason.find("about the tool axis"), std::string::npos) << r.reason;
  // The path's branch at A: outside joint 6's limits at the nominal rotation, within them at the answer's.
  const Eigen::Matrix3d rotation = free_orientation(tool_rotation(s), angle);
  EXPECT_FALSE(solve_ik(robot, tool_pose(tool_rotation(s), s.start)).valid[r.branch]);
  EXPECT_TRUE(solve_ik(robot, tool_pose(rotation, s.start)).valid[r.branch]);
  // The independent analysis at that rotation: executable, the tool axis the nominal one.
  EXPECT_LT((rotation.col(2) - tool_rotation(s).col(2)).norm(), 1e-12);
  const ExecutableReport a = analyse_executable(robot, resample(r.path, s.points), OrientationPath(rotation), {});
  EXPECT_TRUE(a.executable) << "coverage " << a.coverage;
}

// Joint 3's band between A and B does not depend on the rotation about the tool axis: the
// verdict for the whole turn, and each of the 36 fixed rotations on its own infeasible too.
TEST(RoadmapFreeRotation, JointThreeBandHoldsForEveryRotation) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.start = tool_at(robot, 0.3, -0.4, 148.8 * kDeg);
  s.goal = tool_at(robot, -0.3, -0.4, -148.8 * kDeg);
  s.free_axis_rotation = std::array<double, 2>{-kPi, kPi};
  RoadmapOptions o;
  o.resolution = 0.06;
  const RoadmapResult r = plan_roadmap(robot, s, o);
  EXPECT_FALSE(r.solvable);
  ASSERT_EQ(r.code, VerdictCode::joint_limit_band) << r.reason;
  EXPECT_NE(r.reason.find("for every rotation about the tool axis in [-180.0 deg, 180.0 deg]"), std::string::npos)
      << r.reason;
  EXPECT_NE(r.reason.find("(155.0, 190.0)"), std::string::npos) << r.reason;
  for (int k = -18; k < 18; ++k) {
    Scenario fixed = s;
    fixed.free_axis_rotation.reset();
    fixed.rpy = Eigen::Vector3d(0, 0, k * 10 * kDeg);  // R = Rz(k 10 deg): the turn about the tool's z at R = I
    const RoadmapResult at = plan_roadmap(robot, fixed, o);
    EXPECT_FALSE(at.solvable) << k * 10 << " deg";
    EXPECT_NE(at.code, VerdictCode::unresolved) << k * 10 << " deg: " << at.reason;
  }
}

// Query 3 of bench/compare/queries-paper-limited-down.json: the tool sideways, joint 6 would
// cross its +-180 deg limit at the fixed rotation. With the rotation free over a full turn joint
// 6 stands still and the tool turns about its axis along the path instead.
TEST(RoadmapFreeRotation, FullTurnHoldsJointSixAndTurnsTheTool) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.start = Eigen::Vector3d(0.541, 0.164, 0.124);
  s.goal = Eigen::Vector3d(-0.175, -0.3, 0.105);
  s.rpy = Eigen::Vector3d(0, kPi / 2, 0);
  const RoadmapResult fixed = plan_roadmap(robot, s);
  EXPECT_FALSE(fixed.solvable) << fixed.reason;
  s.free_axis_rotation = std::array<double, 2>{-kPi, kPi};
  const RoadmapResult r = plan_roadmap(robot, s);
  ASSERT_TRUE(r.solvable) << to_string(r.code) << ": " << r.reason;
  ASSERT_EQ(r.freedom.rows(), r.path.rows());
  const Eigen::Matrix3d nominal = tool_rotation(s);
  EXPECT_GE(r.freedom(0, 0), -kPi);
  EXPECT_LT(r.freedom(0, 0), kPi);
  double turned = 0;
  for (Eigen::Index i = 0; i < r.path.rows(); ++i) {
    const Vector6d q = r.joints.row(i).transpose();
    EXPECT_TRUE(robot.within_limits(q)) << i;
    EXPECT_EQ(q[5], r.joints(0, 5)) << i;  // joint 6 stands still
    // The joints put the tool at the vertex with the rotation the freedom gives, the axis the
    // nominal one (to the grid's float angles: 1e-6).
    const Pose t = robot.fk(q);
    EXPECT_LT((t.topRightCorner<3, 1>() - r.path.row(i).transpose()).norm(), 1e-6) << i;
    const Eigen::Matrix3d expected = free_orientation(nominal, r.freedom(i, 0));
    EXPECT_LT((t.topLeftCorner<3, 3>() - expected).norm(), 1e-6) << i;
    EXPECT_LT((t.block<3, 1>(0, 2) - nominal.col(2)).norm(), 1e-6) << i;
    EXPECT_EQ(r.freedom(i, 1), 0.0);
    EXPECT_EQ(r.freedom(i, 2), 0.0);
    if (i > 0) {
      const double step = std::abs(r.freedom(i, 0) - r.freedom(i - 1, 0));
      EXPECT_LT(step, 0.3) << i;  // continuous: a grid step's worth, never a wrap
      turned += step;
      EXPECT_LT((r.joints.row(i) - r.joints.row(i - 1)).cwiseAbs().maxCoeff(), 0.3) << i;
    }
  }
  EXPECT_GT(turned, 0.1);  // the tool did turn about its axis
}

TEST(RoadmapFreeRotation, FixedRotationLeavesTheAnswerAsItWas) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.obstacles = {Box::from_limits(0.12, 0.0, 0.52, 0.2, 0.1, 0.58)};
  RoadmapOptions o;
  o.resolution = 0.05;
  const RoadmapResult fixed = plan_roadmap(robot, s, o);
  s.free_axis_rotation = std::array<double, 2>{0.0, 0.0};  // free, but only the nominal rotation
  const RoadmapResult zero = plan_roadmap(robot, s, o);
  EXPECT_EQ(fixed.code, zero.code);
  ASSERT_EQ(fixed.path.rows(), zero.path.rows());
  EXPECT_TRUE(fixed.path == zero.path);
  EXPECT_TRUE(fixed.joints == zero.joints);
  EXPECT_EQ(fixed.freedom.rows(), 0);
  ASSERT_EQ(zero.freedom.rows(), zero.path.rows());
  EXPECT_TRUE((zero.freedom.array() == 0).all());
}

TEST(RoadmapFreeRotation, DeterministicCachedOrNot) {
  const Robot robot = narrow_wrist(1.0, 60 * kDeg);
  Scenario s;
  s.free_axis_rotation = std::array<double, 2>{-kPi, kPi};
  RoadmapOptions fresh;
  fresh.resolution = 0.05;
  fresh.use_cache = false;
  RoadmapOptions cached = fresh;
  cached.use_cache = true;
  const RoadmapResult x = plan_roadmap(robot, s, fresh), y = plan_roadmap(robot, s, cached),
                      z = plan_roadmap(robot, s, cached);
  EXPECT_TRUE(z.cached);
  for (const RoadmapResult* r : {&y, &z}) {
    EXPECT_EQ(r->code, x.code);
    EXPECT_EQ(r->reason, x.reason);
    EXPECT_TRUE(r->path == x.path);
    EXPECT_TRUE(r->freedom == x.freedom);
  }
}

TEST(RoadmapFreeRotation, RefusesATiltItDoesNotSearch) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.tilt_tolerance = 0.05;
  s.free_axis_rotation = std::array<double, 2>{-1.0, 1.0};  // a part of a turn: sampled, not searched with a tilt
  try {
    plan_roadmap(robot, s);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.tilt_tolerance"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bezga
