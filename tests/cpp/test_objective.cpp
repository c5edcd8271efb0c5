#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/objective.hpp"
#include "bezga/planning/planner.hpp"

namespace bezga {
namespace {

constexpr int kFrontDown = 1;  // kArmConfigurationNames
constexpr int kBackDown = 3;

Robot limited() { return Robot::preset("paper-limited"); }

// A straight line whose 9 points (t = k/8) are exact in binary:
// (0.25, 0.5 - k/8, 0.25), k = 0..8. Its availability under paper-limited, R = I (every
// limit margin >= 0.069 rad, so no kernel can disagree by rounding):
//   point       0   1   2   3     4   5     6   7   8
//   available  C1   -  C3  C1,C3  C1  C1,C3 C3  -  C1     (C1 = front-down, C3 = back-down)
//   count       1   0   1   2     1   2     1   0   1     -> sum 9
// Fewest-switch route: [0] C1 | gap | [2,3] C3, [4,5] C1, [6] C3 | gap | [8] C1:
// 2 configuration changes + 2 gap runs = 4 switches. Fitness = 9 / (4 + 2) = 1.5.
Scenario hand_case() {
  Scenario s;
  s.start = {0.25, 0.5, 0.25};
  s.goal = {0.25, -0.5, 0.25};
  s.points = 9;
  return s;
}

// Around point 3 (0.25, 0.125, 0.25); points 2 and 4 are exactly 0.0625 from it.
Box box_around_point3() { return Box::from_limits(0.1875, 0.0625, 0.1875, 0.3125, 0.1875, 0.3125); }

Points line(const Scenario& s) {
  Points cp(2, 3);
  cp.row(0) = s.start.transpose();
  cp.row(1) = s.goal.transpose();
  return cp;
}

double fitness_of(const Scenario& s) {
  const PaperObjective objective(limited(), s, 1);
  auto ws = objective.make_workspace();
  return objective.evaluate(nullptr, *ws);
}

TEST(PaperObjective, HandComputedFitnessAndRoute) {
  const Scenario s = hand_case();
  EXPECT_EQ(fitness_of(s), 1.5);

  const PlanResult r = Planner(limited(), s).evaluate(line(s));
  EXPECT_EQ(r.best_fitness, 1.5);
  EXPECT_EQ(r.total_available, 9);
  EXPECT_EQ(r.switches, 4);
  EXPECT_EQ(r.gaps, 2);
  EXPECT_FALSE(r.feasible);
  const int expected_counts[9] = {1, 0, 1, 2, 1, 2, 1, 0, 1};
  for (int i = 0; i < 9; ++i) EXPECT_EQ(r.available.row(i).cast<int>().sum(), expected_counts[i]) << "point " << i;
  EXPECT_EQ(r.available(3, kFrontDown), 1);
  EXPECT_EQ(r.available(3, kBackDown), 1);
  const int expected_route[9] = {kFrontDown, -1,        kBackDown, kBackDown, kFrontDown,
                                 kFrontDown, kBackDown, -1,        kFrontDown};
  for (int i = 0; i < 9; ++i) EXPECT_EQ(r.route_configuration[i], expected_route[i]) << "point " << i;
  ASSERT_EQ(r.route.size(), 5u);
  EXPECT_EQ(r.route[1].configuration, kBackDown);
  EXPECT_EQ(r.route[1].first, 2);
  EXPECT_EQ(r.route[1].last, 3);
  // Joint angles: NaN in the gaps, and elsewhere they reproduce the point.
  EXPECT_TRUE(std::isnan(r.joint_angles(1, 0)));
  EXPECT_TRUE(std::isnan(r.joint_angles(7, 5)));
  for (int i : {0, 2, 3, 4, 5, 6, 8}) {
    const Pose p = limited().fk(r.joint_angles.row(i).transpose());
    EXPECT_LT((p.topRightCorner<3, 1>() - r.path.row(i).transpose()).norm(), 1e-9) << "point " << i;
    EXPECT_LT((p.topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_TRUE(limited().within_limits(r.joint_angles.row(i).transpose()));
  }
}

TEST(PaperObjective, AvailabilityAgreesWithTheScalarIk) {
  const Scenario s = hand_case();
  const PlanResult r = Planner(limited(), s).evaluate(line(s));
  for (int i = 0; i < s.points; ++i) {
    Pose pose = Pose::Identity();
    pose.topRightCorner<3, 1>() = r.path.row(i).transpose();
    const IkSolution ik = solve_ik(limited(), pose);
    const auto c = arm_configurations(ik.valid);
    for (int k = 0; k < kArmConfigurations; ++k) EXPECT_EQ(r.available(i, k), c[k] ? 1 : 0);
    for (int b = 0; b < kBranches; ++b) EXPECT_EQ(r.available8(i, b), ik.valid[b] ? 1 : 0);
  }
}

TEST(PaperObjective, NearPointsGetLambdaTimesTheirCount) {
  Scenario s = hand_case();
  s.obstacles = {box_around_point3()};
  // delta just under 0.0625: only point 3 (inside the box, count 2) is near.
  s.safe_distance = 0.0624;
  EXPECT_EQ(fitness_of(s), (7.0 - 2.0) / 6.0);
  s.reduction = 0.5;
  EXPECT_EQ(fitness_of(s), (7.0 + 0.5 * 2.0) / 6.0);
  s.reduction = 0.0;
  EXPECT_EQ(fitness_of(s), 7.0 / 6.0);
  // delta exactly 0.0625: points 2 and 4 are exactly delta away and count as near too.
  s.reduction = -1.0;
  s.safe_distance = 0.0625;
  EXPECT_EQ(fitness_of(s), (5.0 - 4.0) / 6.0);
  const PlanResult r = Planner(limited(), s).evaluate(line(s));
  EXPECT_EQ(r.points_near_obstacles, 3);
  EXPECT_EQ(r.near_obstacle[2], 1);
  EXPECT_EQ(r.near_obstacle[3], 1);
  EXPECT_EQ(r.near_obstacle[4], 1);
  EXPECT_EQ(r.near_obstacle[5], 0);
  ASSERT_EQ(r.min_clearance.size(), 1);
  EXPECT_EQ(r.min_clearance[0], 0.0);  // point 3 is inside
  // Switches do not depend on obstacles: only SAC_i is scaled.
  EXPECT_EQ(r.switches, 4);
  EXPECT_EQ(r.total_available, 9);
}

TEST(PaperObjective, ReportedClearanceIsFclAndMatchesTheClosedForm) {
  Scenario s;  // the paper's line
  s.points = 200;
  s.obstacles = {Box::from_limits(-0.2, 0.1, -0.3, 0.0, 0.5, 0.6), Box::from_limits(0.2, 0.3, 0.3, 0.4, 0.5, 0.6),
                 Box::from_limits(-0.1, 0, 0.3, 0.4, 0.4, 0.5)};
  const PlanResult r = Planner(limited(), s).straight_line();
  ASSERT_EQ(r.min_clearance.size(), 3);
  for (int k = 0; k < 3; ++k) {
    double closed = INFINITY;
    for (int i = 0; i < s.points; ++i)
      closed = std::min(closed, point_box_distance(s.obstacles[k], r.path.row(i).transpose()));
    EXPECT_NEAR(r.min_clearance[k], closed, 1e-12) << "box " << k;
  }
  EXPECT_NEAR(point_box_distance_fcl(s.obstacles[0], s.start), 0.1, 1e-12);  // A is 0.1 above the first box
  EXPECT_LT(r.min_clearance[0], 0.1);                                        // and the line passes closer
}

TEST(PaperObjective, PaperStraightLineUnderPaperLimited) {
  // Regression, from bezga's IK (not the paper's numbers, docs/paper.md reading 4): front-down
  // covers the whole line, back-down 402 of the 1000 points, nothing else.
  const PlanResult r = Planner(limited(), Scenario{}).straight_line();
  EXPECT_EQ(r.order, 1);
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.switches, 0);
  EXPECT_EQ(r.available.col(kFrontDown).cast<int>().sum(), 1000);
  EXPECT_EQ(r.available.col(kBackDown).cast<int>().sum(), 402);
  EXPECT_EQ(r.total_available, 1402);
  EXPECT_EQ(r.best_fitness, 701.0);
  ASSERT_EQ(r.route.size(), 1u);
  EXPECT_EQ(r.route[0].configuration, kFrontDown);
  // Joint angles continuous along one configuration: no 2*pi or wrist-branch jumps.
  for (int i = 1; i < 1000; ++i)
    EXPECT_LT((r.joint_angles.row(i) - r.joint_angles.row(i - 1)).cwiseAbs().maxCoeff(), 0.05) << "point " << i;
}

TEST(PaperObjective, EvaluateMatchesAnalyseAndWorkspacesAreReusable) {
  Scenario s;
  s.points = 150;
  s.obstacles = {Box::from_limits(-0.1, 0, 0.3, 0.4, 0.4, 0.5)};
  const PaperObjective objective(limited(), s, 3);
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-0.55, 0.55);
  auto shared = objective.make_workspace();
  for (int k = 0; k < 20; ++k) {
    double genes[6];
    for (double& g : genes) g = u(rng);
    auto fresh = objective.make_workspace();
    const double a = objective.evaluate(genes, *shared), b = objective.evaluate(genes, *fresh);
    EXPECT_EQ(a, b);
    EXPECT_EQ(objective.analyse(objective.control_points(genes)).best_fitness, a);
  }
}

TEST(PaperObjective, ArcLengthSpacingIsUsedWhenAsked) {
  Scenario s;
  s.points = 101;
  s.arc_length = true;
  Points cp(3, 3);
  cp << -0.1, 0.2, 0.7, 0.5, 0.5, 0.5, 0.3, -0.1, 0.4;
  const PlanResult r = Planner(limited(), s).evaluate(cp);
  EXPECT_LT((r.path - sample_curve(cp, 101, Spacing::kArcLength)).cwiseAbs().maxCoeff(), 1e-15);
}

// --- validation ---

template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(ScenarioValidation, EveryRuleNamesItsField) {
  const Robot r = limited();
  auto check = [&](auto edit, const std::string& expected) {
    Scenario s;
    edit(s);
    const std::string m = message_of([&] { validate(s, r); });
    EXPECT_NE(m.find(expected), std::string::npos) << "got: " << m;
  };
  check([](Scenario& s) { s.points = 1; }, "scenario.points must be at least 2, got 1");
  check([](Scenario& s) { s.points = kMaxPoints + 1; }, "scenario.points must be at most");
  check([](Scenario& s) { s.start[1] = NAN; }, "scenario.start must be finite, got (-0.1, nan, 0.7)");
  check([](Scenario& s) { s.goal[0] = INFINITY; }, "scenario.goal must be finite");
  check([](Scenario& s) { s.rpy[2] = NAN; }, "scenario.rpy must be finite");
  check([](Scenario& s) { s.safe_distance = -0.1; }, "scenario.safe_distance must be finite and at least 0, got -0.1");
  check([](Scenario& s) { s.safe_distance = NAN; }, "scenario.safe_distance");
  check([](Scenario& s) { s.reduction = INFINITY; }, "scenario.reduction must be finite, got inf");
  check(
      [](Scenario& s) {
        s.free_axis_rotation = std::array<double, 2>{0.5, NAN};
      },
      "scenario.free_axis_rotation must be finite, got (0.5, nan)");
  check(
      [](Scenario& s) {
        s.free_axis_rotation = std::array<double, 2>{1, -1};
      },
      "scenario.free_axis_rotation (lo, hi) must have lo <= hi, got (1, -1)");
  check(
      [](Scenario& s) {
        s.free_axis_rotation = std::array<double, 2>{-4, 4};
      },
      "scenario.free_axis_rotation must span at most 2 pi (a full turn), got (-4, 4)");
  check([](Scenario& s) { s.tilt_tolerance = -0.1; },
        "scenario.tilt_tolerance must be at least 0 and below pi/2 rad, got -0.1");
  check([](Scenario& s) { s.tilt_tolerance = NAN; }, "scenario.tilt_tolerance");
  check(
      [](Scenario& s) {
        s.obstacles = {Box::from_limits(0, 0, 0, 1, 1, 1), Box::from_limits(0.4, 0, 0, 0.2, 1, 1)};
      },
      "scenario.obstacles[1]: x min 0.4 is above max 0.2");
  check(
      [](Scenario& s) {
        s.start = {1.2, 0, 0.4};
      },
      "scenario.start (1.2, 0, 0.4) is out of reach: its wrist centre is 0.483 m beyond the arm's reach");
  check(
      [](Scenario& s) {
        s.goal = {-0.5, 0, 0.25};
      },
      "scenario.goal (-0.5, 0, 0.25) is within reach, but no IK branch is within the joint limits of robot "
      "'paper-limited'");
  // The same goal is fine under the paper's own limits.
  Scenario ok;
  ok.goal = {-0.5, 0, 0.25};
  EXPECT_NO_THROW(validate(ok, Robot::preset("paper")));
  EXPECT_NO_THROW(validate(Scenario{}, r));
}

// With the rotation about the tool axis free, an end counts as reachable when some rotation of the
// interval has a branch within the limits, not only the nominal one.
TEST(ScenarioValidation, AnEndTheFreeRotationBringsWithinTheLimitsIsAccepted) {
  const Robot paper = limited();
  const Scenario nominal;
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = tool_rotation(nominal);
  pose.topRightCorner<3, 1>() = nominal.start;
  const IkSolution at_start = solve_ik(paper, pose);
  int branch = 0;
  while (branch < kBranches && !at_start.valid[branch]) ++branch;
  ASSERT_LT(branch, kBranches);
  // Joint 6 allowed only in a 0.4 rad window 1 rad away from where the start puts it.
  JointLimits narrow = paper.limits();
  const double centre = std::remainder(at_start.q[branch][5] - 1.0, 2 * kPi);
  narrow.lower[5] = centre - 0.2;
  narrow.upper[5] = centre + 0.2;
  const Robot r(paper.dh(), narrow, "narrow-wrist");
  const std::string fixed = message_of([&] { validate(nominal, r); });
  ASSERT_NE(fixed.find("scenario.start"), std::string::npos) << fixed;
  ASSERT_NE(fixed.find("no IK branch is within the joint limits"), std::string::npos) << fixed;

  Scenario free = nominal;
  free.free_axis_rotation = std::array<double, 2>{-kPi, kPi};
  EXPECT_NO_THROW(validate(free, r));

  Scenario too_narrow = nominal;  // 0.1 rad of turn cannot bring joint 6 1 rad over
  too_narrow.free_axis_rotation = std::array<double, 2>{-0.05, 0.05};
  const std::string m = message_of([&] { validate(too_narrow, r); });
  EXPECT_NE(m.find("scenario.start"), std::string::npos) << m;
  EXPECT_NE(m.find("the same for every rotation about the tool axis in [-2.9, 2.9] deg (sampled every 5 deg)"),
            std::string::npos)
      << m;
}

TEST(ScenarioValidation, ObjectivesAndPlannersValidateOnConstruction) {
  Scenario s;
  s.points = 0;
  EXPECT_THROW(PaperObjective(limited(), s, 2), InvalidArgument);
  EXPECT_THROW(Planner(limited(), s), InvalidArgument);
  EXPECT_EQ(message_of([] { PaperObjective(limited(), Scenario{}, 11); }), "order must be between 1 and 10, got 11");
  const PaperObjective objective(limited(), Scenario{}, 2);
  EXPECT_EQ(message_of([&] { objective.analyse(Points::Zero(4, 3)); }),
            "control_points must have 3 rows for this order-2 objective, got 4");
}

}  // namespace
}  // namespace bezga
