// OMPL's constrained planning as a peer of bezga on one query: ProjectedStateSpace (the tool axis
// held on the query's nominal direction, the rotation about it free: tool_axis_problem.hpp) and
// RRT-Connect, with bezga's IK as the sampler on the manifold and bezga's clearance as the validity
// checker. bench/compare/ompl_peer.py runs it on the benchmark's queries and judges its paths.
//
//   ompl_constrained < query.txt
//
// The query, one keyword per line (metres, radians, seconds):
//   preset paper-limited        seed 12345            time_limit 5
//   start x y z                 goal x y z            rpy roll pitch yaw
//   safe_distance 0.05          margin 0.3            points 1000
//   box xmin ymin zmin xmax ymax zmax                 (one line per box, none or more)
// margin: the sampler's tool points are drawn in A and B's bounding box grown by it each way.
// Per arm configuration (ik.hpp: a shoulder and elbow choice, both its wrist branches) with clear
// states at both ends, in turn, each with an equal share of time_limit until one is solved: the
// states on it valid and clear at A (and at B) at 36 rotations about the tool axis are RRT-Connect's
// start states (and its GoalStates); states off the configuration are invalid, so that no motion
// crosses a shoulder or elbow singularity (bezga's status asks for one branch from A to B). The solution is simplified,
// its states joined along the manifold (PathGeometric::interpolate) and resampled at `points` states equally spaced in
// joint-space arc length, each projected onto the manifold and checked again.
//
// Writes "key value" lines (solved, reason, seconds, solve_seconds, checks, sampler counts, the
// dense path's largest tool-axis error by forward kinematics, smallest clearance and wrist margin,
// invalid states) and, when solved, one "q" line per dense state.
#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <ompl/base/ConstrainedSpaceInformation.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/constraint/ProjectedStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "bezga/core/error.hpp"
#include "bezga/kinematics/ik.hpp"
#include "tool_axis_problem.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using bezga_peer::ToolAxisValidity;

namespace {

constexpr double kProjectionTolerance = 1e-10;  // of the constraint's norm: the sine of the axis error
constexpr double kDelta = 0.05;                 // rad: the step along the manifold (OMPL's default)
constexpr int kEndRotations = 36;               // rotations about the tool axis at A and at B

struct Query {
  std::string preset;
  unsigned long seed = 0;
  double time_limit = 5, margin = 0.3;
  int points = 1000;
  bezga::Scenario scenario;
};

Eigen::Vector3d three(std::istringstream& in, const std::string& key) {
  Eigen::Vector3d v;
  if (!(in >> v[0] >> v[1] >> v[2])) throw bezga::InvalidArgument("query line '" + key + "' needs three numbers");
  return v;
}

Query read_query(std::istream& input) {
  Query q;
  std::string line;
  while (std::getline(input, line)) {
    std::istringstream in(line);
    std::string key;
    if (!(in >> key)) continue;
    if (key == "preset") {
      in >> q.preset;
    } else if (key == "seed") {
      in >> q.seed;
    } else if (key == "time_limit") {
      in >> q.time_limit;
    } else if (key == "margin") {
      in >> q.margin;
    } else if (key == "points") {
      in >> q.points;
    } else if (key == "safe_distance") {
      in >> q.scenario.safe_distance;
    } else if (key == "start") {
      q.scenario.start = three(in, key);
    } else if (key == "goal") {
      q.scenario.goal = three(in, key);
    } else if (key == "rpy") {
      q.scenario.rpy = three(in, key);
    } else if (key == "box") {
      const Eigen::Vector3d lo = three(in, key), hi = three(in, key);
      q.scenario.obstacles.push_back(bezga::Box{lo, hi});
    } else {
      throw bezga::InvalidArgument("unknown query key '" + key + "'");
    }
    if (in.fail()) throw bezga::InvalidArgument("query line '" + line + "' could not be read");
  }
  if (q.preset.empty()) throw bezga::InvalidArgument("query has no 'preset' line");
  if (!(q.time_limit > 0)) throw bezga::InvalidArgument("time_limit must be > 0");
  if (q.points < 2) throw bezga::InvalidArgument("points must be at least 2");
  return q;
}

bezga::Vector6d joints_of(const ob::State* state) {
  return bezga::Vector6d(*state->as<ob::ConstrainedStateSpace::StateType>());
}

double axis_error(const bezga::Robot& robot, const bezga::Vector6d& q, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d z = robot.fk(q).block<3, 1>(0, 2);
  return std::atan2(z.cross(axis).norm(), z.dot(axis));
}

// `count` states equally spaced in joint-space arc length along the polyline of `states`, each
// projected onto the constraint's manifold from the chord between its two neighbours.
std::vector<bezga::Vector6d> resample_on_manifold(const std::vector<bezga::Vector6d>& states, int count,
                                                  const ob::Constraint& constraint, long& failed_projections) {
  std::vector<double> length(states.size(), 0.0);
  for (std::size_t i = 1; i < states.size(); ++i) length[i] = length[i - 1] + (states[i] - states[i - 1]).norm();
  std::vector<bezga::Vector6d> out;
  std::size_t segment = 1;
  for (int k = 0; k < count; ++k) {
    const double at = length.back() * k / (count - 1);
    if (k == 0 || k == count - 1 || states.size() < 2) {
      out.push_back(k == 0 ? states.front() : states.back());
      continue;
    }
    while (segment + 1 < states.size() && length[segment] < at) ++segment;
    const double span = length[segment] - length[segment - 1];
    const double t = span > 0 ? (at - length[segment - 1]) / span : 0.0;
    Eigen::VectorXd q = states[segment - 1] + t * (states[segment] - states[segment - 1]);
    if (!constraint.project(q)) ++failed_projections;
    out.emplace_back(q);
  }
  return out;
}

struct ConfigurationAnswer {
  bool solved = false;
  std::string status;
  double solve_seconds = 0;
  std::vector<bezga::Vector6d> dense;
  long failed_projections = 0;
};

// RRT-Connect on arm configuration `configuration` from `starts` to any of `goals`.
ConfigurationAnswer plan_on_configuration(const Query& query, const bezga::Robot& robot, const Eigen::Matrix3d& nominal,
                                          const ToolAxisValidity& validity, int configuration,
                                          const std::vector<bezga::Vector6d>& starts,
                                          const std::vector<bezga::Vector6d>& goals, double time_limit,
                                          bezga_peer::SamplerCounts& counts) {
  using Clock = std::chrono::steady_clock;
  const bezga::Scenario& scenario = query.scenario;
  auto ambient = std::make_shared<ob::RealVectorStateSpace>(bezga::kJoints);
  ob::RealVectorBounds bounds(bezga::kJoints);
  for (int j = 0; j < bezga::kJoints; ++j) {
    bounds.setLow(j, robot.limits().lower[j]);
    bounds.setHigh(j, robot.limits().upper[j]);
  }
  ambient->setBounds(bounds);
  std::vector<bezga::Vector6d> ends(starts);
  ends.insert(ends.end(), goals.begin(), goals.end());
  const auto box = bezga_peer::workspace_box(scenario.start, scenario.goal, query.margin);
  // ProjectedStateSpace samples through its ambient space's sampler (and projects the result).
  ambient->setStateSamplerAllocator([&](const ob::StateSpace* space) {
    return std::make_shared<bezga_peer::ManifoldSampler>(space, robot, nominal, box, configuration, ends, counts);
  });
  auto constraint = std::make_shared<bezga_peer::ToolAxisConstraint>(robot, nominal);
  constraint->setTolerance(kProjectionTolerance);
  auto space = std::make_shared<ob::ProjectedStateSpace>(ambient, constraint);
  space->setDelta(kDelta);
  auto info = std::make_shared<ob::ConstrainedSpaceInformation>(space);
  og::SimpleSetup setup(info);
  setup.setStateValidityChecker([&](const ob::State* state) { return validity.valid(joints_of(state)); });
  std::vector<ob::State*> owned;
  auto state_of = [&](const bezga::Vector6d& q) {
    ob::State* s = space->allocState();
    s->as<ob::ConstrainedStateSpace::StateType>()->copy(q);
    owned.push_back(s);
    return s;
  };
  for (const auto& q : starts) setup.getProblemDefinition()->addStartState(state_of(q));
  auto goal = std::make_shared<ob::GoalStates>(info);
  for (const auto& q : goals) goal->addState(state_of(q));
  setup.setGoal(goal);
  setup.setPlanner(std::make_shared<og::RRTConnect>(info));
  setup.setup();

  ConfigurationAnswer answer;
  const auto solving = Clock::now();
  const ob::PlannerStatus status = setup.solve(time_limit);
  answer.solve_seconds = std::chrono::duration<double>(Clock::now() - solving).count();
  answer.status = status.asString();
  answer.solved = status == ob::PlannerStatus::EXACT_SOLUTION;
  if (answer.solved) {
    setup.simplifySolution();
    og::PathGeometric path = setup.getSolutionPath();
    path.interpolate();  // states along the manifold, at most delta apart
    std::vector<bezga::Vector6d> states;
    for (std::size_t i = 0; i < path.getStateCount(); ++i) states.push_back(joints_of(path.getState(i)));
    answer.dense = resample_on_manifold(states, query.points, *constraint, answer.failed_projections);
  }
  for (ob::State* s : owned) space->freeState(s);
  return answer;
}

int run(const Query& query) {
  using Clock = std::chrono::steady_clock;
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(query.seed);  // before any RNG exists: the whole run follows from the seed
  const auto began = Clock::now();
  const bezga::Robot robot = bezga::Robot::preset(query.preset);
  const bezga::Scenario& scenario = query.scenario;
  const Eigen::Matrix3d nominal = bezga::rpy_to_rotation(scenario.rpy[0], scenario.rpy[1], scenario.rpy[2]);
  ToolAxisValidity validity(robot, scenario);
  // The arm configurations with clear states at both ends, each planned in turn with an equal share
  // of the time limit until one is solved.
  std::vector<int> configurations;
  std::array<std::vector<bezga::Vector6d>, bezga::kArmConfigurations> starts, goals;
  std::size_t start_states = 0, goal_states = 0;
  for (int k = 0; k < bezga::kArmConfigurations; ++k) {
    validity.require_configuration(k);
    starts[k] = bezga_peer::end_configurations(robot, nominal, scenario.start, kEndRotations, k, validity);
    goals[k] = bezga_peer::end_configurations(robot, nominal, scenario.goal, kEndRotations, k, validity);
    start_states += starts[k].size();
    goal_states += goals[k].size();
    if (!starts[k].empty() && !goals[k].empty()) configurations.push_back(k);
  }
  std::cout.precision(17);
  std::cout << "start_states " << start_states << "\ngoal_states " << goal_states << "\nconfigurations "
            << configurations.size() << "\n";
  auto seconds_since = [&](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  if (configurations.empty()) {
    std::cout << "solved 0\nreason no arm configuration has clear states at both A and B at " << kEndRotations
              << " rotations\nseconds " << seconds_since(began) << "\n";
    return 0;
  }
  bezga_peer::SamplerCounts counts;
  ConfigurationAnswer answer;
  double solve_seconds = 0;
  int solved_on = -1;
  for (int k : configurations) {
    validity.require_configuration(k);
    answer = plan_on_configuration(query, robot, nominal, validity, k, starts[k], goals[k],
                                   query.time_limit / configurations.size(), counts);
    solve_seconds += answer.solve_seconds;
    if (answer.solved) {
      solved_on = k;
      break;
    }
  }
  const bool solved = answer.solved;
  const std::vector<bezga::Vector6d>& dense = answer.dense;
  const long failed_projections = answer.failed_projections;
  const double seconds = seconds_since(began);
  const std::string status = answer.status;
  if (solved) std::cout << "configuration " << bezga::kArmConfigurationNames[solved_on] << "\n";

  std::cout << "solved " << solved << "\nreason "
            << (solved ? "exact solution" : "no path within the time limit (" + status + ")") << "\nseconds " << seconds
            << "\nsolve_seconds " << solve_seconds << "\nchecks " << validity.checks() << "\nsampler_draws "
            << counts.draws << "\nsampler_ik_tries " << counts.ik_tries << "\nsampler_fallbacks " << counts.fallbacks
            << "\n";
  if (!solved) return 0;
  double worst_axis = 0, clearance = std::numeric_limits<double>::infinity(), wrist = 1, joint_length = 0;
  long invalid = 0;
  for (std::size_t i = 0; i < dense.size(); ++i) {
    worst_axis = std::max(worst_axis, axis_error(robot, dense[i], nominal.col(2)));
    clearance = std::min(clearance, validity.clearance(dense[i]));
    wrist = std::min(wrist, validity.wrist_margin(dense[i]));
    if (!validity.valid(dense[i])) ++invalid;
    if (i > 0) joint_length += (dense[i] - dense[i - 1]).norm();
  }
  std::cout << "axis_error " << worst_axis << "\nclearance " << clearance << "\nwrist_margin " << wrist
            << "\ninvalid_states " << invalid << "\nfailed_projections " << failed_projections << "\njoint_length "
            << joint_length << "\n";
  for (const auto& q : dense) {
    std::cout << "q";
    for (int j = 0; j < bezga::kJoints; ++j) std::cout << ' ' << q[j];
    std::cout << "\n";
  }
  return 0;
}

}  // namespace

int main() {
  try {
    return run(read_query(std::cin));
  } catch (const std::exception& e) {
    std::cerr << "ompl_constrained: " << e.what() << "\n";
    return 2;
  }
}
