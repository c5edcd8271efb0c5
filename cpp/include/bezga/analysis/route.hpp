#pragma once
// The fewest-switch route through the arm configurations available along a path
// (the paper's "number of switched points on the shortest path", docs/paper.md reading 5).
//
// Input: one 4-bit mask per path point, bit k set when arm configuration C_k
// (kArmConfigurationNames[k]) is available there. The route assigns one configuration to every
// point that has one, and changes it as rarely as possible.
//
// Switch count (the fitness divides by switches + 2):
//  * each change of configuration between neighbouring points of the route is one switch;
//  * each maximal run of consecutive points with no configuration at all (a gap run) counts
//    as one switch, however long it is, and the route resumes after it in whatever
//    configuration is best, at no extra cost. So an all-empty path has 1 switch.
//    (A gap is not executable; counting it keeps the GA's gradient towards fewer gaps while
//    `feasible` reports it honestly.)
//
// Algorithm (greedy, O(n)): inside a gap-free stretch, keep S = the configurations available
// at every point since the current interval began; at the next point j, S &= mask[j]; when S
// becomes empty, the interval ends at j - 1 and a new one starts at j with S = mask[j]. The
// interval's configuration is the lowest k in its final S. This is the "longest run first"
// rule: at each interval start it picks the configuration whose run reaches furthest.
//
// Optimality. Take one gap-free stretch [s, e] and any valid route through it with intervals
// I_1..I_r ending at o_1 < ... < o_r = e; the greedy's intervals end at g_1 < ... < g_q = e.
// Claim: g_k >= o_k for every k <= min(q, r). k = 1: route interval I_1 uses one configuration
// c on [s, o_1], so c survives in S up to o_1 and the greedy's first interval cannot end before
// o_1. Step: suppose g_k >= o_k. If g_k >= o_{k+1} then g_{k+1} > g_k >= o_{k+1}. Otherwise
// I_{k+1} = [o_k + 1, o_{k+1}] contains g_k + 1, where the greedy starts interval k + 1; the
// configuration of I_{k+1} is available on all of [g_k + 1, o_{k+1}], so it survives in the
// greedy's S up to o_{k+1}: g_{k+1} >= o_{k+1}. Hence when the route reaches e after r
// intervals, the greedy has too (q <= r): no route has fewer switches. Gap runs are forced
// and cost the same on every route, so the total is minimal as well.
//
// Where two configurations overlap at a switch, the greedy switches at the last moment (any
// point of the overlap would give the same count).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "bezga/kinematics/ik.hpp"

namespace bezga {

// One stretch of the route: configuration k on points first..last (0-based, inclusive).
struct RouteInterval {
  int configuration = 0;
  int first = 0;
  int last = 0;
};

struct Route {
  int switches = 0;      // configuration changes + gap runs (without the +2 of the fitness)
  int gaps = 0;          // points with no configuration
  int gap_runs = 0;      // maximal runs of such points (each counted as one switch)
  bool feasible = true;  // no gap
  std::vector<RouteInterval> intervals;
  std::vector<int> configuration;  // per point: the chosen k, or -1 in a gap
};

struct SwitchCount {
  int switches = 0;
  int gaps = 0;
};

// Fold one point's 8 branch validities (0/1) into the 4-bit configuration mask
// (C_k = branches 2k, 2k+1, as arm_configurations()).
inline std::uint8_t configuration_mask(const std::uint8_t* valid8) noexcept {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  // The 8 bytes as one word (byte b at bits 8b): OR each wrist pair into the even bytes, then
  // gather bit 0 of bytes 0, 2, 4, 6. Branch-free; any non-zero byte counts as valid.
  std::uint64_t v;
  std::memcpy(&v, valid8, sizeof v);
  v = (v | (v >> 8)) & 0x00FF00FF00FF00FFull;
  v = (v + 0x00FF00FF00FF00FFull) >> 8 & 0x0001000100010001ull;  // each pair: 1 if non-zero
  return static_cast<std::uint8_t>((v & 1u) | (v >> 15 & 2u) | (v >> 30 & 4u) | (v >> 45 & 8u));
#else
  std::uint8_t m = 0;
  for (int k = 0; k < kArmConfigurations; ++k)
    if (valid8[2 * k] | valid8[2 * k + 1]) m |= static_cast<std::uint8_t>(1u << k);
  return m;
#endif
}

// How many configurations a mask holds (0..4).
inline int configuration_count(std::uint8_t mask) noexcept {
  return (mask & 1u) + ((mask >> 1) & 1u) + ((mask >> 2) & 1u) + ((mask >> 3) & 1u);
}

// The planner's hot-loop form: only the counts, no allocation.
SwitchCount count_switches(const std::uint8_t* masks, std::size_t n) noexcept;

// The full route.
Route fewest_switch_route(const std::uint8_t* masks, std::size_t n);
Route fewest_switch_route(const std::vector<std::uint8_t>& masks);

}  // namespace bezga
