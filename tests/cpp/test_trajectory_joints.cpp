// TOPP-RA over n joints (trajectory.hpp): a seven-joint path, its limits checked by finite
// differences of the streamed samples, and the six-joint answers unchanged.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/trajectory/trajectory.hpp"

namespace bezga {
namespace {

// FNV-1a over the bytes of every double: a fingerprint of the exact answer.
std::uint64_t joints_traj_hash(const Trajectory& t) {
  std::uint64_t h = 1469598103934665603ull;
  auto add = [&](const double* data, Eigen::Index count) {
    for (Eigen::Index i = 0; i < count; ++i) {
      std::uint64_t bits;
      std::memcpy(&bits, data + i, sizeof bits);
      for (int b = 0; b < 8; ++b) h = (h ^ ((bits >> (8 * b)) & 0xff)) * 1099511628211ull;
    }
  };
  add(t.t.data(), t.t.size());
  add(t.q.data(), t.q.size());
  add(t.qd.data(), t.qd.size());
  add(t.qdd.data(), t.qdd.size());
  add(t.s.data(), t.s.size());
  add(t.tool_speed.data(), t.tool_speed.size());
  add(t.grid_t.data(), t.grid_t.size());
  add(&t.duration, 1);
  add(&t.optimal_duration, 1);
  return h;
}

JointPath joints_curved_six(int n) {
  JointPath q(n, kJoints);
  for (int i = 0; i < n; ++i) {
    const double s = i / (n - 1.0);
    for (int j = 0; j < kJoints; ++j)
      q(i, j) = 0.4 * std::sin(kPi * s * (j + 1) / 3.0 + j) + 0.8 * s * (j % 2 ? -1 : 1);
  }
  return q;
}

// The six-joint answers are the doubles they were before TOPP-RA took n joints: these fingerprints
// were taken from the six-joint-only implementation on the same inputs (a tool-speed limit on a
// 60-point grid, and a coarse 25-point grid whose samples need the slow-down rounds).
TEST(TrajectoryJoints, SixJointAnswersAreTheSameDoubles) {
  const Robot robot = Robot::preset("paper-limited");
  TrajectoryLimits l = robot_limits(robot);
  l.max_tool_speed = 0.3;
  const Trajectory t = time_parameterize(robot, joints_curved_six(60), l, 250);
  EXPECT_EQ(t.t.size(), 841);
  EXPECT_EQ(joints_traj_hash(t), 13739646693682066883ull);
  TrajectoryLimits c;
  c.max_velocity.fill(1.0);
  c.max_acceleration.fill(2.0);
  const Trajectory coarse = time_parameterize(robot, joints_curved_six(25), c, 1000);
  EXPECT_EQ(coarse.t.size(), 3431);
  EXPECT_EQ(joints_traj_hash(coarse), 10932699234749760363ull);
}

// A seven-joint path within the iiwa 14's limits that moves every joint.
RowMatrixXd joints_curved_seven(const RedundantArm& arm, int n) {
  RowMatrixXd q(n, kRedundantJoints);
  for (int i = 0; i < n; ++i) {
    const double s = i / (n - 1.0);
    for (int j = 0; j < kRedundantJoints; ++j) {
      const double middle = 0.5 * (arm.limits().lower[j] + arm.limits().upper[j]);
      const double half = 0.5 * (arm.limits().upper[j] - arm.limits().lower[j]);
      q(i, j) = middle + 0.6 * half * std::sin(kPi * s * (j + 2) / 3.0 + j) * (j % 2 ? -1 : 1);
    }
  }
  return q;
}

TEST(TrajectoryJoints, SevenJointsKeepEveryLimitByFiniteDifferencesAndFollowThePath) {
  const RedundantArm arm = RedundantArm::preset("iiwa14");
  const RowMatrixXd path = joints_curved_seven(arm, 200);
  const double rate = 500;
  JointSpeedLimits l = robot_limits(arm);
  l.max_tool_speed = 1.0;
  const Trajectory t = time_parameterize(arm, path, Eigen::VectorXd(), l, rate);
  ASSERT_EQ(t.q.cols(), kRedundantJoints);
  const Eigen::Index k = t.t.size();
  ASSERT_GT(k, 100);
  EXPECT_EQ((t.q.row(0) - path.row(0)).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LE((t.q.row(k - 1) - path.row(path.rows() - 1)).cwiseAbs().maxCoeff(), 1e-12);
  // Finite differences of the streamed positions: the controller's view of velocity and
  // acceleration, within every joint's limit (1% for the differences' own error).
  double worst_v = 0, worst_a = 0;
  for (Eigen::Index i = 1; i + 1 < k; ++i)
    for (int j = 0; j < kRedundantJoints; ++j) {
      const double v = (t.q(i + 1, j) - t.q(i - 1, j)) * rate / 2;
      const double a = (t.q(i + 1, j) - 2 * t.q(i, j) + t.q(i - 1, j)) * rate * rate;
      worst_v = std::max(worst_v, std::abs(v) / arm.max_velocity()[j]);
      worst_a = std::max(worst_a, std::abs(a) / arm.max_acceleration()[j]);
    }
  EXPECT_LE(worst_v, 1.01);
  EXPECT_LE(worst_a, 1.01);
  EXPECT_GT(std::max(worst_v, worst_a), 0.9);  // time-optimal: some limit is reached
  // The tool speed by finite differences of the seven-joint FK.
  double worst_tool = 0;
  for (Eigen::Index i = 1; i + 1 < k; ++i) {
    const Eigen::Vector3d ahead = arm.fk(Vector7d(t.q.row(i + 1).transpose())).topRightCorner<3, 1>();
    const Eigen::Vector3d behind = arm.fk(Vector7d(t.q.row(i - 1).transpose())).topRightCorner<3, 1>();
    worst_tool = std::max(worst_tool, (ahead - behind).norm() * rate / 2);
  }
  EXPECT_LE(worst_tool, 1.0 * 1.01);
  // It passes through the path: every path sample is within one period's motion of a streamed sample.
  for (Eigen::Index i = 0; i < path.rows(); ++i) {
    double nearest = std::numeric_limits<double>::infinity();
    for (Eigen::Index m = 0; m < k; ++m) nearest = std::min(nearest, (t.q.row(m) - path.row(i)).cwiseAbs().maxCoeff());
    EXPECT_LE(nearest, arm.max_velocity()[0] / rate) << "path sample " << i;
  }
}

TEST(TrajectoryJoints, SevenJointsRefuseLimitsOfTheWrongLength) {
  const RedundantArm arm = RedundantArm::preset("iiwa14");
  const RowMatrixXd path = joints_curved_seven(arm, 20);
  JointSpeedLimits l = robot_limits(arm);
  l.max_velocity.conservativeResize(6);
  EXPECT_THROW(time_parameterize(arm, path, Eigen::VectorXd(), l), InvalidArgument);
  EXPECT_THROW(time_parameterize(arm, path.leftCols(6), Eigen::VectorXd(), robot_limits(arm)), InvalidArgument);
  JointSpeedLimits bad = robot_limits(arm);
  bad.max_acceleration[6] = 0;
  try {
    time_parameterize(arm, path, Eigen::VectorXd(), bad);
    FAIL() << "accepted a zero acceleration limit";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_acceleration[6]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bezga
