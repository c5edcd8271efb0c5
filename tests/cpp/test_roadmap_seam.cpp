// A joint whose limits exceed a full turn by a rounding only (the IRB 2400's joint 1, +-3.1416
// rad): the roadmap's edges do not cross its +-pi seam (joint_angles.hpp full_turn), which the
// executable check's walk cannot cross either, so its queries are planned instead of being left
// unresolved after path upon path refused at the seam.
#include <gtest/gtest.h>

#include <cmath>

#include "bezga/analysis/executable.hpp"
#include "bezga/core/math.hpp"
#include "bezga/planning/roadmap.hpp"
#include "test_support.hpp"

namespace bezga {
namespace {

TEST(RoadmapSeam, QueryBehindTheIrb2400IsPlannedOnOneSideOfJointOnesSeam) {
  const Robot robot = Robot::preset("abb-irb2400");
  ASSERT_GT(robot.limits().upper[0] - robot.limits().lower[0], kTwoPi);  // a hair over a turn
  ASSERT_LT(robot.limits().upper[0] - robot.limits().lower[0], kTwoPi + 1e-4);
  // bench/compare/roadmap_grids.py's query 3 of the IRB 2400 (tool down, one box): unresolved
  // while joint 1 compared modulo 2 pi.
  Scenario s;
  s.start = Eigen::Vector3d(-1.2037048031550324, -0.4949212717501916, 0.3391019540239265);
  s.goal = Eigen::Vector3d(-0.39708372503243483, 0.349330092249714, 0.06703441616216982);
  s.rpy = Eigen::Vector3d(kPi, 0, 0);
  s.safe_distance = 0.01;
  s.obstacles = {Box::from_limits(-0.8520089222322028, -0.124410247888708, 0.15145352695457898, -0.7487796059552644,
                                  -0.02118093161176962, 0.25468284323151735)};
  const RoadmapResult r = plan_roadmap(robot, s);
  ASSERT_EQ(r.code, VerdictCode::solvable) << r.reason;
  const Points path = testing_support::resample(r.path, s.points);
  const ExecutableReport a = analyse_executable(robot, path, OrientationPath(tool_rotation(s)), s.obstacles);
  EXPECT_TRUE(a.executable) << "coverage " << a.coverage;
  EXPECT_GT(a.arm_clearance, 0.0);
  for (Eigen::Index i = 0; i < r.joints.rows(); ++i) {
    EXPECT_LE(r.joints(i, 0), robot.limits().upper[0]);
    EXPECT_GE(r.joints(i, 0), robot.limits().lower[0]);
  }
}

}  // namespace
}  // namespace bezga
