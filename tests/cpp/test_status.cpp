// The status of a path (status.hpp): decided from the analysis, each rule on a real path.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "bezga/analysis/executable.hpp"
#include "bezga/core/error.hpp"
#include "bezga/planning/planner.hpp"
#include "bezga/planning/status.hpp"

namespace bezga {
namespace {

Points seed_line() {
  const Scenario s;
  return (Points(2, 3) << s.start.transpose(), s.goal.transpose()).finished();
}

Points sampled(const Scenario& s) {
  Points path(s.points, 3);
  for (int i = 0; i < s.points; ++i)
    path.row(i) = (s.start + (s.goal - s.start) * (static_cast<double>(i) / (s.points - 1))).transpose();
  return path;
}

TEST(Status, NamesComeFromOneTableAndParseBack) {
  for (const Status s : {Status::executable, Status::infeasible, Status::not_found})
    EXPECT_EQ(parse_status(to_string(s)), s);
  EXPECT_STREQ(to_string(Status::not_found), "not-found");
  EXPECT_THROW(parse_status("yes"), InvalidArgument);
}

TEST(Status, AWristMarginBelowTheMinimumIsNotExecutableAndTheReasonSaysWhere) {
  // The seed's line on the paper arm passes close to theta5 = 0 (|sin theta5| about 0.002).
  Scenario s;
  s.points = 400;
  s.min_wrist_margin = 0;
  const Robot robot = Robot::preset("paper");
  const PathCheck free = check_path(robot, s, sampled(s));
  ASSERT_EQ(free.status, Status::executable) << free.reason;
  ASSERT_LT(free.wrist_margin, 0.01);
  s.min_wrist_margin = 0.01;
  const PathCheck c = check_path(robot, s, sampled(s));
  EXPECT_EQ(c.status, Status::not_found);
  EXPECT_EQ(c.wrist_margin_index, free.wrist_margin_index);
  char expected[96];
  std::snprintf(expected, sizeof expected, "wrist margin %.3f at point %d, minimum 0.01", c.wrist_margin,
                c.wrist_margin_index);
  EXPECT_NE(c.reason.find(expected), std::string::npos) << c.reason;
}

TEST(Status, APathThroughABoxIsNotExecutable) {
  Scenario s;
  s.points = 400;
  s.min_wrist_margin = 0;
  s.obstacles = {Box::from_limits(0.0, -0.05, 0.45, 0.2, 0.15, 0.65)};
  const PathCheck c = check_path(Robot::preset("paper"), s, sampled(s));
  EXPECT_LT(c.clearance, 0);
  EXPECT_EQ(c.clearance_box, 0);
  EXPECT_EQ(c.status, Status::not_found);
  EXPECT_NE(c.reason.find("closest approach"), std::string::npos) << c.reason;
}

TEST(Status, EveryPlannerResultCarriesItsScenarioAndStatus) {
  Scenario s;
  s.points = 200;
  s.rpy = Eigen::Vector3d(0, 0, 0.1);
  const Planner planner(Robot::preset("paper"), s);
  const PlanResult line = planner.straight_line();
  EXPECT_EQ(line.scenario.rpy, s.rpy);
  EXPECT_EQ(line.status, check_path(planner.robot(), s, line.path).status);
  EXPECT_FALSE(line.reason.empty());
  const PlanResult given = planner.evaluate(seed_line());
  EXPECT_EQ(given.status, line.status);
}

}  // namespace
}  // namespace bezga
