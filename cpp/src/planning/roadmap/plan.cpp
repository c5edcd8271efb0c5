// plan_roadmap (roadmap.hpp): the query's steps in the order the verdicts are decided.
#include <algorithm>
#include <cmath>
#include <memory>

#include "bezga/core/error.hpp"
#include "bezga/geometry/orientation.hpp"
#include "planning/roadmap/clock.hpp"
#include "planning/roadmap/steps.hpp"

namespace bezga {
namespace {

using roadmap::Clock;

void check_query(const Scenario& scenario, const RoadmapOptions& options) {
  if (!scenario.start.allFinite()) throw_invalid("scenario.start must be finite");
  if (!scenario.goal.allFinite()) throw_invalid("scenario.goal must be finite");
  if (!scenario.rpy.allFinite()) throw_invalid("scenario.rpy must be finite");
  if (scenario.points < 2 || scenario.points > kMaxPoints)
    throw_invalid("scenario.points must be between 2 and ", kMaxPoints, ", got ", scenario.points);
  if (!std::isfinite(scenario.safe_distance) || scenario.safe_distance < 0)
    throw_invalid("scenario.safe_distance must be finite and at least 0, got ", scenario.safe_distance);
  for (std::size_t k = 0; k < scenario.obstacles.size(); ++k)
    validate(scenario.obstacles[k], detail::concat("scenario.obstacles[", k, "]"));
  if (!std::isfinite(options.resolution)) throw_invalid("roadmap resolution must be finite, got ", options.resolution);
  if (!std::isfinite(options.rate) || !(options.rate > 0))
    throw_invalid("roadmap rate must be finite and above 0, got ", options.rate);
  if (options.max_rounds < 1) throw_invalid("roadmap max_rounds must be at least 1, got ", options.max_rounds);
}

// The path and joint angles along a node path, into r.
void set_path(const roadmap::Query& q, const std::vector<std::size_t>& nodes, RoadmapResult& r) {
  r.path.resize(static_cast<Eigen::Index>(nodes.size()), 3);
  r.joints.resize(static_cast<Eigen::Index>(nodes.size()), kJoints);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    r.path.row(static_cast<Eigen::Index>(i)) = q.position(nodes[i]).transpose();
    r.joints.row(static_cast<Eigen::Index>(i)) = q.angles_d(nodes[i]).transpose();
  }
}

// The same for a path that holds its own polyline (a crossing of the wrist singularity).
void set_path(const roadmap::Query& q, const roadmap::CheckedPath& path, RoadmapResult& r) {
  if (path.polyline.rows() == 0) return set_path(q, path.nodes, r);
  r.path = path.polyline;
  r.joints = path.joints;
}

// solvable: the path that passed the check, into r, and what it keeps.
roadmap::Verdict solvable(const Robot& robot, const roadmap::Query& q, const roadmap::CheckedPath& best,
                          RoadmapResult& r) {
  const roadmap::Check& c = best.check;
  r.solvable = true;
  r.branch = q.branch(best.nodes[0]);
  r.clearance = c.clearance;
  r.clear = q.no_obstacles() || c.clearance >= q.delta();
  r.arm_clearance = std::min(c.clearance, c.left_out.value);
  set_path(q, best, r);
  roadmap::Corridor facts{r.branch,
                          q.left_out_links(),
                          r.clear,
                          q.delta(),
                          r.clearance,
                          c.left_out,
                          roadmap::measures_fitted_capsules(robot),
                          std::nullopt};
  if (best.crossing >= 0) facts.crossing = best.polyline.row(best.crossing).transpose();
  return {VerdictCode::solvable, describe(facts, q)};
}

// unresolved: corridors join A and B in the graph, but no path the search found passed the
// check. That is no proof either way, and must never read as one (e.g. "obstacles-cut" without boxes).
// The last refused path goes into r, for the planner's GA to start from.
roadmap::Verdict unresolved(const roadmap::Query& q, const roadmap::Searched& searched, double h, RoadmapResult& r) {
  const roadmap::CheckedPath& last = searched.last_refused;
  set_path(q, last.nodes, r);
  const Eigen::Vector3d at = q.position(last.nodes[static_cast<std::size_t>(last.check.broken_edge)]);
  return {VerdictCode::unresolved,
          describe(roadmap::Unresolved{h, searched.refused, last.configuration, at, roadmap::refusal(last.check)}, q)};
}

}  // namespace

RoadmapResult roadmap::plan_at_rotation(const Robot& robot, const Scenario& scenario, const Eigen::Matrix3d& rotation,
                                        const RoadmapOptions& options, bool joint6_free) {
  const auto t0 = Clock::now();
  const double h = options.resolution > 0 ? options.resolution : default_roadmap_resolution(robot);

  RoadmapResult r;
  r.resolution = h;
  std::shared_ptr<const RoadmapGrid> grid = options.use_cache ? RoadmapGrid::get(robot, rotation, h, &r.cached)
                                                              : std::make_shared<const RoadmapGrid>(robot, rotation, h);
  // The grid fills its blocks as the query reads them: build_s is the time this query spent
  // filling, search_s the rest.
  const double filled_before = grid->build_seconds();
  const std::size_t blocks_before = grid->blocks_filled();
  const auto t_search = Clock::now();
  const PinnedPieces pinned = roadmap::pinned_pieces_at(robot, scenario, rotation);
  r.warnings = pinned.warnings;
  roadmap::Query q(*grid, robot, scenario, pinned.piece, joint6_free);
  const auto answer = [&](VerdictCode code, std::string reason) {
    r.code = code;
    r.reason = std::move(reason);
    r.build_s = grid->build_seconds() - filled_before;
    r.search_s = std::max(0.0, roadmap::seconds_since(t_search) - r.build_s);
    r.total_s = roadmap::seconds_since(t0);
    r.grid_points = grid->size();
    r.grid_blocks = grid->block_count();
    r.blocks_filled = grid->blocks_filled() - blocks_before;
    r.grid_bytes = grid->bytes();
    return r;
  };

  // Each end: out of reach, outside the limits, in collision on every branch.
  roadmap::Usable usable_a{}, usable_b{};
  for (int e = 0; e < 2; ++e)
    if (const auto facts = roadmap::end_facts(robot, q, rotation, e, e == 0 ? usable_a : usable_b))
      return answer(facts->code, describe(*facts, q));
  // Every branch at an end clear of the boxes, but some moving link within delta on all of them.
  if (!pinned.end_contacts.empty())
    return answer(
        pinned.end_contacts.front().end == 0 ? VerdictCode::start_in_collision : VerdictCode::goal_in_collision,
        roadmap::describe_end_contacts(pinned.end_contacts, scenario));
  const std::vector<int> shared = roadmap::shared_configurations(usable_a, usable_b);
  if (shared.empty())
    return answer(
        VerdictCode::no_shared_branch,
        roadmap::describe_no_shared_branch(usable_a, usable_b, roadmap::excluded_configurations(robot, q, shared), q));

  // The search: a path that passes the check, or refused paths only (nothing proved).
  const roadmap::Searched searched = roadmap::search_corridors(q, shared, options, scenario.points);
  r.rounds = searched.rounds;
  r.expanded = searched.expanded;
  if (searched.best) {
    roadmap::Verdict v = solvable(robot, q, *searched.best, r);
    return answer(v.code, std::move(v.reason));
  }
  if (searched.refused > 0) {
    // Before "unresolved": the refused paths' passages near a wrist singularity made straight through it.
    const std::optional<roadmap::CheckedPath> crossed =
        options.cross_singularity ? roadmap::cross_wrist_singularity(q, searched) : std::nullopt;
    if (crossed) {
      roadmap::Verdict v = solvable(robot, q, *crossed, r);
      return answer(v.code, std::move(v.reason));
    }
    roadmap::Verdict v = unresolved(q, searched, h, r);
    return answer(v.code, std::move(v.reason));
  }

  // Why not: per shared configuration, with the obstacles ignored and then with them.
  const roadmap::Unsolvable facts =
      roadmap::diagnose(robot, q, shared, usable_a, usable_b, searched, options.rate, h, r.expanded);
  const VerdictCode code = roadmap::unsolvable_code(facts, shared);
  return answer(code, describe(code, facts, q));
}

RoadmapResult plan_roadmap(const Robot& robot, const Scenario& scenario, const RoadmapOptions& options) {
  check_query(scenario, options);
  if (scenario.free_axis_rotation) return roadmap::plan_free_rotation(robot, scenario, options);
  if (!orientation_path(scenario).fixed() || scenario.tilt_tolerance > 0)
    return roadmap::plan_orientation_layers(robot, scenario, options);
  return roadmap::plan_at_rotation(robot, scenario, tool_rotation(scenario), options);
}

}  // namespace bezga
