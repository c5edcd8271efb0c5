#include "bezga/analysis/route.hpp"

namespace bezga {
namespace {

int lowest_bit(std::uint8_t m) {
  int k = 0;
  while (!(m & (1u << k))) ++k;
  return k;
}

// Walks the greedy once; calls on_interval(configuration, first, last) for every interval
// and on_gap(first, last) for every gap run. See route.hpp for why this is optimal.
template <class OnInterval, class OnGap>
SwitchCount walk(const std::uint8_t* masks, std::size_t n, OnInterval&& on_interval, OnGap&& on_gap) {
  SwitchCount count;
  std::size_t i = 0;
  while (i < n) {
    if (masks[i] == 0) {  // a gap run: one switch however long
      const std::size_t first = i;
      while (i < n && masks[i] == 0) ++i;
      count.gaps += static_cast<int>(i - first);
      ++count.switches;
      on_gap(first, i - 1);
      continue;
    }
    // A gap-free stretch: intervals of surviving configurations.
    bool first_interval = true;
    while (i < n && masks[i] != 0) {
      const std::size_t first = i;
      std::uint8_t alive = masks[i];
      ++i;
      while (i < n && (alive & masks[i])) alive &= masks[i++];
      if (!first_interval) ++count.switches;
      first_interval = false;
      on_interval(lowest_bit(alive), first, i - 1);
    }
  }
  return count;
}

}  // namespace

SwitchCount count_switches(const std::uint8_t* masks, std::size_t n) noexcept {
  return walk(
      masks, n, [](int, std::size_t, std::size_t) {}, [](std::size_t, std::size_t) {});
}

Route fewest_switch_route(const std::uint8_t* masks, std::size_t n) {
  Route route;
  route.configuration.assign(n, -1);
  const SwitchCount count = walk(
      masks, n,
      [&](int k, std::size_t first, std::size_t last) {
        route.intervals.push_back({k, static_cast<int>(first), static_cast<int>(last)});
        for (std::size_t i = first; i <= last; ++i) route.configuration[i] = k;
      },
      [&](std::size_t, std::size_t) { ++route.gap_runs; });
  route.switches = count.switches;
  route.gaps = count.gaps;
  route.feasible = count.gaps == 0;
  return route;
}

Route fewest_switch_route(const std::vector<std::uint8_t>& masks) {
  return fewest_switch_route(masks.data(), masks.size());
}

}  // namespace bezga
