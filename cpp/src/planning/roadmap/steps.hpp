#pragma once
// Private to the roadmap: the named steps of plan_roadmap (plan.cpp), each gathering the facts
// of the verdicts it may decide (verdict.hpp).
#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/roadmap.hpp"
#include "planning/roadmap/query.hpp"
#include "planning/roadmap/verdict.hpp"

namespace bezga::roadmap {

// The branches at one end that are valid within the limits and clear of every box.
using Usable = std::array<bool, kBranches>;

// --- plan.cpp ---
// The roadmap's answer at one fixed tool rotation (what plan_roadmap gives without orientation
// freedom, there at tool_rotation(scenario)); the scenario already checked. joint6_free: joint 6
// held at its angle at A, the rotation about the tool axis following it (Query).
RoadmapResult plan_at_rotation(const Robot& robot, const Scenario& scenario, const Eigen::Matrix3d& rotation,
                               const RoadmapOptions& options, bool joint6_free = false);

// --- free_rotation.cpp ---
// plan_roadmap with scenario.free_axis_rotation set (roadmap.hpp, "Free rotation about the tool axis").
RoadmapResult plan_free_rotation(const Robot& robot, const Scenario& scenario, const RoadmapOptions& options);

// --- orientation_layers.cpp ---
// plan_roadmap over orientation layers (roadmap.hpp, docs/roadmap.md "Orientation layers"): the
// scenario's goal_rpy another rotation than rpy, or its tilt_tolerance above 0, or both.
// joint6_free: the rotation about the tool axis free over a full turn and turning joint 6 alone
// (plan_free_rotation), so joint 6 is held at its angle at A as there.
RoadmapResult plan_orientation_layers(const Robot& robot, const Scenario& scenario, const RoadmapOptions& options,
                                      bool joint6_free = false);

// --- pinned.cpp ---
// pinned_pieces (roadmap.hpp) with the end contacts at this tool rotation instead of the scenario's.
PinnedPieces pinned_pieces_at(const Robot& robot, const Scenario& scenario, const Eigen::Matrix3d& rotation);

// --- ends.cpp ---
// Why end e has no usable branch (nullopt when it has one); fills `usable` either way.
std::optional<EndFacts> end_facts(const Robot& robot, const Query& q, const Eigen::Matrix3d& rotation, int e,
                                  Usable& usable);
// The arm configurations with a usable branch at both ends, in order.
std::vector<int> shared_configurations(const Usable& at_a, const Usable& at_b);
// Every arm configuration not among `shared`, and why an end rules it out.
std::vector<ExcludedConfiguration> excluded_configurations(const Robot& robot, const Query& q,
                                                           const std::vector<int>& shared);

// --- repair.cpp ---
// A path the search found, and what the check said of it.
struct CheckedPath {
  CheckedPath() = default;
  CheckedPath(std::vector<std::size_t> nodes_, const Check& check_, int configuration_)
      : nodes(std::move(nodes_)), check(check_), configuration(configuration_) {}
  std::vector<std::size_t> nodes;
  Check check;
  int configuration = -1;
  // A path made straight through the wrist singularity (crossing.cpp) has vertices off the grid:
  // then these hold it (k x 3, A ... B) and its joints (k x 6), and `crossing` is the vertex that
  // lies on the singular curve; empty for a path of grid nodes.
  Points polyline;
  JointPath joints;
  int crossing = -1;
};
// A configuration's first search at one tier (nothing banned, the options' rate) when it did not
// reach B, with every node it closed and refused: diagnose reads it instead of searching again.
struct Unreached {
  int configuration = -1;
  Tier tier = Tier::safe_distance;
  Found found;
};
// What the search and check rounds found over the shared configurations.
struct Searched {
  std::optional<CheckedPath> best;  // the cheapest path that passed the check, at the first tier with one
  int refused = 0;                  // paths the check refused, over every tier and configuration
  CheckedPath last_refused;
  int rounds = 0;          // search + check rounds
  long long expanded = 0;  // nodes the searches expanded
  std::vector<Unreached> unreached;
  // Every refused path, with the tier it was found at, in the order the rounds found them.
  std::vector<std::pair<Tier, CheckedPath>> refused_paths;
  // Configuration k's first search at this tier, when it did not reach B; nullptr otherwise.
  const Found* unreached_at(int k, Tier tier) const;
};
// The rounds, tier by tier and configuration by configuration, each refused path repaired
// (roadmap.hpp, "The search").
Searched search_corridors(Query& q, const std::vector<int>& shared, const RoadmapOptions& options, int points);
// Why the check refused a path.
Refusal refusal(const Check& check);

// --- crossing.cpp ---
// The rounds found paths but none passed (the answer would be unresolved): each refused path
// whose break lies near a wrist singularity gets its passage replaced by a straight line through
// the singular curve (docs/roadmap.md, "Through the wrist singularity"), judged by the same check.
// The first that passes, at the first tier with one; nullopt when none does.
std::optional<CheckedPath> cross_wrist_singularity(Query& q, const Searched& searched);

// --- diagnose.cpp ---
// Why no path exists, from searches without the obstacles and with them (rate: the edges' rad
// per metre, the one `searched` ran at); adds their work to `expanded`. A search the rounds in
// `searched` already ran the same way is read from there, not run again.
Unsolvable diagnose(const Robot& robot, Query& q, const std::vector<int>& shared, const Usable& usable_a,
                    const Usable& usable_b, const Searched& searched, double rate, double resolution,
                    long long& expanded);
// joint-limit-band, no-kinematic-corridor or obstacles-cut, from those facts.
VerdictCode unsolvable_code(const Unsolvable& facts, const std::vector<int>& shared);

}  // namespace bezga::roadmap
