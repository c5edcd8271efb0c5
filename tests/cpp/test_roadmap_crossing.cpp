// The roadmap's passages through the wrist singularity (docs/roadmap.md, "Through the wrist
// singularity"): a tool-sideways query whose grid paths all break next to the singular curve is
// planned through it, the path judged by the independent analysis; where no path was refused the
// answers are those without the crossing, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "bezga/analysis/executable.hpp"
#include "bezga/core/math.hpp"
#include "bezga/planning/roadmap.hpp"
#include "test_support.hpp"

namespace bezga {
namespace {

// Tool sideways (its z axis along world x), no boxes: the second query set's queries 28, 53 and
// 63 (bench/compare/queries-paper-limited-down.json), which every grid path left unresolved.
std::vector<Scenario> crossing_sideways_queries() {
  const double ends[3][6] = {{0.461, 0.311, 0.72, 0.672, -0.071, 0.15},
                             {0.1, 0.293, 0.821, 0.365, -0.584, 0.405},
                             {0.238, -0.471, 0.746, 0.412, 0.501, 0.474}};
  std::vector<Scenario> out;
  for (const auto& e : ends) {
    Scenario s;
    s.start = Eigen::Vector3d(e[0], e[1], e[2]);
    s.goal = Eigen::Vector3d(e[3], e[4], e[5]);
    s.rpy = Eigen::Vector3d(0, kPi / 2, 0);
    out.push_back(s);
  }
  return out;
}

RoadmapResult crossing_answer(const Robot& robot, const Scenario& s, bool cross) {
  RoadmapOptions options;
  options.cross_singularity = cross;
  return plan_roadmap(robot, s, options);
}

TEST(RoadmapCrossing, SidewaysQueriesThroughTheWristSingularityArePlannedAndPassTheAnalysis) {
  const Robot robot = Robot::preset("paper-limited");
  for (const Scenario& s : crossing_sideways_queries()) {
    const RoadmapResult without = crossing_answer(robot, s, false);
    EXPECT_EQ(without.code, VerdictCode::unresolved) << without.reason;

    const RoadmapResult r = crossing_answer(robot, s, true);
    ASSERT_EQ(r.code, VerdictCode::solvable) << r.reason;
    EXPECT_TRUE(r.solvable);
    EXPECT_NE(r.reason.find("through the wrist singularity"), std::string::npos) << r.reason;
    EXPECT_EQ((r.path.row(0).transpose() - s.start).norm(), 0.0);
    EXPECT_EQ((r.path.row(r.path.rows() - 1).transpose() - s.goal).norm(), 0.0);
    ASSERT_EQ(r.joints.rows(), r.path.rows());

    // The independent analysis of the polyline at the scenario's density: executable, and it does
    // pass the singularity (the smallest |sin theta5| along it is far below any grid path's).
    const Points path = testing_support::resample(r.path, s.points);
    const ExecutableReport a = analyse_executable(robot, path, OrientationPath(tool_rotation(s)), {});
    EXPECT_TRUE(a.executable) << "coverage " << a.coverage << ", largest step " << a.largest_step;
    double least_sin5 = 1;
    for (Eigen::Index i = 0; i < a.joint_angles.rows(); ++i)
      least_sin5 = std::min(least_sin5, std::abs(std::sin(a.joint_angles(i, 4))));
    EXPECT_LT(least_sin5, 1e-2);
  }
}

TEST(RoadmapCrossing, AnswersTheRoundsDecideAreTheSameWithTheCrossingOff) {
  const Robot robot = Robot::preset("paper-limited");
  std::vector<Scenario> queries(3);
  queries[1].obstacles = {Box::from_limits(0.12, 0.0, 0.52, 0.2, 0.1, 0.58)};  // a detour
  queries[2].start = Eigen::Vector3d(0.4, 0.3, 0.3);                           // tool down, another corridor
  queries[2].goal = Eigen::Vector3d(0.4, -0.3, 0.3);
  queries[2].rpy = Eigen::Vector3d(kPi, 0, 0);
  for (const Scenario& s : queries) {
    const RoadmapResult on = crossing_answer(robot, s, true), off = crossing_answer(robot, s, false);
    EXPECT_EQ(on.code, off.code);
    EXPECT_EQ(on.reason, off.reason);
    EXPECT_EQ(on.rounds, off.rounds);
    EXPECT_EQ(on.expanded, off.expanded);
    ASSERT_EQ(on.path.rows(), off.path.rows());
    EXPECT_TRUE((on.path.array() == off.path.array()).all());
    EXPECT_TRUE((on.joints.array() == off.joints.array()).all());
  }
}

}  // namespace
}  // namespace bezga
