// Planning a seven-joint arm as its six-joint sub-arm with joint 7 as the free turn about the tool
// axis; see redundant_plan.hpp.
#include "bezga/planning/redundant_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"

namespace bezga {
namespace {

constexpr int kHeldJoint = kRedundantJoints - 1;  // joint 7, 0-based

// "%.4g", as the Python front end words numbers in reasons.
std::string four_digits(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", value);
  return buffer;
}

// The analysis the status is decided from, as PlanResult.analyse gives it: the path along the
// plan's orientations (or its scenario's rpy and goal_rpy without a freedom), the scenario's
// obstacles, the default step limit and precisions, the clearance certified at the safe distance.
ExecutableReport analyse_plan(const Robot& sub_arm, const PlanResult& plan) {
  const Scenario& scenario = plan.scenario;
  ExecutableOptions options;
  options.cell = scenario.cell.get();
  options.certified_clearance = scenario.safe_distance;
  if (plan.freedom.rows() > 0) {
    std::vector<Eigen::Matrix3d> samples(static_cast<std::size_t>(plan.orientations.rows()));
    for (Eigen::Index i = 0; i < plan.orientations.rows(); ++i)
      samples[static_cast<std::size_t>(i)] =
          Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(plan.orientations.row(i).data());
    return analyse_executable(sub_arm, plan.path, OrientationPath::sampled(std::move(samples)), scenario.obstacles,
                              options);
  }
  const Eigen::Vector3d& goal = scenario.goal_rpy ? *scenario.goal_rpy : scenario.rpy;
  const OrientationPath along(rpy_to_rotation(scenario.rpy[0], scenario.rpy[1], scenario.rpy[2]),
                              rpy_to_rotation(goal[0], goal[1], goal[2]));
  return analyse_executable(sub_arm, plan.path, along, scenario.obstacles, options);
}

}  // namespace

std::array<double, 2> joint7_turn_interval(double lower, double upper, double turn) {
  if (upper - lower > 2 * kPi) {
    const double middle = 0.5 * (lower + upper);
    lower = middle - kPi, upper = middle + kPi;
  }
  return turn > 0 ? std::array<double, 2>{-upper, -lower} : std::array<double, 2>{lower, upper};
}

RedundantPlanResult plan_redundant(const RedundantArm& arm, const Scenario& scenario, const GAConfig& config, int order,
                                   int segments, const ProgressFn& progress, const std::atomic<bool>* cancel) {
  if (scenario.free_axis_rotation)
    throw_invalid(
        "scenario.free_axis_rotation must be empty for a seven-joint plan: joint 7 turns the tool about its "
        "axis and its limits are the freedom, got (",
        (*scenario.free_axis_rotation)[0], ", ", (*scenario.free_axis_rotation)[1], ")");
  const Robot sub = arm.sub_arm();  // InvalidArgument in words when the arm has no sub-arm
  const double turn = arm.sub_arm_turn();
  Scenario planned = scenario;
  planned.free_axis_rotation =
      joint7_turn_interval(arm.limits().lower[kHeldJoint], arm.limits().upper[kHeldJoint], turn);
  const Planner planner(sub, planned, config);
  return redundant_result(arm, sub, planner.plan(order, segments, progress, cancel));
}

RedundantPlanResult redundant_result(const RedundantArm& arm, const Robot& sub_arm, PlanResult plan) {
  RedundantPlanResult out;
  const Eigen::Index n = plan.path.rows();
  const double turn = arm.sub_arm_turn();
  const double lower = arm.limits().lower[kHeldJoint], upper = arm.limits().upper[kHeldJoint];
  out.redundancy.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double angle = plan.freedom.rows() > 0 ? plan.freedom(i, 0) : 0.0;
    const double q7 = -turn * angle;
    const double clipped = std::clamp(q7, lower, upper);
    out.redundancy[i] = std::abs(clipped - q7) <= kRedundancyLimitTolerance ? clipped : q7;
  }
  out.analysis = analyse_plan(sub_arm, plan);
  out.joints.resize(n, kRedundantJoints);
  const bool has_branch = out.analysis.joint_angles.rows() == n;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int j = 0; j < kJoints; ++j)
      out.joints(i, j) = has_branch ? out.analysis.joint_angles(i, j) : std::numeric_limits<double>::quiet_NaN();
    out.joints(i, kHeldJoint) = out.redundancy[i];
  }
  // The seven-joint tool rotation: the sub-arm's turned back by joint 7, R Rz(turn q7).
  out.orientations.resize(n, 9);
  const bool has_rotations = plan.orientations.rows() == n;
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    if (has_rotations)
      r = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(plan.orientations.row(i).data());
    const double a = turn * out.redundancy[i];
    const double c = std::cos(a), s = std::sin(a);
    const double z[3][3] = {{c, -s, 0.0}, {s, c, 0.0}, {0.0, 0.0, 1.0}};
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) {
        double sum = r(row, 0) * z[0][col];
        sum += r(row, 1) * z[1][col];
        sum += r(row, 2) * z[2][col];
        out.orientations(i, 3 * row + col) = sum;
      }
  }
  out.max_joint_step = default_max_joint_step(static_cast<int>(n));
  Eigen::Index at = 0;
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const double step = std::abs(out.redundancy[i + 1] - out.redundancy[i]);
    if (step > out.largest_redundancy_step) out.largest_redundancy_step = step, at = i;
  }
  out.status = plan.status;
  out.reason = plan.reason;
  out.warnings = plan.warnings;
  if (out.status == Status::executable && out.largest_redundancy_step > out.max_joint_step) {
    out.status = Status::not_found;
    out.reason = "joint 7 moves " + four_digits(out.largest_redundancy_step) + " rad between points " +
                 std::to_string(at) + " and " + std::to_string(at + 1) + ", more than the step limit " +
                 four_digits(out.max_joint_step) + " rad";
  }
  out.plan = std::move(plan);
  return out;
}

}  // namespace bezga
