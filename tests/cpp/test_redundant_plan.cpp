// The seven-joint plan in the core (redundant_plan.hpp): the Panda planned with joint 7 as the
// path's redundancy parameter, its seven joints on the path, the answer the same on 1 and 2
// threads, the joint-7 step check, and the trajectory a C++ controller streams from it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/planning/redundant_plan.hpp"
#include "bezga/trajectory/trajectory.hpp"

namespace bezga {
namespace {

RedundantArm redundant_plan_panda() {
  return RedundantArm::from_urdf(std::string(BEZGA_SOURCE_DIR) + "/examples/robots/non-spherical/panda.urdf");
}

// The query of tests/python/test_seven_plan.py: in front of the Panda, tool down.
Scenario redundant_plan_query() {
  Scenario s;
  s.start = {0.45, -0.25, 0.35};
  s.goal = {0.45, 0.25, 0.45};
  s.rpy = {kPi, 0, 0};
  s.points = 200;
  return s;
}

GAConfig redundant_plan_ga(int threads) {
  GAConfig ga;
  ga.population = 30;
  ga.generations = 30;
  ga.seed = 3;
  ga.objective = ObjectiveKind::executable;
  ga.threads = threads;
  return ga;
}

TEST(RedundantPlan, ThePandaPlansWithJoint7OnThePathAndStreamsItsTrajectory) {
  const RedundantArm arm = redundant_plan_panda();
  const Scenario query = redundant_plan_query();
  const RedundantPlanResult r = plan_redundant(arm, query, redundant_plan_ga(1), 3);
  ASSERT_EQ(r.status, Status::executable) << r.reason;
  EXPECT_EQ(r.status, r.plan.status);
  EXPECT_EQ(r.reason, r.plan.reason);
  ASSERT_EQ(r.joints.rows(), query.points);
  ASSERT_EQ(r.joints.cols(), kRedundantJoints);
  EXPECT_TRUE(r.joints.allFinite());
  const double lower = arm.limits().lower[6], upper = arm.limits().upper[6];
  for (Eigen::Index i = 0; i < r.joints.rows(); ++i) {
    EXPECT_EQ(r.joints(i, 6), r.redundancy[i]);
    EXPECT_GE(r.redundancy[i], lower);
    EXPECT_LE(r.redundancy[i], upper);
    if (i > 0) {
      EXPECT_LE((r.joints.row(i) - r.joints.row(i - 1)).cwiseAbs().maxCoeff(), r.max_joint_step) << i;
    }
    // The seven-joint FK at the joints is the path's point with the task's rotation.
    const Pose pose = arm.fk(Vector7d(r.joints.row(i).transpose()));
    EXPECT_LE((pose.topRightCorner<3, 1>() - r.plan.path.row(i).transpose()).norm(), 1e-9) << i;
    EXPECT_LE((pose.topLeftCorner<3, 3>() - rpy_to_rotation(kPi, 0, 0)).cwiseAbs().maxCoeff(), 1e-9) << i;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rotation(r.orientations.row(i).data());
    EXPECT_LE((rotation - pose.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-9) << i;
  }
  // The controller's motion: seven joints within their limits at every sample (finite differences).
  const double rate = 250;
  const Trajectory t = time_parameterize(arm, r.joints, Eigen::VectorXd(), robot_limits(arm), rate);
  ASSERT_EQ(t.q.cols(), kRedundantJoints);
  EXPECT_EQ((t.q.row(0) - r.joints.row(0)).cwiseAbs().maxCoeff(), 0.0);
  for (Eigen::Index k = 1; k + 1 < t.q.rows(); ++k)
    for (int j = 0; j < kRedundantJoints; ++j) {
      EXPECT_LE(std::abs(t.q(k + 1, j) - t.q(k - 1, j)) * rate / 2, arm.max_velocity()[j] * 1.01) << k;
      EXPECT_LE(std::abs(t.q(k + 1, j) - 2 * t.q(k, j) + t.q(k - 1, j)) * rate * rate,
                arm.max_acceleration()[j] * 1.01 + 1e-6)
          << k;
    }
}

TEST(RedundantPlan, TheAnswerIsTheSameOnOneAndTwoThreads) {
  const RedundantArm arm = redundant_plan_panda();
  const RedundantPlanResult one = plan_redundant(arm, redundant_plan_query(), redundant_plan_ga(1), 3);
  const RedundantPlanResult two = plan_redundant(arm, redundant_plan_query(), redundant_plan_ga(2), 3);
  EXPECT_EQ(one.status, two.status);
  EXPECT_EQ(one.reason, two.reason);
  ASSERT_EQ(one.joints.rows(), two.joints.rows());
  EXPECT_TRUE((one.plan.path.array() == two.plan.path.array()).all());
  EXPECT_TRUE(
      ((one.joints.array() == two.joints.array()) || (one.joints.array().isNaN() && two.joints.array().isNaN())).all());
}

TEST(RedundantPlan, AJoint7StepOverTheLimitIsNotFoundAndItsOwnFreedomIsRefused) {
  const RedundantArm arm = redundant_plan_panda();
  RedundantPlanResult r = plan_redundant(arm, redundant_plan_query(), redundant_plan_ga(1), 3);
  ASSERT_EQ(r.status, Status::executable) << r.reason;
  PlanResult jumped = r.plan;
  for (Eigen::Index i = 100; i < jumped.freedom.rows(); ++i) jumped.freedom(i, 0) += 0.5;
  const RedundantPlanResult seven = redundant_result(arm, arm.sub_arm(), jumped);
  EXPECT_EQ(seven.status, Status::not_found);
  EXPECT_EQ(seven.reason.rfind("joint 7 moves 0.", 0), 0u) << seven.reason;
  EXPECT_NE(seven.reason.find("between points 99 and 100"), std::string::npos) << seven.reason;
  Scenario own = redundant_plan_query();
  own.free_axis_rotation = std::array<double, 2>{0.0, 1.0};
  try {
    plan_redundant(arm, own, redundant_plan_ga(1), 3);
    FAIL() << "a seven-joint plan took a free rotation of its own";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.free_axis_rotation must be empty"), std::string::npos) << e.what();
  }
  const std::array<double, 2> interval = joint7_turn_interval(-2.9, 2.8, 1.0);
  EXPECT_EQ(interval[0], -2.8);
  EXPECT_EQ(interval[1], 2.9);
}

}  // namespace
}  // namespace bezga
