// plan() over the roadmap's orientation layers (planner.hpp): a changing orientation (goal_rpy)
// planned with the slerp fraction as its own curve, a tilt tolerance through the tilt layers, and
// a changing orientation with the rotation about the tool axis free.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "bezga/analysis/executable.hpp"
#include "bezga/core/math.hpp"
#include "bezga/geometry/orientation.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/freedom_genes.hpp"
#include "bezga/planning/planner.hpp"
#include "bezga/planning/roadmap.hpp"
#include "bezga/planning/status.hpp"

namespace bezga {
namespace {

Eigen::Matrix3d planned_rotation_at(const PlanResult& r, Eigen::Index i) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.orientations.row(i).data());
}

// The joints along an executable plan: its analysis along its own rotations, independently of the plan.
JointPath planned_joints(const Robot& robot, const Scenario& s, const PlanResult& r) {
  std::vector<Eigen::Matrix3d> rotations;
  for (Eigen::Index i = 0; i < r.orientations.rows(); ++i) rotations.push_back(planned_rotation_at(r, i));
  const ExecutableReport report =
      analyse_executable(robot, r.path, OrientationPath::sampled(std::move(rotations)), s.obstacles);
  EXPECT_TRUE(report.executable);
  return report.joint_angles;
}

double axis_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

GAConfig layers_ga(int threads = 1) {
  GAConfig config;
  config.objective = ObjectiveKind::executable;
  config.population = 30;
  config.generations = 40;
  config.threads = threads;
  return config;
}

// The tool point of joints (q1, q2, q3, 0, 0, 0) of the paper arm at R = I.
Eigen::Vector3d planned_tool_at(const Robot& robot, double q1, double q2, double q3) {
  Vector6d q;
  q << q1, q2, q3, 0, 0, 0;
  return robot.frames(q)[4].topRightCorner<3, 1>() + Eigen::Vector3d(0, 0, robot.dh().d[5]);
}

// The rotations of an executable plan, checked against the scenario and among themselves: R(rpy) at
// A, R(goal_rpy) at B, neighbours within `step` rad of each other, and the analysed joints' forward
// kinematics giving each sample's rotation.
void expect_orientations_of_the_task(const Robot& robot, const Scenario& s, const PlanResult& r, double step) {
  ASSERT_EQ(r.orientations.rows(), s.points);
  EXPECT_TRUE(planned_rotation_at(r, 0).isApprox(tool_rotation(s), 1e-9));
  EXPECT_TRUE(planned_rotation_at(r, s.points - 1).isApprox(goal_rotation(s), 1e-9));
  double largest = 0;
  for (Eigen::Index i = 0; i + 1 < s.points; ++i)
    largest = std::max(
        largest, Eigen::AngleAxisd(planned_rotation_at(r, i).transpose() * planned_rotation_at(r, i + 1)).angle());
  EXPECT_LE(largest, step) << "the orientation jumps between neighbouring samples";
  const JointPath q = planned_joints(robot, s, r);
  for (Eigen::Index i = 0; i < s.points; i += 37) {
    const Eigen::Matrix3d fk = robot.fk(q.row(i).transpose()).topLeftCorner<3, 3>();
    EXPECT_TRUE(fk.isApprox(planned_rotation_at(r, i), 1e-6)) << "sample " << i;
  }
}

TEST(PlanOrientationLayers, FractionGenesDecodeRisingAndZeroGenesAreTheSlerp) {
  for (int order : {2, 3, 5, 10}) {
    Eigen::VectorXd cp;
    const std::vector<double> zeros(static_cast<std::size_t>(fraction_gene_count(order)), 0.0);
    decode_fraction(order, zeros.data(), cp);
    for (int j = 0; j <= order; ++j) EXPECT_EQ(cp[j], static_cast<double>(j) / order);
    const std::vector<double> genes{0.3, -2.7, 0.05, 1.9, -0.5, 0.8, -0.1, 0.2, 0.6, -0.9};
    decode_fraction(order, genes.data(), cp);
    EXPECT_EQ(cp[0], 0.0);
    EXPECT_EQ(cp[order], 1.0);
    for (int j = 1; j <= order; ++j) EXPECT_GE(cp[j], cp[j - 1]);
    Eigen::VectorXd back;
    const std::vector<double> again = encode_fraction(cp);
    decode_fraction(order, again.data(), back);
    EXPECT_LE((back - cp).cwiseAbs().maxCoeff(), 1e-12);
  }
  // A seed from fractions that fall somewhere is made rising.
  Points polyline(4, 3);
  polyline << 0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0;
  Eigen::VectorXd fractions(4);
  fractions << 0, 0.9, 0.4, 1;
  const Eigen::VectorXd seeded = seed_fraction(3, polyline, fractions);
  for (int j = 1; j <= 3; ++j) EXPECT_GE(seeded[j], seeded[j - 1]);
}

// A and B on one branch with joint 3 on either side of its excluded band (155, 190) deg, the tool
// turning by 0.25 rad about x: the layers prove it for every rising profile, and plan() ends there.
TEST(PlanOrientationLayers, AnInfeasibleLayersVerdictEndsThePlanWithItsReason) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.start = planned_tool_at(robot, 0.3, -0.4, 148.8 * kPi / 180);
  s.goal = planned_tool_at(robot, -0.3, -0.4, -148.8 * kPi / 180);
  s.goal_rpy = Eigen::Vector3d(0.25, 0, 0);
  const PlanResult r = Planner(robot, s, layers_ga()).plan(3);
  EXPECT_EQ(r.status, Status::infeasible) << r.reason;
  EXPECT_EQ(r.verdict_code, "joint-limit-band");
  EXPECT_EQ(r.reason.rfind("no path with the tool orientation turning from rpy to goal_rpy (14.3 deg)", 0), 0u)
      << r.reason;
  EXPECT_NE(r.reason.find("(155.0, 190.0)"), std::string::npos) << r.reason;
  EXPECT_EQ(r.generations_run, 0) << "no GA run after a proof";
}

// A start just beyond the reach with the tool upright, within it tilted by 5 deg: plan() reaches it
// through the tilt layers, and the analysed joints keep the tool axis within the tolerance.
TEST(PlanOrientationLayers, ATiltOnlyQueryIsPlannedWithTheAxisWithinTheTolerance) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  const auto reaches = [&](double x) {
    Pose pose = Pose::Identity();
    pose.topRightCorner<3, 1>() = Eigen::Vector3d(x, 0.0, 0.45);
    const IkSolution ik = solve_ik(robot, pose);
    for (int b = 0; b < kBranches; ++b)
      if (ik.valid[b]) return true;
    return false;
  };
  double lo = 0.35, hi = 1.5;
  ASSERT_TRUE(reaches(lo));
  while (hi - lo > 1e-4) (reaches(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
  s.start = Eigen::Vector3d(hi + 0.002, 0.0, 0.45);
  s.goal = Eigen::Vector3d(hi - 0.05, 0.1, 0.45);
  s.points = 400;
  s.tilt_tolerance = 5 * kPi / 180;
  const PlanResult r = Planner(robot, s, layers_ga()).plan(3);
  ASSERT_EQ(r.status, Status::executable) << r.reason;
  EXPECT_EQ(r.verdict_code, "solvable");
  const JointPath q = planned_joints(robot, s, r);
  ASSERT_EQ(q.rows(), s.points);
  const Eigen::Vector3d up = tool_rotation(s).col(2);
  double largest = 0;
  for (Eigen::Index i = 0; i < s.points; ++i) {
    const Pose fk = robot.fk(q.row(i).transpose());
    EXPECT_LE((fk.topRightCorner<3, 1>() - r.path.row(i).transpose()).norm(), 1e-6) << "sample " << i;
    largest = std::max(largest, axis_angle(fk.block<3, 1>(0, 2), up));
  }
  EXPECT_LE(largest, s.tilt_tolerance + 1e-9);
  EXPECT_GT(axis_angle(robot.fk(q.row(0).transpose()).block<3, 1>(0, 2), up), 0.01) << "A is reached tilted";
  // The check refuses rotations beyond the tolerance: the same path with the tolerance halved.
  Scenario tighter = s;
  tighter.tilt_tolerance = 0.5 * s.tilt_tolerance;
  EXPECT_GT(largest_axis_tilt(tighter, r.orientations, r.fraction).largest, tighter.tilt_tolerance);
}

// The paper's A -> B, the tool pitching by 45 deg on the way: the GA at the scenario's own slerp
// finds nothing, the plan over the layers does, its orientation not turning at the path's pace.
TEST(PlanOrientationLayers, AGoalRpyTheSlerpGaCannotPlanIsPlannedOverTheLayers) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.goal_rpy = Eigen::Vector3d(0, 45 * kPi / 180, 0);
  const Planner planner(robot, s, layers_ga());
  const PlanResult slerp = planner.plan_without_roadmap(3);
  EXPECT_NE(slerp.status, Status::executable) << slerp.reason;
  const PlanResult r = planner.plan(3);
  ASSERT_EQ(r.status, Status::executable) << r.reason;
  EXPECT_EQ(r.verdict_code, "solvable");
  ASSERT_EQ(r.fraction.size(), s.points);
  expect_orientations_of_the_task(robot, s, r, 0.01);
  // Not the slerp: the fraction leaves the path parameter by more than 0.1, and this path at the
  // scenario's own slerp is not executable.
  double apart = 0;
  for (Eigen::Index i = 0; i < s.points; ++i) {
    EXPECT_GE(i == 0 ? 0.0 : r.fraction[i] - r.fraction[i - 1], -1e-12) << "the orientation turns back at " << i;
    apart = std::max(apart, std::abs(r.fraction[i] - static_cast<double>(i) / (s.points - 1)));
  }
  EXPECT_GT(apart, 0.1);
  EXPECT_NE(check_path(robot, s, r.path).status, Status::executable);
}

// The same goal_rpy plan on one thread and on two: the same result.
TEST(PlanOrientationLayers, AChangingOrientationPlansTheSameOnOneAndTwoThreads) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.goal_rpy = Eigen::Vector3d(0, 0, 30 * kPi / 180);
  s.points = 300;
  const PlanResult one = Planner(robot, s, layers_ga(1)).plan(3);
  const PlanResult two = Planner(robot, s, layers_ga(2)).plan(3);
  ASSERT_EQ(one.status, Status::executable) << one.reason;
  EXPECT_EQ(two.status, one.status);
  EXPECT_EQ(two.reason, one.reason);
  EXPECT_TRUE(two.control_points == one.control_points);
  EXPECT_TRUE(two.fraction_control_points == one.fraction_control_points);
  EXPECT_TRUE(two.orientations == one.orientations);
  EXPECT_EQ(two.best_fitness, one.best_fitness);
  ASSERT_EQ(one.fraction.size(), s.points);
  expect_orientations_of_the_task(robot, s, one, 0.02);
}

// goal_rpy with the rotation about the tool axis free over a full turn: the layers with joint 6
// held, and a plan whose tool axis is R(rpy)'s at A and R(goal_rpy)'s at B.
TEST(PlanOrientationLayers, AChangingOrientationWithAFreeRotationIsSearchedAndPlanned) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.goal_rpy = Eigen::Vector3d(0, 30 * kPi / 180, 0);
  s.free_axis_rotation = std::array<double, 2>{-kPi, kPi};
  s.points = 300;
  const RoadmapResult map = plan_roadmap(robot, s);
  ASSERT_TRUE(map.solvable) << map.reason;
  EXPECT_TRUE(map.covers_freedom);
  EXPECT_NE(map.reason.find("turning from rpy to goal_rpy (30.0 deg)"), std::string::npos) << map.reason;
  EXPECT_NE(map.reason.find("rotation about the tool axis free"), std::string::npos) << map.reason;
  ASSERT_EQ(map.fractions.size(), map.path.rows());
  const PlanResult r = Planner(robot, s, layers_ga()).plan(3);
  ASSERT_EQ(r.status, Status::executable) << r.reason;
  ASSERT_EQ(r.fraction.size(), s.points);
  ASSERT_EQ(r.freedom.rows(), s.points);
  const Eigen::Index last = s.points - 1;
  EXPECT_LE(axis_angle(planned_rotation_at(r, 0).col(2), tool_rotation(s).col(2)), 1e-9);
  EXPECT_LE(axis_angle(planned_rotation_at(r, last).col(2), goal_rotation(s).col(2)), 1e-9);
  EXPECT_LE(largest_axis_tilt(s, r.orientations, r.fraction).largest, 1e-9);
}

}  // namespace
}  // namespace bezga
