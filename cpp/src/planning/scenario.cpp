#include "bezga/planning/scenario.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "bezga/core/error.hpp"
#include "bezga/geometry/orientation.hpp"
#include "bezga/kinematics/ik.hpp"
#include "detail/number_format.hpp"

namespace bezga {
namespace {

using detail::degrees;

std::string metres(double m) { return detail::significant(m, 3); }

void check_finite3(const Eigen::Vector3d& v, const char* what) {
  if (!v.allFinite()) throw_invalid(what, " must be finite, got ", detail::shortest3(v));
}

// Why no IK branch at (rotation, p) is within the limits ("" when one is), in words after the point.
std::string endpoint_problem(const Robot& robot, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& p) {
  const double excess = robot.reach_excess(rotation, p);
  if (excess > 0)
    return detail::concat("is out of reach: its wrist centre is ", metres(excess), " m beyond the arm's reach");
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = rotation;
  pose.topRightCorner<3, 1>() = p;
  const IkSolution s = solve_ik(robot, pose);
  std::string why;
  bool any_reachable = false;
  for (int b = 0; b < kBranches; ++b) {
    if (s.valid[b]) return "";
    if (!s.reachable[b]) continue;
    any_reachable = true;
    for (int j = 0; j < kJoints; ++j)
      if (!robot.joint_within_limits(j, s.q[b][j])) {
        why += detail::concat(why.empty() ? "" : "; ", kBranchNames[b], ": joint ", j + 1, " = ", degrees(s.q[b][j]),
                              " deg outside [", degrees(robot.limits().lower[j]), ", ",
                              degrees(robot.limits().upper[j]), "]");
        break;
      }
  }
  if (!any_reachable) return "is out of reach: no IK branch reaches it";
  return detail::concat("is within reach, but no IK branch is within the joint limits of robot '", robot.name(), "' (",
                        why, ")");
}

// The rotations an end may take under the task's freedom, the nominal (or the interval's point
// nearest it) first: the free angle every kEndpointStep across [lo, hi] and both ends, each
// upright and tilted by tilt_tolerance in eight directions.
constexpr double kEndpointStep = kPi / 36;  // 5 deg
std::vector<Eigen::Matrix3d> endpoint_rotations(const Scenario& s, const Eigen::Matrix3d& nominal) {
  std::vector<double> angles{0.0};
  if (s.free_axis_rotation) {
    const auto [lo, hi] = *s.free_axis_rotation;
    angles = {std::clamp(0.0, lo, hi)};
    const int steps = static_cast<int>(std::ceil((hi - lo) / kEndpointStep));
    for (int k = 0; k <= steps; ++k) angles.push_back(k == steps ? hi : lo + k * kEndpointStep);
  }
  std::vector<std::array<double, 2>> tilts{{0.0, 0.0}};
  if (s.tilt_tolerance > 0)
    for (int k = 0; k < 8; ++k)
      tilts.push_back({s.tilt_tolerance * std::cos(k * kPi / 4), s.tilt_tolerance * std::sin(k * kPi / 4)});
  std::vector<Eigen::Matrix3d> out;
  for (const auto& tilt : tilts)
    for (double angle : angles) out.push_back(free_orientation(nominal, angle, tilt[0], tilt[1]));
  return out;
}

// The start or the goal must have at least one IK branch within the limits: at the nominal
// rotation, or with orientation freedom at one of the rotations the freedom allows (sampled).
void check_endpoint(const Scenario& scenario, const Robot& robot, const Eigen::Matrix3d& nominal,
                    const Eigen::Vector3d& p, const char* what) {
  const std::vector<Eigen::Matrix3d> rotations = endpoint_rotations(scenario, nominal);  // {nominal} without freedom
  const std::string first = endpoint_problem(robot, rotations.front(), p);
  if (first.empty()) return;
  for (std::size_t k = 1; k < rotations.size(); ++k)
    if (endpoint_problem(robot, rotations[k], p).empty()) return;
  if (!has_orientation_freedom(scenario)) throw_invalid(what, " ", detail::shortest3(p), " ", first);
  std::string freedom;
  if (scenario.free_axis_rotation)
    freedom = detail::concat("for every rotation about the tool axis in [", degrees(scenario.free_axis_rotation->at(0)),
                             ", ", degrees(scenario.free_axis_rotation->at(1)), "] deg (sampled every 5 deg)");
  if (scenario.tilt_tolerance > 0)
    freedom += detail::concat(freedom.empty() ? "" : " and ", "with the tool axis upright or tilted by ",
                              degrees(scenario.tilt_tolerance), " deg");
  throw_invalid(what, " ", detail::shortest3(p), " ", first, "; the same ", freedom);
}

}  // namespace

Eigen::Matrix3d tool_rotation(const Scenario& s) { return rpy_to_rotation(s.rpy[0], s.rpy[1], s.rpy[2]); }

Eigen::Matrix3d goal_rotation(const Scenario& s) {
  if (!s.goal_rpy) return tool_rotation(s);
  const Eigen::Vector3d& g = *s.goal_rpy;
  return rpy_to_rotation(g[0], g[1], g[2]);
}

bool has_orientation_freedom(const Scenario& s) { return s.free_axis_rotation.has_value() || s.tilt_tolerance > 0; }

bool has_obstacles(const Scenario& s) { return !s.obstacles.empty() || (s.cell && !s.cell->empty()); }

std::size_t obstacle_count(const Scenario& s) { return s.obstacles.size() + (s.cell ? s.cell->shapes().size() : 0); }

std::string obstacle_label(const Scenario& s, int index) {
  const auto k = static_cast<std::size_t>(index);
  if (index < 0) return "no obstacle";
  if (k < s.obstacles.size()) return detail::concat("box ", k);
  const std::size_t i = k - s.obstacles.size();
  if (s.cell && i < s.cell->shapes().size()) return shape_label(s.cell->shapes()[i], i);
  return detail::concat("obstacle ", k);
}

OrientationPath orientation_path(const Scenario& s) { return OrientationPath(tool_rotation(s), goal_rotation(s)); }

void validate(const Scenario& s) {
  if (s.points < 2) throw_invalid("scenario.points must be at least 2, got ", s.points);
  if (s.points > kMaxPoints) throw_invalid("scenario.points must be at most ", kMaxPoints, ", got ", s.points);
  check_finite3(s.start, "scenario.start");
  check_finite3(s.goal, "scenario.goal");
  check_finite3(s.rpy, "scenario.rpy");
  if (s.goal_rpy) check_finite3(*s.goal_rpy, "scenario.goal_rpy");
  if (!std::isfinite(s.safe_distance) || s.safe_distance < 0)
    throw_invalid("scenario.safe_distance must be finite and at least 0, got ", detail::shortest(s.safe_distance));
  if (!(s.min_wrist_margin >= 0 && s.min_wrist_margin <= 1))
    throw_invalid("scenario.min_wrist_margin must be between 0 and 1 (|sin theta5|), got ",
                  detail::shortest(s.min_wrist_margin));
  if (s.free_axis_rotation) {
    const auto [lo, hi] = *s.free_axis_rotation;
    if (!std::isfinite(lo) || !std::isfinite(hi))
      throw_invalid("scenario.free_axis_rotation must be finite, got (", detail::shortest(lo), ", ",
                    detail::shortest(hi), ")");
    if (lo > hi)
      throw_invalid("scenario.free_axis_rotation (lo, hi) must have lo <= hi, got (", detail::shortest(lo), ", ",
                    detail::shortest(hi), ")");
    if (hi - lo > kTwoPi * (1 + 1e-12))
      throw_invalid("scenario.free_axis_rotation must span at most 2 pi (a full turn), got (", detail::shortest(lo),
                    ", ", detail::shortest(hi), ")");
  }
  if (!(s.tilt_tolerance >= 0 && s.tilt_tolerance < kPi / 2))
    throw_invalid("scenario.tilt_tolerance must be at least 0 and below pi/2 rad, got ",
                  detail::shortest(s.tilt_tolerance));
  if (!std::isfinite(s.reduction))
    throw_invalid("scenario.reduction must be finite, got ", detail::shortest(s.reduction));
  for (std::size_t i = 0; i < s.obstacles.size(); ++i)
    validate(s.obstacles[i], detail::concat("scenario.obstacles[", i, "]"));
  if (s.cell && !s.cell->empty() && !(s.cell->cap() > s.safe_distance))
    throw_invalid("scenario.cell: its distance cap ", detail::shortest(s.cell->cap()),
                  " m must be above scenario.safe_distance ", detail::shortest(s.safe_distance), " m");
}

void validate(const Scenario& s, const Robot& robot) {
  validate(s);
  check_endpoint(s, robot, tool_rotation(s), s.start, "scenario.start");
  check_endpoint(s, robot, goal_rotation(s), s.goal, "scenario.goal");
}

}  // namespace bezga
