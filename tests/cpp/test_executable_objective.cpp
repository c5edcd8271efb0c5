// The executable objective's three tiers against the independent analysis (analyse_executable,
// scalar IK and FCL) of the same curve.
#include <gtest/gtest.h>

#include <string>

#include "bezga/analysis/executable.hpp"
#include "bezga/collision/capsules.hpp"
#include "bezga/core/error.hpp"
#include "bezga/planning/objective_executable.hpp"
#include "bezga/planning/planner.hpp"
#include "bezga/planning/roadmap.hpp"

#include <algorithm>

namespace bezga {
namespace {

Scenario seed(int points) {
  Scenario s;  // A -> B, R = I
  s.points = points;
  return s;
}

double fitness_of_line(const ExecutableObjective& objective) {
  auto ws = objective.make_workspace();
  return objective.evaluate(nullptr, *ws);  // order 1: the straight line
}

ExecutableReport analysis_of_line(const ExecutableObjective& objective) {
  const PlanResult line = objective.analyse(
      (Points(2, 3) << objective.scenario().start.transpose(), objective.scenario().goal.transpose()).finished());
  ExecutableOptions options;
  options.max_joint_step = objective.max_joint_step();
  return analyse_executable(objective.robot(), line.path, objective.orientation(), objective.scenario().obstacles,
                            options);
}

TEST(ExecutableObjective, ScoresCoverageWhenNotExecutable) {
  // A step limit the line cannot keep: stretches are short, the score is their coverage.
  const ExecutableObjective objective(Robot::preset("paper-limited"), seed(200), 1, 0.01);
  const ExecutableReport r = analysis_of_line(objective);
  ASSERT_FALSE(r.executable);
  // The objective's SIMD angles differ from the analysis's by ulps: a step right at the limit
  // may fall the other way, so allow one point.
  EXPECT_NEAR(fitness_of_line(objective), r.coverage, 1.5 / 200);
  EXPECT_LT(fitness_of_line(objective), 1.0);
}

TEST(ExecutableObjective, ScoresJointLengthWhenExecutableAndClear) {
  const ExecutableObjective objective(Robot::preset("paper-limited"), seed(200), 1);
  const ExecutableReport r = analysis_of_line(objective);
  ASSERT_TRUE(r.executable);
  EXPECT_NEAR(fitness_of_line(objective), 2.0 + 1.0 / (1.0 + r.joint_length), 1e-9);
}

TEST(ExecutableObjective, ScoresClearanceWhenExecutableButClose) {
  Scenario s = seed(200);
  s.obstacles = {Box::from_limits(-0.1, 0, 0.3, 0.4, 0.4, 0.5)};  // Table 5, order 4: the base column enters it
  const ExecutableObjective objective(Robot::preset("paper-limited"), s, 1);
  const ExecutableReport r = analysis_of_line(objective);
  ASSERT_TRUE(r.executable);
  ASSERT_LT(r.arm_clearance, s.safe_distance);
  const double largest_radius = 0.08, delta = s.safe_distance;
  // Issue 11: the pieces no path can keep clear (the base column, links touching the box on every
  // branch at A or B) are left out and the tool point always counts, so the tier is not flat.
  const PinnedPieces pinned = pinned_pieces(objective.robot(), s);
  EXPECT_TRUE(pinned.piece[0]);
  double c = delta;
  const PlanResult line = objective.analyse((Points(2, 3) << s.start.transpose(), s.goal.transpose()).finished());
  for (int i = 0; i < r.joint_angles.rows(); ++i) {
    ArmCapsules all = arm_capsules(objective.robot(), Vector6d(r.joint_angles.row(i).transpose())), kept;
    for (int k = 0; k < all.count; ++k)
      if (!pinned.piece[k]) kept.capsule[kept.count++] = all.capsule[k];
    c = std::min(c, arm_clearance_fcl(kept, s.obstacles).clearance);
    c = std::min(c, point_box_distance_fcl(s.obstacles[0], line.path.row(i).transpose()));
  }
  const double expected = 1.0 + (c + largest_radius) / (delta + largest_radius);
  EXPECT_NEAR(fitness_of_line(objective), expected, 1e-5);
  EXPECT_GT(fitness_of_line(objective), 1.0 + (r.arm_clearance + largest_radius) / (delta + largest_radius));
}

TEST(ExecutableObjective, IsChosenByName) {
  GAConfig config;
  config.objective = parse_objective_kind("executable");
  config.population = 4;
  config.generations = 1;
  const PlanResult r = Planner(Robot::preset("paper-limited"), seed(50), config).plan(2);
  EXPECT_EQ(r.objective, ObjectiveKind::executable);
  EXPECT_STREQ(to_string(r.objective), "executable");
  EXPECT_GE(r.best_fitness, 0.0);
  try {
    parse_objective_kind("fastest");
    FAIL() << "an unknown objective was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "ga.objective must be 'paper' or 'executable', got 'fastest'");
  }
}

}  // namespace
}  // namespace bezga
