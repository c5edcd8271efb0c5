// The roadmap's search and check rounds (steps.hpp, search_corridors): A* per shared arm
// configuration, tier by tier, every path found checked, every refused path repaired.
#include <algorithm>
#include <limits>

#include "bezga/analysis/executable.hpp"
#include "planning/roadmap/steps.hpp"

namespace bezga::roadmap {
namespace {

// After this many refusals on one configuration, a repair removes the edges beside the broken
// one too: edge by edge is slow through a wide bad patch near a singularity.
constexpr int kWidenAfter = 10;

// The rounds on one configuration at one tier, until a path passes the check, the search finds
// none, or options.max_rounds. A refused path has its broken edge removed, or, where the step
// limit broke, the rate lowered to what its length allows; removed edges stay removed.
std::optional<CheckedPath> rounds_on(Query& q, int k, Tier tier, const RoadmapOptions& options, int points,
                                     double& cost, Searched& out) {
  Banned banned;
  double rate = options.rate;
  int failed = 0;
  for (int round = 0; round < options.max_rounds; ++round) {
    ++out.rounds;
    // The first search keeps what it closed: when it does not reach B, diagnose reads it.
    Found f = q.search(k, tier, rate, banned, round == 0);
    out.expanded += f.expanded;
    if (f.nodes.empty()) {
      if (round == 0) out.unreached.push_back(Unreached{k, tier, std::move(f)});
      return std::nullopt;
    }
    const Check c = q.check(f.nodes, tier);
    if (c.broken_edge < 0) {
      cost = f.cost;
      return CheckedPath{std::move(f.nodes), c, k};
    }
    ++failed, ++out.refused;
    out.last_refused = CheckedPath{f.nodes, c, k};
    out.refused_paths.emplace_back(tier, out.last_refused);
    const double allowed = default_max_joint_step(points) * (points - 1) / std::max(c.length, 1e-9);
    if (c.step_break && rate > 0.9 * allowed) {
      rate = 0.9 * allowed;  // the path is too long for its joint rate: ask for gentler edges
      continue;
    }
    const int m = static_cast<int>(f.nodes.size());
    for (int e = c.broken_edge - (failed > kWidenAfter); e <= c.broken_edge + (failed > kWidenAfter); ++e)
      if (e >= 0 && e + 1 < m) banned.insert(edge_key(f.nodes[e], f.nodes[e + 1]));
  }
  return std::nullopt;
}

}  // namespace

Searched search_corridors(Query& q, const std::vector<int>& shared, const RoadmapOptions& options, int points) {
  Searched out;
  for (Tier tier : {Tier::safe_distance, Tier::touch_free}) {
    if (out.best || (q.no_obstacles() && tier == Tier::touch_free)) break;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int k : shared) {
      // Where the safe distance's first search closed nothing by an obstacle, the search
      // touching them runs exactly as it did and ends the same way (B not reached): counted, not run.
      const Found* safe = tier == Tier::touch_free ? out.unreached_at(k, Tier::safe_distance) : nullptr;
      if (safe && safe->closed_by_obstacles == 0) {
        ++out.rounds;
        out.expanded += safe->expanded;
        continue;
      }
      double cost = 0;
      std::optional<CheckedPath> found = rounds_on(q, k, tier, options, points, cost, out);
      if (found && cost < best_cost) {
        best_cost = cost;
        out.best = std::move(found);
      }
    }
  }
  return out;
}

const Found* Searched::unreached_at(int k, Tier tier) const {
  for (const Unreached& u : unreached)
    if (u.configuration == k && u.tier == tier) return &u.found;
  return nullptr;
}

Refusal refusal(const Check& check) {
  if (check.step_break) return Refusal::joint_step;
  return check.clearance < std::numeric_limits<double>::infinity() ? Refusal::near_box : Refusal::no_valid_branch;
}

}  // namespace bezga::roadmap
