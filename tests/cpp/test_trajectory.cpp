// TOPP-RA time parameterization (trajectory.hpp) and its spline (spline.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/trajectory/spline.hpp"
#include "bezga/trajectory/trajectory.hpp"

namespace bezga {
namespace {

TEST(CubicSpline, ReproducesACubicExactly) {
  // Not-a-knot conditions make the spline of a cubic's samples the cubic itself, on uneven knots too.
  Eigen::VectorXd s(7);
  s << 0.0, 0.1, 0.35, 0.4, 0.6, 0.9, 1.0;
  RowMatrixXd y(7, 2);
  auto f = [](double x) { return 2 * x * x * x - x * x + 0.5 * x - 3; };
  for (int i = 0; i < 7; ++i) y(i, 0) = f(s[i]), y(i, 1) = -f(s[i]);
  const CubicSpline spline(s, y);
  for (double x : {0.0, 0.05, 0.2, 0.37, 0.5, 0.77, 0.95, 1.0}) {
    double v[2], d1[2], d2[2];
    spline.evaluate(x, v, d1, d2);
    EXPECT_NEAR(v[0], f(x), 1e-12) << x;
    EXPECT_NEAR(d1[0], 6 * x * x - 2 * x + 0.5, 1e-11) << x;
    EXPECT_NEAR(d2[0], 12 * x - 2, 1e-10) << x;
    EXPECT_NEAR(v[1], -f(x), 1e-12) << x;
  }
}

TEST(CubicSpline, RefusesBadKnots) {
  Eigen::VectorXd s(3);
  s << 0.0, 0.5, 0.5;
  EXPECT_THROW(CubicSpline(s, RowMatrixXd::Zero(3, 1)), InvalidArgument);
  s << 0.0, 0.5, 1.0;
  EXPECT_THROW(CubicSpline(s, RowMatrixXd::Zero(2, 1)), InvalidArgument);
}

Robot paper() { return Robot::preset("paper-limited"); }

TrajectoryLimits limits(double v, double a) {
  TrajectoryLimits l;
  l.max_velocity.fill(v);
  l.max_acceleration.fill(a);
  return l;
}

JointPath line_path(int n, double length) {
  JointPath q = JointPath::Zero(n, kJoints);
  for (int i = 0; i < n; ++i) q(i, 0) = length * i / (n - 1.0), q(i, 1) = -0.5, q(i, 2) = 0.3;
  return q;
}

TEST(Trajectory, OneJointMoveIsTheBangBangProfile) {
  // Joint 1 over 2 rad at 1 rad/s and 2 rad/s^2: accelerate 0.5 s, cruise 1.5 s, brake 0.5 s: 2.5 s.
  const Trajectory t = time_parameterize(paper(), line_path(1001, 2.0), limits(1.0, 2.0), 250);
  EXPECT_NEAR(t.optimal_duration, 2.5, 2.5e-3);
  EXPECT_GE(t.duration, t.optimal_duration - 1e-12);
  EXPECT_LT(t.duration, t.optimal_duration + 1.0 / 250 + 1e-12);
  // Short move: never reaches the speed, T = 2 sqrt(L / a).
  const Trajectory short_move = time_parameterize(paper(), line_path(1001, 0.2), limits(1.0, 2.0), 250);
  EXPECT_NEAR(short_move.optimal_duration, 2 * std::sqrt(0.2 / 2.0), 1e-3);
}

JointPath curved_path(int n) {
  JointPath q(n, kJoints);
  for (int i = 0; i < n; ++i) {
    const double s = i / (n - 1.0);
    for (int j = 0; j < kJoints; ++j)
      q(i, j) = 0.4 * std::sin(kPi * s * (j + 1) / 3.0 + j) + 0.8 * s * (j % 2 ? -1 : 1);
  }
  return q;
}

TEST(Trajectory, RespectsTheLimitsAndStartsAndEndsAtRest) {
  TrajectoryLimits l = limits(1.5, 4.0);
  l.max_velocity[3] = 0.7;  // one slow joint
  const Trajectory t = time_parameterize(paper(), curved_path(1000), l, 500);
  const Eigen::Index k = t.t.size();
  ASSERT_GT(k, 10);
  EXPECT_DOUBLE_EQ(t.t[k - 1], t.duration);
  EXPECT_NEAR(t.t[1] - t.t[0], 1.0 / 500, 1e-15);
  EXPECT_EQ(t.qd.row(0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(t.qd.row(k - 1).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(t.s[0], 0.0);
  EXPECT_EQ(t.s[k - 1], 1.0);
  // Every streamed sample within the limits (the guard after TOPP-RA's collocation), to 1e-9.
  for (Eigen::Index i = 0; i < k; ++i)
    for (int j = 0; j < kJoints; ++j) {
      EXPECT_LE(std::abs(t.qd(i, j)), l.max_velocity[j] * (1 + 1e-9)) << i << " " << j;
      EXPECT_LE(std::abs(t.qdd(i, j)), l.max_acceleration[j] * (1 + 1e-9)) << i << " " << j;
    }
  // Finite differences of the streamed positions agree with qd: a controller sees these limits.
  for (Eigen::Index i = 1; i + 1 < k; ++i)
    for (int j = 0; j < kJoints; ++j)
      EXPECT_LE(std::abs(t.q(i + 1, j) - t.q(i - 1, j)) * 500 / 2, l.max_velocity[j] * 1.001) << i << " " << j;
  // The path itself: q(0) and q(T) are the path's ends.
  const JointPath path = curved_path(1000);
  EXPECT_NEAR((t.q.row(0) - path.row(0)).norm(), 0, 1e-12);
  EXPECT_NEAR((t.q.row(k - 1) - path.row(999)).norm(), 0, 1e-12);
}

TEST(Trajectory, ACoarseGridOnACurvedPathStillKeepsEverySampleWithinTheLimits) {
  // 25 grid points on a path that turns every joint: between grid points the collocated
  // constraints alone overshoot; the guard slows the motion until no sample does.
  const TrajectoryLimits l = limits(1.0, 2.0);
  const Trajectory t = time_parameterize(paper(), curved_path(25), l, 1000);
  double worst_v = 0, worst_a = 0;
  for (Eigen::Index i = 0; i < t.t.size(); ++i)
    for (int j = 0; j < kJoints; ++j) {
      worst_v = std::max(worst_v, std::abs(t.qd(i, j)) / l.max_velocity[j]);
      worst_a = std::max(worst_a, std::abs(t.qdd(i, j)) / l.max_acceleration[j]);
    }
  EXPECT_LE(worst_v, 1 + 1e-9);
  EXPECT_LE(worst_a, 1 + 1e-9);
  EXPECT_GT(std::max(worst_v, worst_a), 0.97);  // still time-optimal in spirit: some limit is met
  EXPECT_GE(t.duration, t.optimal_duration);
  EXPECT_LT(t.duration, 1.5 * t.optimal_duration);
}

TEST(Trajectory, ToolSpeedLimitHolds) {
  const TrajectoryLimits free = limits(3.0, 10.0);
  TrajectoryLimits slow = free;
  slow.max_tool_speed = 0.1;
  const Trajectory fast = time_parameterize(paper(), curved_path(800), free);
  const Trajectory limited = time_parameterize(paper(), curved_path(800), slow);
  ASSERT_GT(fast.tool_speed.maxCoeff(), 0.1);
  EXPECT_LE(limited.tool_speed.maxCoeff(), 0.1 * (1 + 1e-9));
  EXPECT_GT(limited.duration, fast.duration);
}

TEST(Trajectory, RobotLimitsAreThePresetsSpeeds) {
  const Robot r = paper();
  EXPECT_NEAR(r.max_velocity()[0], 156 * kPi / 180, 1e-15);
  EXPECT_NEAR(r.max_velocity()[5], 615 * kPi / 180, 1e-15);
  EXPECT_NEAR(r.max_acceleration()[0], kAccelerationPerVelocity * r.max_velocity()[0], 1e-15);
  const TrajectoryLimits l = robot_limits(r);
  EXPECT_EQ(l.max_velocity, r.max_velocity());
  EXPECT_TRUE(std::isinf(l.max_tool_speed));
  Joints bad = r.max_velocity();
  bad[2] = 0;
  try {
    (void)r.with_joint_speed_limits(bad, r.max_acceleration());
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("robot.max_velocity[2]"), std::string::npos) << e.what();
  }
  Joints nan_acc = r.max_acceleration();
  nan_acc[4] = std::nan("");
  EXPECT_THROW((void)r.with_joint_speed_limits(r.max_velocity(), nan_acc), InvalidArgument);
}

void expect_message(const std::function<void()>& f, const std::string& field) {
  try {
    f();
    FAIL() << "no throw for " << field;
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(Trajectory, BadInputNamesTheArgument) {
  const Robot r = paper();
  const JointPath q = curved_path(50);
  TrajectoryLimits l = limits(1, 1);
  l.max_velocity[4] = -1;
  expect_message([&] { time_parameterize(r, q, l); }, "max_velocity[4]");
  l = limits(1, 1);
  l.max_acceleration[0] = std::numeric_limits<double>::infinity();
  expect_message([&] { time_parameterize(r, q, l); }, "max_acceleration[0]");
  l = limits(1, 1);
  l.max_tool_speed = 0;
  expect_message([&] { time_parameterize(r, q, l); }, "max_tool_speed");
  expect_message([&] { time_parameterize(r, q, limits(1, 1), 0.0); }, "rate");
  expect_message([&] { time_parameterize(r, q, limits(1, 1), std::nan("")); }, "rate");
  expect_message([&] { time_parameterize(r, q.topRows(1), limits(1, 1)); }, "q must have at least 2");
  JointPath bad = q;
  bad(7, 2) = std::nan("");
  expect_message([&] { time_parameterize(r, bad, limits(1, 1)); }, "q[7][2]");
  Eigen::VectorXd s = Eigen::VectorXd::LinSpaced(50, 0, 1);
  s[10] = s[9];
  expect_message([&] { time_parameterize(r, q, s, limits(1, 1)); }, "s must increase");
  expect_message([&] { time_parameterize(r, q, limits(1e-6, 1e-6), 1e5); }, "rate");  // 10^7 samples and more
  ExecutableReport not_executable;
  not_executable.coverage = 0.5;
  expect_message([&] { time_parameterize(r, not_executable, limits(1, 1)); }, "not executable");
  not_executable.coverage = 1;  // covered, but off the path between samples 3 and 4
  not_executable.within_precision = false;
  not_executable.position_deviation = 0.002;
  not_executable.position_deviation_index = 3;
  expect_message([&] { time_parameterize(r, not_executable, limits(1, 1)); }, "leaves the path by 0.002 m (points 3-4");
}

// Limits whose squares underflowed (1e-200) or overflowed (1e200) once gave one sample of
// duration 0, as if the path stood still: now refused, naming the field and the range.
TEST(Trajectory, LimitsOutsideTheExactRangeAreRefusedNamingTheField) {
  const Robot r = paper();
  const JointPath q = curved_path(50);
  for (double bad : {1e-200, 1e-300, 1e-7, 2e6, 1e200, 1e308}) {
    expect_message([&] { time_parameterize(r, q, limits(bad, 1)); },
                   "max_velocity[0] must be between 1e-06 and 1e+06 rad/s, got");
    expect_message([&] { time_parameterize(r, q, limits(1, bad)); },
                   "max_acceleration[0] must be between 1e-06 and 1e+06");
    TrajectoryLimits tool = limits(1, 1);
    tool.max_tool_speed = bad;
    expect_message([&] { time_parameterize(r, q, tool); }, "max_tool_speed must be between 1e-06 and 1e+06 m/s");
  }
  expect_message([&] { time_parameterize(r, q, limits(1e200, 1e200)); }, "max_velocity[0]");
  expect_message(
      [&] {
        r.with_joint_speed_limits(Joints{1e-200, 1, 1, 1, 1, 1}, Joints{1, 1, 1, 1, 1, 1});
      },
      "robot.max_velocity[0] (joint 1) must be between 1e-06 and 1e+06 rad/s, got 1e-200");
  expect_message(
      [&] {
        r.with_joint_speed_limits(Joints{1, 1, 1, 1, 1, 1}, Joints{1, 1, 1e308, 1, 1, 1});
      },
      "robot.max_acceleration[2] (joint 3)");
  // The ends of the range are planned, and the motion leaves the start.
  for (double edge : {kMinSpeedLimit, kMaxSpeedLimit}) {
    const Trajectory t = time_parameterize(r, q, limits(edge, edge), edge == kMinSpeedLimit ? 1e-4 : 250.0);
    EXPECT_GT(t.t.size(), 1) << edge;
    EXPECT_GT(t.duration, 0) << edge;
    EXPECT_NEAR(t.q(t.q.rows() - 1, 0), q(q.rows() - 1, 0), 1e-9) << edge;
  }
}

// Standing still is read from the path, not from bounds that can round to zero: a path whose
// derivatives are so large that no speed fits is refused, never returned as one sample at rest.
TEST(Trajectory, APathBeyondTheRangeIsRefusedNotStoodStill) {
  JointPath q = JointPath::Zero(20, kJoints);
  for (int i = 0; i < 20; ++i) q(i, 1) = 1e300 * (i / 19.0);
  expect_message([&] { time_parameterize(paper(), q, limits(1e-6, 1)); }, "q: the path's derivatives");
}

TEST(Trajectory, StandingStillIsOneSample) {
  JointPath q = JointPath::Constant(20, kJoints, 0.3);
  const Trajectory t = time_parameterize(paper(), q, limits(1, 1));
  EXPECT_EQ(t.t.size(), 1);
  EXPECT_EQ(t.duration, 0.0);
}

}  // namespace
}  // namespace bezga
