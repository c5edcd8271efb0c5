// The executable-path analysis: continuity through wrist flips, +-pi wraps and the step
// limit; singularity margins against closed-form values; bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <utility>

#include "bezga/analysis/executable.hpp"
#include "bezga/collision/capsules.hpp"
#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"

namespace bezga {
namespace {

// A path that moves one joint linearly from q0 to q0 + delta e_joint: the tool positions of
// n points, and the orientation path between its end rotations (a rotation about one fixed
// axis by an angle linear in s, which is exactly what the slerp gives for |delta| < pi).
struct JointLine {
  Points points;
  OrientationPath orientation{Eigen::Matrix3d::Identity()};
};
JointLine joint_line(const Robot& robot, const Vector6d& q0, int joint, double delta, int n) {
  JointLine line;
  line.points.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    Vector6d q = q0;
    q[joint] += delta * i / (n - 1);
    line.points.row(i) = robot.fk(q).topRightCorner<3, 1>().transpose();
  }
  Vector6d q1 = q0;
  q1[joint] += delta;
  line.orientation = OrientationPath(robot.fk(q0).topLeftCorner<3, 3>(), robot.fk(q1).topLeftCorner<3, 3>());
  return line;
}

// The branch whose unreferenced IK angles equal q (up to 2 pi).
int branch_of(const Robot& robot, const Vector6d& q) {
  const IkSolution s = solve_ik(robot, robot.fk(q));
  for (int b = 0; b < kBranches; ++b) {
    if (!s.reachable[b]) continue;
    double worst = 0;
    for (int j = 0; j < kJoints; ++j) worst = std::max(worst, std::abs(wrap_angle(s.q[b][j] - q[j])));
    if (worst < 1e-9) return b;
  }
  return -1;
}

const Vector6d kGeneral = (Vector6d() << 0.3, -0.6, 0.5, 0.7, 0.9, -0.4).finished();

TEST(Executable, SmoothJointMotionIsExecutableAndItsAnglesAreRecovered) {
  const Robot robot = Robot::preset("paper-limited");
  const JointLine line = joint_line(robot, kGeneral, 4, 0.5, 201);  // theta5 0.9 -> 1.4
  const ExecutableReport r = analyse_executable(robot, line.points, line.orientation, {});
  const int b = branch_of(robot, kGeneral);
  ASSERT_GE(b, 0);
  EXPECT_TRUE(r.executable);
  EXPECT_EQ(r.branch_coverage[b], 1.0);
  EXPECT_EQ(r.coverage, 1.0);
  EXPECT_EQ(r.first, 0);
  EXPECT_EQ(r.last, 200);
  EXPECT_DOUBLE_EQ(r.max_joint_step, 0.02 * 999 / 200);
  // The best branch has the smallest joint-space length; ours moves one joint by 0.5 rad.
  EXPECT_LE(r.joint_length, 0.5 + 1e-9);
  if (r.best_branch == b) {
    for (int i = 0; i < 201; ++i) {
      Vector6d q = kGeneral;
      q[4] += 0.5 * i / 200;
      ASSERT_LT((r.joint_angles.row(i).transpose() - q).cwiseAbs().maxCoeff(), 1e-9) << "point " << i;
    }
    EXPECT_NEAR(r.joint_length, 0.5, 1e-9);
    EXPECT_NEAR(r.largest_step, 0.5 / 200, 1e-9);
    EXPECT_NEAR(r.largest_step_per_joint[4], 0.5 / 200, 1e-9);
    EXPECT_LT(r.largest_step_per_joint[0], 1e-9);
  }
  EXPECT_TRUE(std::isinf(r.arm_clearance));  // no boxes
  EXPECT_EQ(r.arm_clearance_index, -1);
}

TEST(Executable, ThroughTheWristSingularityOnlyWithWristCrossing) {
  const Robot robot = Robot::preset("paper-limited");
  Vector6d q0 = kGeneral;
  q0[4] = 0.3;
  const JointLine line = joint_line(robot, q0, 4, -0.6, 201);  // theta5 0.3 -> -0.3 through 0
  const int b = branch_of(robot, q0);
  ASSERT_GE(b, 0);
  ASSERT_EQ(b % 2, 0);  // sin theta5 > 0: no flip
  // Strictly per branch: where theta5 changes sign the no-flip solution jumps by pi in theta4
  // and theta6, and so does its flip partner: neither covers the path.
  ExecutableOptions strict;
  strict.wrist_crossing = false;
  const ExecutableReport r = analyse_executable(robot, line.points, line.orientation, {}, strict);
  EXPECT_LT(r.branch_coverage[b], 0.51);
  EXPECT_GT(r.branch_coverage[b], 0.49);
  EXPECT_LT(r.branch_coverage[b + 1], 0.51);
  // The joint motion itself is smooth: with wrist crossing the walk passes onto the partner.
  const ExecutableReport crossing = analyse_executable(robot, line.points, line.orientation, {});
  EXPECT_EQ(crossing.branch_coverage[b], 1.0);
  // Off the singularity (theta5 0.3 -> 0.05) the branch is continuous either way.
  const JointLine half = joint_line(robot, q0, 4, -0.25, 201);
  EXPECT_EQ(analyse_executable(robot, half.points, half.orientation, {}, strict).branch_coverage[b], 1.0);
}

// Near the wrist singularity (theta5 = 0.05) a small turn of the tool (theta4 + pi/2 with
// theta6 - pi/2) needs theta4 to turn by at least pi/2 in any wrist solution: a wrist flip.
TEST(Executable, WristFlipBreaksOnTheStepLimitWithOrWithoutCrossing) {
  const Robot robot = Robot::preset("paper-limited");
  Vector6d qa = kGeneral, qb = kGeneral;
  qa[4] = qb[4] = 0.05;
  qb[3] += kPi / 2;
  qb[5] -= kPi / 2;
  const Pose ta = robot.fk(qa), tb = robot.fk(qb);
  const OrientationPath orientation(ta.topLeftCorner<3, 3>(), tb.topLeftCorner<3, 3>());
  const Eigen::AngleAxisd turn(ta.topLeftCorner<3, 3>().transpose() * tb.topLeftCorner<3, 3>());
  ASSERT_LT(turn.angle(), 0.1);  // the tool barely turns
  const int n = 21;
  const Eigen::Vector3d wrist = robot.wrist_center(ta.topLeftCorner<3, 3>(), ta.topRightCorner<3, 1>());
  Points points(n, 3);
  for (int i = 0; i < n; ++i)  // the wrist centre stays put: the tool point swings about it
    points.row(i) = (wrist + orientation.at(i, n) * robot.geometry().tool_in_wrist).transpose();
  const int b = branch_of(robot, qa);
  ASSERT_GE(b, 0);
  ExecutableOptions options;
  options.max_joint_step = 0.05;  // below (pi / 2) / 20
  for (const bool crossing : {true, false}) {
    options.wrist_crossing = crossing;
    const ExecutableReport r = analyse_executable(robot, points, orientation, {}, options);
    EXPECT_LT(r.branch_coverage[b], 1.0) << "crossing " << crossing;      // (other arm configurations are far from
    EXPECT_LT(r.branch_coverage[b ^ 1], 1.0) << "crossing " << crossing;  // the singularity and need not flip)
  }
  options.max_joint_step = 2.0;  // a loose limit lets it through
  EXPECT_EQ(analyse_executable(robot, points, orientation, {}, options).branch_coverage[b], 1.0);
}

// theta_j crosses +pi (2.9 -> 3.4): with limits [-pi, pi] the branch must jump by 2 pi; with
// [-2 pi, 2 pi] the 2 pi alternative nearest the previous angle continues it.
class PiWrap : public ::testing::TestWithParam<int> {};

TEST_P(PiWrap, BreaksWithinPlusMinusPiButNotWithWiderLimits) {
  const int joint = GetParam();
  const Robot narrow = Robot::preset("paper");
  JointLimits wide_limits = narrow.limits();
  wide_limits.lower[joint] = -2 * kPi;
  wide_limits.upper[joint] = 2 * kPi;
  const Robot wide(narrow.dh(), wide_limits, "wide");
  Vector6d q0 = kGeneral;
  q0[joint] = 2.9;
  const JointLine line = joint_line(narrow, q0, joint, 0.5, 101);
  const int b = branch_of(narrow, q0);
  ASSERT_GE(b, 0);

  const ExecutableReport r_narrow = analyse_executable(narrow, line.points, line.orientation, {});
  EXPECT_LT(r_narrow.branch_coverage[b], 1.0);
  EXPECT_GT(r_narrow.branch_coverage[b], 0.4);  // 2.9 .. pi is 0.24 / 0.5 of the way

  const ExecutableReport r_wide = analyse_executable(wide, line.points, line.orientation, {});
  EXPECT_EQ(r_wide.branch_coverage[b], 1.0);
  EXPECT_TRUE(r_wide.executable);
  if (r_wide.best_branch == b) EXPECT_NEAR(r_wide.joint_angles(100, joint), 3.4, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(WristJoints, PiWrap, ::testing::Values(3, 5));

TEST(Executable, MaxJointStepIsRespected) {
  const Robot robot = Robot::preset("paper-limited");
  const int n = 51;
  const double delta = 0.4, step = delta / (n - 1);  // joint 1 moves 0.008 rad per point
  const JointLine line = joint_line(robot, kGeneral, 0, delta, n);
  const int b = branch_of(robot, kGeneral);
  ExecutableOptions options;
  options.max_joint_step = step * (1 + 1e-6);
  const ExecutableReport just_above = analyse_executable(robot, line.points, line.orientation, {}, options);
  EXPECT_EQ(just_above.branch_coverage[b], 1.0);
  EXPECT_EQ(just_above.max_joint_step, options.max_joint_step);
  options.max_joint_step = step * (1 - 1e-6);
  const ExecutableReport just_below = analyse_executable(robot, line.points, line.orientation, {}, options);
  EXPECT_EQ(just_below.branch_coverage[b], 1.0 / n);  // every step breaks: stretches of one point
  EXPECT_FALSE(just_below.executable);
}

// Margins against values from the forward kinematics (frames), not the IK's own geometry:
// for the paper arm (d2 = d3 = 0) the wrist centre is o4, joint 2's axis passes through o1.
TEST(Executable, SingularityMarginsMatchClosedFormValues) {
  const Robot robot = Robot::preset("paper");
  const double a2 = 0.3, forearm = std::hypot(0.11136, 0.3);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-2.5, 2.5);
  for (int trial = 0; trial < 20; ++trial) {
    Vector6d q;
    for (int j = 0; j < kJoints; ++j) q[j] = angle(rng);
    const auto f = robot.frames(q);
    Points two(2, 3);  // the same pose twice
    two.row(0) = two.row(1) = f[6].topRightCorner<3, 1>().transpose();
    const ExecutableReport r = analyse_executable(robot, two, OrientationPath(f[6].topLeftCorner<3, 3>()), {});
    ASSERT_TRUE(r.executable);
    // Every reachable branch covers a constant path; the margins are those of the best one.
    const Vector6d qb = r.joint_angles.row(0).transpose();
    const auto fb = robot.frames(qb);
    ASSERT_LT((fb[6] - f[6]).cwiseAbs().maxCoeff(), 1e-9);
    const Eigen::Vector3d wrist = fb[4].topRightCorner<3, 1>(), shoulder = fb[1].topRightCorner<3, 1>();
    const double reach = (wrist - shoulder).norm();
    EXPECT_NEAR(r.wrist_margin, std::abs(std::sin(qb[4])), 1e-9);
    EXPECT_NEAR(r.elbow_margin, std::min(reach - std::abs(a2 - forearm), a2 + forearm - reach), 1e-9);
    EXPECT_NEAR(r.shoulder_margin, std::hypot(wrist.x(), wrist.y()), 1e-9);
    EXPECT_EQ(r.wrist_margin_index, 0);
  }
  // Stretched arm (theta3 = -phi3: gamma = 0): elbow margin 0, where ik.cpp flags it singular.
  Vector6d stretched = kGeneral;
  stretched[2] = -std::atan2(-0.3, 0.11136);
  const Pose t = robot.fk(stretched);
  Points two(2, 3);
  two.row(0) = two.row(1) = t.topRightCorner<3, 1>().transpose();
  const ExecutableReport r = analyse_executable(robot, two, OrientationPath(t.topLeftCorner<3, 3>()), {});
  EXPECT_NEAR(r.elbow_margin, 0.0, 1e-9);
  EXPECT_TRUE(solve_ik(robot, t).singular[r.best_branch] & kElbowSingular);

  // Wrist centre on the base axis, (0, 0, 0.6) with R = I (the tool 0.105 above it): shoulder
  // margin 0, where ik.cpp flags the shoulder singular; reached over the back, 0.25 m from o1.
  Points above(2, 3);
  above << 0, 0, 0.705, 0, 0, 0.705;
  const ExecutableReport s = analyse_executable(robot, above, OrientationPath(Eigen::Matrix3d::Identity()), {});
  ASSERT_GE(s.best_branch, 0);
  EXPECT_EQ(s.shoulder_margin, 0.0);
  Pose on_axis = Pose::Identity();
  on_axis(2, 3) = 0.705;
  EXPECT_TRUE(solve_ik(robot, on_axis).singular[s.best_branch] & kShoulderSingular);
  EXPECT_NEAR(s.elbow_margin,
              std::min(std::hypot(0.1, 0.23) - std::abs(a2 - forearm), a2 + forearm - std::hypot(0.1, 0.23)), 1e-9);
}

TEST(Executable, ClearanceAlongTheStretchComesFromFcl) {
  const Robot robot = Robot::preset("paper-limited");
  const JointLine line = joint_line(robot, kGeneral, 0, 0.4, 41);
  const std::vector<Box> boxes = {Box::from_limits(0.5, -0.2, 0.0, 0.7, 0.2, 0.2),
                                  Box::from_limits(-1, -1, -1, 1, 1, -0.9)};
  const ExecutableReport r = analyse_executable(robot, line.points, line.orientation, boxes);
  ASSERT_TRUE(r.executable);
  double smallest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 41; ++i) {
    const ArmClearance c = arm_clearance_fcl(arm_capsules(robot, r.joint_angles.row(i).transpose()), boxes);
    EXPECT_EQ(r.clearance[i], c.clearance);
    smallest = std::min(smallest, c.clearance);
  }
  EXPECT_EQ(r.arm_clearance, smallest);
  EXPECT_EQ(r.clearance[r.arm_clearance_index], smallest);
  EXPECT_GE(r.arm_clearance_box, 0);
  EXPECT_GE(r.arm_clearance_link, 0);
}

TEST(Executable, NoBranchAnywhereGivesAnEmptyReport) {
  const Robot robot = Robot::preset("paper-limited");
  Points far(2, 3);
  far << 2, 0, 0, 2, 0.1, 0;
  const ExecutableReport r = analyse_executable(robot, far, OrientationPath(Eigen::Matrix3d::Identity()), {});
  EXPECT_FALSE(r.executable);
  EXPECT_EQ(r.best_branch, -1);
  EXPECT_EQ(r.coverage, 0.0);
  EXPECT_TRUE(std::isnan(r.joint_angles(0, 0)));
  EXPECT_NEAR(r.cartesian_length, 0.1, 1e-15);
  EXPECT_EQ(r.position_deviation_index, -1);  // no segment checked, the limits still reported
  EXPECT_EQ(r.deviation_evaluations, 0);
  EXPECT_EQ(r.position_precision, 1e-3);
}

void expect_invalid(const std::function<void()>& call, const std::string& needle) {
  try {
    call();
    FAIL() << "no InvalidArgument; expected one naming " << needle;
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Executable, BadInputNamesTheField) {
  const Robot robot = Robot::preset("paper-limited");
  const OrientationPath fixed(Eigen::Matrix3d::Identity());
  Points one(1, 3);
  one << 0.3, 0, 0.4;
  expect_invalid([&] { analyse_executable(robot, one, fixed, {}); }, "points must have at least 2 rows");
  Points nan(3, 3);
  nan << 0.3, 0, 0.4, 0.3, NAN, 0.4, 0.3, 0, 0.4;
  expect_invalid([&] { analyse_executable(robot, nan, fixed, {}); }, "at row 1");
  Points ok(2, 3);
  ok << 0.3, 0, 0.4, 0.3, 0.1, 0.4;
  ExecutableOptions options;
  options.max_joint_step = NAN;
  expect_invalid([&] { analyse_executable(robot, ok, fixed, {}, options); }, "max_joint_step must be finite");
  expect_invalid([&] { analyse_executable(robot, ok, fixed, {Box::from_limits(1, 0, 0, 0, 1, 1)}); },
                 "obstacles[0]: x min");
}

// Between the samples: joint 0 alone turns the tool point on a circle about the
// base axis, so the joint-space midpoint of a step of d lies on the arc, off the chord by
// the sagitta rho (1 - cos(d / 2)), and the tool orientation is exactly the slerp.
TEST(Executable, CoarseArcLeavesThePathBetweenTheSamples) {
  const Robot robot = Robot::preset("paper-limited");
  const Eigen::Vector3d p0 = robot.fk(kGeneral).topRightCorner<3, 1>();
  Vector6d q1 = kGeneral;
  q1[0] += 1.0;
  // The axis of joint 0 is the world z axis through the origin.
  ASSERT_LT((robot.fk(q1).topRightCorner<3, 1>() - Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()) * p0).norm(),
            1e-12);
  const double rho = std::hypot(p0.x(), p0.y());

  const JointLine coarse = joint_line(robot, kGeneral, 0, 1.0, 6);  // steps of 0.2 rad
  ExecutableOptions options;
  options.max_joint_step = 0.25;  // the samples alone pass
  const ExecutableReport r = analyse_executable(robot, coarse.points, coarse.orientation, {}, options);
  EXPECT_EQ(r.coverage, 1.0);
  EXPECT_NEAR(r.largest_step, 0.2, 1e-9);
  const double sagitta = rho * (1 - std::cos(0.1));
  ASSERT_GT(sagitta, 2e-3);
  EXPECT_FALSE(r.within_precision);
  EXPECT_FALSE(r.executable);
  EXPECT_NEAR(r.position_deviation, sagitta, 1e-9);
  EXPECT_GE(r.position_deviation_index, 0);
  EXPECT_LE(r.position_deviation_index, 4);
  EXPECT_LT(r.orientation_deviation, 1e-9);
  EXPECT_EQ(r.position_precision, 1e-3);
  EXPECT_EQ(r.unresolved_index, -1);

  // A precision above the sagitta lets the same samples through.
  options.position_precision = 1.01 * sagitta;
  EXPECT_TRUE(analyse_executable(robot, coarse.points, coarse.orientation, {}, options).executable);
  options.check_between_samples = false;  // the samples-only rule
  options.position_precision = 1e-3;
  const ExecutableReport off = analyse_executable(robot, coarse.points, coarse.orientation, {}, options);
  EXPECT_TRUE(off.executable);
  EXPECT_EQ(off.deviation_evaluations, 0);

  // The same arc sampled densely: the sagitta of a step of 1/200 rad, far below 1 mm.
  const JointLine dense = joint_line(robot, kGeneral, 0, 1.0, 201);
  const ExecutableReport d = analyse_executable(robot, dense.points, dense.orientation, {});
  EXPECT_TRUE(d.executable);
  const double small = rho * (1 - std::cos(0.5 / 200));
  EXPECT_NEAR(d.position_deviation, small, 1e-6 * small);
  EXPECT_LT(d.position_deviation, 1e-2 * d.position_precision);
  EXPECT_EQ(d.deviation_evaluations, 3 * 200);  // midpoint and quarters: the parabola holds
}

// The deviation of the tool from the chord and the slerp at t along segment i of r's stretch.
std::pair<double, double> deviation_at(const Robot& robot, const Points& points, const OrientationPath& orientation,
                                       const ExecutableReport& r, int i, double t) {
  const int n = static_cast<int>(points.rows());
  const Vector6d q = (1 - t) * r.joint_angles.row(i).transpose() + t * r.joint_angles.row(i + 1).transpose();
  const Pose f = robot.fk(q);
  const Eigen::Vector3d p = (1 - t) * points.row(i).transpose() + t * points.row(i + 1).transpose();
  const Eigen::Quaterniond planned =
      Eigen::Quaterniond(orientation.at(i, n)).slerp(t, Eigen::Quaterniond(orientation.at(i + 1, n)));
  const Eigen::AngleAxisd turn(planned.toRotationMatrix().transpose() * f.topLeftCorner<3, 3>());
  return {(f.topRightCorner<3, 1>() - p).norm(), turn.angle()};
}

// A dense straight line with a turning tool passes; the largest deviation is what sampling
// every segment at 31 parameters finds.
TEST(Executable, DenseStraightLinePassesWithTheDeviationFoundBySampling) {
  const Robot robot = Robot::preset("paper-limited");
  const Pose start = robot.fk(kGeneral);
  Vector6d qg = kGeneral;
  qg[3] += 0.3, qg[5] -= 0.2;
  const OrientationPath orientation(start.topLeftCorner<3, 3>(), robot.fk(qg).topLeftCorner<3, 3>());
  const int n = 1000;
  Points points(n, 3);
  const Eigen::Vector3d a = start.topRightCorner<3, 1>(), b = a + Eigen::Vector3d(-0.1, 0.05, 0.05);
  for (int i = 0; i < n; ++i) points.row(i) = (a + (b - a) * (i / (n - 1.0))).transpose();
  const ExecutableReport r = analyse_executable(robot, points, orientation, {});
  ASSERT_TRUE(r.executable) << "coverage " << r.coverage << ", largest step " << r.largest_step << ", deviation "
                            << r.position_deviation << " m, " << r.orientation_deviation << " rad";
  double position = 0, angle = 0;
  int at = -1;
  for (int i = 0; i + 1 < n; ++i)
    for (int k = 1; k < 32; ++k) {
      const auto [p, o] = deviation_at(robot, points, orientation, r, i, k / 32.0);
      if (p > position) position = p, at = i;
      angle = std::max(angle, o);
    }
  ASSERT_GT(position, 0);
  EXPECT_NEAR(r.position_deviation, position, 1e-3 * position);
  EXPECT_NEAR(r.orientation_deviation, angle, 1e-3 * angle + 1e-12);
  EXPECT_EQ(r.position_deviation_index, at);
  EXPECT_LT(r.position_deviation, 0.01 * r.position_precision);
  EXPECT_LT(r.orientation_deviation, 0.01 * r.orientation_precision);
  EXPECT_EQ(r.deviation_evaluations, 3 * (n - 1));
}

// One long step (found by a random search) where the deviation peaks off the midpoint and the
// parabola through the midpoint misses the quarter: the bisection goes deeper there and finds
// more than the midpoint does, close to what dense sampling finds.
TEST(Executable, BisectsWhereTheMidpointDoesNotBoundTheDeviation) {
  const Robot robot = Robot::preset("paper-limited");
  const Vector6d q0 = (Vector6d() << -0.707, -1.21, -1.675, 0.48, -0.504, 1.604).finished();
  const Vector6d q1 = (Vector6d() << -1.401, -1.23, -1.445, 0.127, -0.328, 1.786).finished();
  const Pose t0 = robot.fk(q0), t1 = robot.fk(q1);
  Points points(2, 3);
  points << t0.topRightCorner<3, 1>().transpose(), t1.topRightCorner<3, 1>().transpose();
  const OrientationPath orientation(t0.topLeftCorner<3, 3>(), t1.topLeftCorner<3, 3>());
  ExecutableOptions options;
  options.max_joint_step = 3;
  options.position_precision = 0.02;
  options.orientation_precision = 0.2;
  const ExecutableReport r = analyse_executable(robot, points, orientation, {}, options);
  ASSERT_EQ(r.coverage, 1.0);
  EXPECT_TRUE(r.executable);
  EXPECT_GT(r.deviation_evaluations, 3);
  double dense = 0;
  for (int k = 1; k < 1024; ++k)
    dense = std::max(dense, deviation_at(robot, points, orientation, r, 0, k / 1024.0).first);
  const double midpoint = deviation_at(robot, points, orientation, r, 0, 0.5).first;
  EXPECT_GT(r.position_deviation, midpoint + 1e-4);
  EXPECT_LE(r.position_deviation, dense + 1e-12);
  EXPECT_GT(r.position_deviation, 0.98 * dense);
  EXPECT_EQ(r.position_deviation_index, 0);
}

TEST(Executable, PrecisionsAreValidated) {
  const Robot robot = Robot::preset("paper-limited");
  const OrientationPath fixed(Eigen::Matrix3d::Identity());
  Points ok(2, 3);
  ok << 0.3, 0, 0.4, 0.3, 0.1, 0.4;
  for (const double bad : {0.0, -1e-3, double(NAN), double(INFINITY)}) {
    ExecutableOptions options;
    options.position_precision = bad;
    expect_invalid([&] { analyse_executable(robot, ok, fixed, {}, options); },
                   "position_precision must be finite and > 0");
    options.position_precision = 1e-3;
    options.orientation_precision = bad;
    expect_invalid([&] { analyse_executable(robot, ok, fixed, {}, options); },
                   "orientation_precision must be finite and > 0");
  }
  ExecutableOptions options;
  options.orientation_precision = -0.25;
  expect_invalid([&] { analyse_executable(robot, ok, fixed, {}, options); },
                 "orientation_precision must be finite and > 0, got -0.25");
  options.orientation_precision = NAN;
  expect_invalid([&] { analyse_executable(robot, ok, fixed, {}, options); }, "got nan");
}

}  // namespace
}  // namespace bezga
