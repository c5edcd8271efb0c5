// The roadmap with the rotation about the tool axis free (steps.hpp, plan_free_rotation): the
// answer at each sampled rotation, nearest the nominal one first, until one is solvable and
// clear; a verdict only when every sampled rotation has one.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "bezga/collision/capsules.hpp"
#include "bezga/core/error.hpp"
#include "bezga/geometry/orientation.hpp"
#include "detail/number_format.hpp"
#include "planning/roadmap/clock.hpp"
#include "planning/roadmap/steps.hpp"

namespace bezga::roadmap {
namespace {

// Angles closer than this are the same sample.
constexpr double kSameAngle = 1e-12;

using detail::degrees;

// The interval and its sampling, as the reasons quote it.
std::string interval_words(double lo, double hi, std::size_t samples) {
  return "[" + degrees(lo) + " deg, " + degrees(hi) + " deg] (" + std::to_string(samples) + " rotations, every " +
         degrees(kRoadmapAngleStep) + " deg)";
}

// Whether turning the tool about its own z axis turns joint 6 alone: the tool point lies on
// joint 6's axis and the tool's z axis is that axis (a turn of joint 6 keeps both), and joint 6
// takes every angle the IK gives (its limits hold (-pi, pi]), and no capsule moves with joint 6
// (a link-6 or tool capsule on the axis). Then theta1..theta5 and the clearance do not depend on
// the rotation, and over a full turn joint 6 may stay at any angle.
bool turns_joint6_alone(const Robot& robot) {
  const JointLimits& limits = robot.limits();
  if (!(limits.lower[kJoints - 1] <= -kPi + kLimitTolerance && limits.upper[kJoints - 1] >= kPi - kLimitTolerance))
    return false;
  for (const double q6 : {0.2, 2.9}) {
    Vector6d q;
    q << 0.4, -0.3, 0.5, 0.7, -0.9, q6;
    const Pose a = robot.fk(q);
    q[kJoints - 1] += 1.0;
    const Pose b = robot.fk(q);
    const double scale = 1 + a.topRightCorner<3, 1>().norm();
    if ((a.topRightCorner<3, 1>() - b.topRightCorner<3, 1>()).norm() > 1e-12 * scale) return false;
    if ((a.block<3, 1>(0, 2) - b.block<3, 1>(0, 2)).norm() > 1e-12) return false;
    // The pieces the clearance measures must not move with joint 6 either (a capsule off its axis would).
    const ArmCapsules before = arm_capsules(robot, Vector6d(q - Vector6d::Unit(kJoints - 1))),
                      after = arm_capsules(robot, q);
    for (int c = 0; c < after.count; ++c)
      if ((before.capsule[c].a - after.capsule[c].a).norm() > 1e-12 * scale ||
          (before.capsule[c].b - after.capsule[c].b).norm() > 1e-12 * scale)
        return false;
  }
  return true;
}

// A solvable answer with joint 6 held at its angle at A: the joints so, and the rotation about
// the tool axis at each vertex what they give (forward kinematics against the nominal rotation),
// continuous along the path and at A within [lo, lo + 2 pi).
void hold_joint6(const Robot& robot, const Eigen::Matrix3d& nominal, double lo, RoadmapResult& r) {
  const double joint6 = r.joints(0, kJoints - 1);
  r.freedom.setZero(r.path.rows(), 3);
  double previous = 0;
  for (Eigen::Index i = 0; i < r.joints.rows(); ++i) {
    r.joints(i, kJoints - 1) = joint6;
    const Eigen::Matrix3d m = nominal.transpose() * robot.fk(r.joints.row(i).transpose()).topLeftCorner<3, 3>();
    double angle = std::atan2(m(1, 0), m(0, 0));
    if (i == 0)
      angle = lo + std::fmod(std::fmod(angle - lo, kTwoPi) + kTwoPi, kTwoPi);
    else
      angle = previous + std::remainder(angle - previous, kTwoPi);
    r.freedom(i, 0) = previous = angle;
  }
}

// The answer at one rotation, with its angle as the freedom of every vertex.
void set_freedom(double angle, RoadmapResult& r) {
  r.freedom.setZero(r.path.rows(), 3);
  r.freedom.col(0).setConstant(angle);
}

}  // namespace

}  // namespace bezga::roadmap

namespace bezga {

std::vector<double> roadmap_free_angles(double lo, double hi) {
  std::vector<double> angles;
  const auto add = [&](double a) {
    for (double x : angles)
      if (std::abs(x - a) < roadmap::kSameAngle) return;
    angles.push_back(a);
  };
  for (double k = std::ceil(lo / kRoadmapAngleStep - roadmap::kSameAngle);
       k * kRoadmapAngleStep <= hi + roadmap::kSameAngle; k += 1)
    add(std::clamp(k * kRoadmapAngleStep, lo, hi));
  add(lo);
  if (hi - lo < kTwoPi - roadmap::kSameAngle) add(hi);
  // A full turn: hi is lo's rotation, and so is the multiple of the step nearest hi.
  if (hi - lo >= kTwoPi - roadmap::kSameAngle)
    angles.erase(std::remove_if(angles.begin(), angles.end(), [&](double a) { return a > lo + kTwoPi - 1e-9; }),
                 angles.end());
  std::stable_sort(angles.begin(), angles.end(), [](double a, double b) {
    return std::abs(a) < std::abs(b) || (std::abs(a) == std::abs(b) && a < b);
  });
  return angles;
}

bool roadmap_searches_tilt(const Robot& robot, const Scenario& scenario) {
  if (!scenario.free_axis_rotation) return true;
  const auto [lo, hi] = *scenario.free_axis_rotation;
  return hi - lo >= kTwoPi - roadmap::kSameAngle && roadmap::turns_joint6_alone(robot);
}

}  // namespace bezga

namespace bezga::roadmap {

RoadmapResult plan_free_rotation(const Robot& robot, const Scenario& scenario, const RoadmapOptions& options) {
  const auto t0 = Clock::now();
  const auto [lo, hi] = *scenario.free_axis_rotation;
  const std::vector<double> angles = roadmap_free_angles(lo, hi);
  const Eigen::Matrix3d nominal = tool_rotation(scenario);
  std::optional<RoadmapResult> touching, unresolved;
  double unresolved_angle = 0;
  std::map<VerdictCode, int> tally;
  std::map<VerdictCode, std::pair<double, RoadmapResult>> first_of;  // per verdict: its rotation nearest the nominal
  double build_s = 0, search_s = 0;
  int rounds = 0;
  long long expanded = 0;
  bool cached = true;
  const auto finish = [&](RoadmapResult r, bool covers_freedom) {
    r.covers_freedom = covers_freedom;
    r.build_s = build_s, r.search_s = search_s, r.rounds = rounds, r.expanded = expanded, r.cached = cached;
    r.total_s = seconds_since(t0);
    return r;
  };
  // A full turn that moves joint 6 alone: one search with joint 6 left out, which holds for every
  // angle profile. Its graph holds every sampled rotation's, so when it cannot decide the sampled
  // rotations are not tried (36 more searches that end the same way, measured on both query sets).
  const bool joint6_alone = hi - lo >= kTwoPi - kSameAngle && turns_joint6_alone(robot);
  // A tilt or a changing orientation too: the orientation layers, joint 6 left free where the turn
  // moves it alone.
  const bool changing = !orientation_path(scenario).fixed();
  if (scenario.tilt_tolerance > 0 || changing) {
    if (!roadmap_searches_tilt(robot, scenario))
      throw_invalid("the roadmap searches a ", changing ? "changing orientation (goal_rpy)" : "tilt",
                    " with the rotation about the tool axis free only where that is a full turn moving joint 6 "
                    "alone: scenario.free_axis_rotation (",
                    lo, ", ", hi, ") on this robot must be empty or a full turn with ",
                    changing ? "scenario.goal_rpy set" : "scenario.tilt_tolerance above 0");
    return plan_orientation_layers(robot, scenario, options, true);
  }
  if (joint6_alone) {
    RoadmapResult r = plan_at_rotation(robot, scenario, nominal, options, true);
    build_s += r.build_s, search_s += r.search_s, rounds += r.rounds, expanded += r.expanded;
    cached = r.cached;
    const std::string interval = "[" + degrees(lo) + " deg, " + degrees(hi) + " deg]";
    if (r.solvable) {
      hold_joint6(robot, nominal, lo, r);
      r.reason += " (joint 6 held at " + degrees(r.joints(0, kJoints - 1)) +
                  " deg: the tool turns about its axis with the path, the free rotation in " + interval +
                  " moving joint 6 alone)";
      return finish(std::move(r), true);
    }
    if (r.code == VerdictCode::unresolved) {
      r.freedom.setZero(r.path.rows(), 3);
      r.reason = "with the rotation about the tool axis free in " + interval + " (joint 6 left free): " + r.reason;
    } else {
      r.reason = "no path for every rotation about the tool axis in " + interval +
                 ", fixed or changing along the path (it turns joint 6 alone, which the search left free): " + r.reason;
    }
    return finish(std::move(r), true);
  }
  for (double angle : angles) {
    RoadmapResult r = plan_at_rotation(robot, scenario, free_orientation(nominal, angle), options);
    build_s += r.build_s, search_s += r.search_s, rounds += r.rounds, expanded += r.expanded;
    cached = cached && r.cached;
    set_freedom(angle, r);
    if (r.solvable) {
      r.reason += " (at a fixed rotation of " + degrees(angle) + " deg about the tool axis, in the free interval " +
                  interval_words(lo, hi, angles.size()) + ")";
      if (r.clear) return finish(std::move(r), false);
      if (!touching) touching = std::move(r);
      continue;
    }
    if (r.code == VerdictCode::unresolved) {
      if (!unresolved) unresolved = std::move(r), unresolved_angle = angle;
      continue;
    }
    if (tally[r.code]++ == 0) first_of.emplace(r.code, std::make_pair(angle, std::move(r)));
  }
  if (touching) return finish(std::move(*touching), false);
  if (unresolved) {
    RoadmapResult r = std::move(*unresolved);
    r.reason = "no rotation about the tool axis in " + interval_words(lo, hi, angles.size()) +
               " gave a path that passes the check; at " + degrees(unresolved_angle) + " deg: " + r.reason;
    return finish(std::move(r), false);
  }
  // Every sampled rotation has a verdict: the one most of them give (on a tie, the one given
  // nearest the nominal rotation), the reason quoting the others and its own words there.
  VerdictCode code = tally.begin()->first;
  for (const auto& [c, count] : tally)
    if (count > tally[code] ||
        (count == tally[code] && std::abs(first_of.at(c).first) < std::abs(first_of.at(code).first)))
      code = c;
  const double verdict_angle = first_of.at(code).first;
  RoadmapResult r = std::move(first_of.at(code).second);
  std::string counts;
  for (const auto& [c, count] : tally)
    counts += (counts.empty() ? "" : ", ") + std::string(to_string(c)) + " at " + std::to_string(count);
  r.reason = "no path at any fixed rotation about the tool axis sampled in " + interval_words(lo, hi, angles.size()) +
             ": " + counts + "; at " + degrees(verdict_angle) + " deg: " + r.reason;
  r.freedom.resize(0, 3);
  return finish(std::move(r), false);
}

}  // namespace bezga::roadmap
