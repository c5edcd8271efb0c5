#pragma once
// Planning a seven-joint arm (redundant_arm.hpp) with joint 7 as the path's redundancy parameter
// (docs/redundant-arms.md, "Planning").
//
// Holding joint 7 at v and asking the tool pose T is asking the six-joint sub-arm
// (RedundantArm::sub_arm: joints 1-6, link 7 at q7 = 0 part of the flange) for T Rz(-turn v),
// turn = RedundantArm::sub_arm_turn() = +-1. So the seven-joint plan is the sub-arm's plan with the
// rotation about the tool axis free (Scenario::free_axis_rotation) over joint 7's limits
// (joint7_turn_interval): the planner's angle curve is the joint-7 profile q7(s) = -turn angle(s),
// continuous and within the limits by the convex hull of its control points. The status, reason
// and warnings are the sub-arm plan's, except that an executable sub-arm plan whose joint 7 steps
// more than default_max_joint_step(n) between two points is not_found with that step as its
// reason. A C++ controller plans and streams the motion with
//
//   const bezga::RedundantArm arm = bezga::RedundantArm::from_urdf("panda.urdf");
//   const bezga::RedundantPlanResult plan = bezga::plan_redundant(arm, scenario, ga, 3);
//   if (plan.status == bezga::Status::executable)
//     stream(bezga::time_parameterize(arm, plan.joints, {}, bezga::robot_limits(arm)));
#include <Eigen/Core>
#include <array>
#include <atomic>
#include <string>
#include <vector>

#include "bezga/analysis/executable.hpp"
#include "bezga/geometry/bezier.hpp"
#include "bezga/kinematics/redundant_arm.hpp"
#include "bezga/kinematics/robot.hpp"
#include "bezga/planning/ga.hpp"
#include "bezga/planning/planner.hpp"
#include "bezga/planning/result.hpp"
#include "bezga/planning/scenario.hpp"
#include "bezga/planning/status.hpp"

namespace bezga {

// Joint 7's samples may pass a limit by the rounding of the Bezier sum (a few ulps); within this
// they are put back on the limit (robot.hpp's joint-limit tolerance).
constexpr double kRedundancyLimitTolerance = 1e-12;

struct RedundantPlanResult {
  PlanResult plan;            // the sub-arm's plan (its freedom's angle: the joint-7 turn)
  ExecutableReport analysis;  // the sub-arm's analysis of the path along plan.orientations
  // n x 7 rad: joints 1-6 on the analysis' best branch (NaN outside its stretch), joint 7 the profile.
  RowMatrixXd joints;
  Eigen::VectorXd redundancy;          // n: joint 7's angle at each point
  Rotations orientations;              // n x 9: the seven-joint arm's tool rotation (the task's)
  double max_joint_step = 0;           // rad: default_max_joint_step(n), the limit joint 7's steps are held to
  double largest_redundancy_step = 0;  // rad: joint 7's largest step between two points
  Status status = Status::not_found;
  std::string reason;
  std::vector<std::string> warnings;
};

// The rotation about the tool axis that joint 7's limits [lower, upper] allow the sub-arm: the
// angle is -turn q7. A range wider than a full turn is cut to the full turn about its middle.
std::array<double, 2> joint7_turn_interval(double lower, double upper, double turn);

// Plans `scenario` for the arm as above. InvalidArgument: "scenario.free_axis_rotation must be
// empty for a seven-joint plan ..." (joint 7 is that freedom), the sub-arm's refusals (an arm
// without one, a tool off joint 7's axis), and every refusal of Planner and Planner::plan. The
// answer is the same for every thread count (the planner's rule).
RedundantPlanResult plan_redundant(const RedundantArm& arm, const Scenario& scenario, const GAConfig& config, int order,
                                   int segments = kSegmentsDefault, const ProgressFn& progress = {},
                                   const std::atomic<bool>* cancel = nullptr);

// The seven-joint result of the sub-arm's plan `plan` (the second half of plan_redundant).
RedundantPlanResult redundant_result(const RedundantArm& arm, const Robot& sub_arm, PlanResult plan);

}  // namespace bezga
