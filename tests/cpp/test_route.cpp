#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>
#include <string>
#include <vector>

#include "bezga/analysis/route.hpp"

namespace bezga {
namespace {

// A pattern string per configuration, one character per point ('1' = available), e.g.
// masks({"1111", "0011"}) -> C_0 on all four points, C_1 on the last two.
std::vector<std::uint8_t> masks(const std::vector<std::string>& rows) {
  std::vector<std::uint8_t> m(rows[0].size(), 0);
  for (std::size_t k = 0; k < rows.size(); ++k)
    for (std::size_t i = 0; i < rows[k].size(); ++i)
      if (rows[k][i] == '1') m[i] |= static_cast<std::uint8_t>(1u << k);
  return m;
}

void expect_consistent(const Route& r, const std::vector<std::uint8_t>& m) {
  const SwitchCount c = count_switches(m.data(), m.size());
  EXPECT_EQ(c.switches, r.switches);
  EXPECT_EQ(c.gaps, r.gaps);
  ASSERT_EQ(r.configuration.size(), m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (m[i] == 0) {
      EXPECT_EQ(r.configuration[i], -1);
    } else {
      ASSERT_GE(r.configuration[i], 0);
      EXPECT_TRUE(m[i] & (1u << r.configuration[i])) << "point " << i << " uses an unavailable configuration";
    }
  }
  for (const RouteInterval& iv : r.intervals)
    for (int i = iv.first; i <= iv.last; ++i) EXPECT_EQ(r.configuration[i], iv.configuration);
}

TEST(Route, OneConfigurationEverywhereHasNoSwitch) {
  const auto m = masks({"00000", "11111", "01110"});
  const Route r = fewest_switch_route(m);
  EXPECT_EQ(r.switches, 0);
  EXPECT_EQ(r.gaps, 0);
  EXPECT_TRUE(r.feasible);
  ASSERT_EQ(r.intervals.size(), 1u);
  EXPECT_EQ(r.intervals[0].configuration, 1);
  EXPECT_EQ(r.intervals[0].first, 0);
  EXPECT_EQ(r.intervals[0].last, 4);
  expect_consistent(r, m);
}

TEST(Route, OneSwitchAtTheLastMoment) {
  // C_0 on points 0..3, C_2 on 2..6: one switch, taken at point 4.
  const auto m = masks({"1111000", "0000000", "0011111"});
  const Route r = fewest_switch_route(m);
  EXPECT_EQ(r.switches, 1);
  EXPECT_TRUE(r.feasible);
  ASSERT_EQ(r.intervals.size(), 2u);
  EXPECT_EQ(r.intervals[0].configuration, 0);
  EXPECT_EQ(r.intervals[0].last, 3);
  EXPECT_EQ(r.intervals[1].configuration, 2);
  EXPECT_EQ(r.intervals[1].first, 4);
  EXPECT_EQ(r.intervals[1].last, 6);
  expect_consistent(r, m);
}

TEST(Route, LongestRunBeatsTheFirstAvailable) {
  // Taking C_0 first (it is available at point 0, like C_1) would cost two switches;
  // C_1 reaches furthest and the route needs one.
  const auto m = masks({"110000", "111100", "000111"});
  const Route r = fewest_switch_route(m);
  EXPECT_EQ(r.switches, 1);
  EXPECT_EQ(r.intervals[0].configuration, 1);
  expect_consistent(r, m);
}

TEST(Route, AGapRunCountsAsOneSwitch) {
  // The paper's Figure 4 shape: C_0 on 0..2, a gap on 3..4, C_0 on 5..6, a gap on 7, C_0 and C_2 after.
  const auto m = masks({"1110011011", "0000000000", "0000000011"});
  const Route r = fewest_switch_route(m);
  EXPECT_EQ(r.gaps, 3);
  EXPECT_EQ(r.gap_runs, 2);
  EXPECT_EQ(r.switches, 2);  // two gap runs, no configuration change
  EXPECT_FALSE(r.feasible);
  ASSERT_EQ(r.intervals.size(), 3u);
  expect_consistent(r, m);
}

TEST(Route, ResumingInAnotherConfigurationAfterAGapCostsNothingMore) {
  const auto m = masks({"1100000", "0000111"});
  const Route r = fewest_switch_route(m);
  EXPECT_EQ(r.switches, 1);  // the gap run; C_0 before it, C_1 after it, no extra switch
  EXPECT_EQ(r.gaps, 2);
  expect_consistent(r, m);
}

TEST(Route, AllEmptyIsOneGapRun) {
  const std::vector<std::uint8_t> m(8, 0);
  const Route r = fewest_switch_route(m);
  EXPECT_EQ(r.switches, 1);
  EXPECT_EQ(r.gaps, 8);
  EXPECT_FALSE(r.feasible);
  EXPECT_TRUE(r.intervals.empty());
  expect_consistent(r, m);
  // And an empty path has nothing to switch.
  EXPECT_EQ(count_switches(nullptr, 0).switches, 0);
}

TEST(Route, ConfigurationMaskFoldsWristBranches) {
  const std::uint8_t valid[8] = {0, 1, 0, 0, 1, 1, 0, 0};
  EXPECT_EQ(configuration_mask(valid), 0b0101);
  // Every one of the 256 patterns of 0/1 bytes against the definition (arm_configurations).
  for (int bits = 0; bits < 256; ++bits) {
    std::uint8_t v[8];
    std::array<bool, kBranches> b{};
    for (int k = 0; k < 8; ++k) b[k] = v[k] = (bits >> k) & 1;
    const auto c = arm_configurations(b);
    int expected = 0;
    for (int k = 0; k < 4; ++k) expected |= c[k] << k;
    ASSERT_EQ(configuration_mask(v), expected) << "bits " << bits;
    EXPECT_EQ(configuration_count(configuration_mask(v)), c[0] + c[1] + c[2] + c[3]);
  }
}

// Brute force over every assignment: the greedy is optimal (the proof is in route.hpp).
int brute_force_switches(const std::vector<std::uint8_t>& m) {
  // Dynamic programme: best[k] = fewest switches so far ending in configuration k.
  const int inf = 1 << 20;
  int best[4] = {inf, inf, inf, inf};
  bool in_gap = false, started = false;
  int extra = 0;
  for (std::uint8_t mask : m) {
    if (mask == 0) {
      if (!in_gap) ++extra;
      in_gap = true;
      continue;
    }
    int next[4];
    const int any = *std::min_element(best, best + 4);
    for (int k = 0; k < 4; ++k) {
      if (!(mask & (1u << k))) {
        next[k] = inf;
        continue;
      }
      if (!started || in_gap)
        next[k] = started ? any : 0;  // free choice after a gap or at the start
      else
        next[k] = std::min(best[k], any + 1);
    }
    std::copy(next, next + 4, best);
    started = true;
    in_gap = false;
  }
  const int body = started ? *std::min_element(best, best + 4) : 0;
  return body + extra;
}

TEST(Route, GreedyMatchesAnExhaustiveDynamicProgramme) {
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 40);
    const int density = static_cast<int>(rng() % 16);  // how often a configuration is available
    std::vector<std::uint8_t> m(n);
    for (auto& v : m) {
      v = 0;
      for (int k = 0; k < 4; ++k)
        if (static_cast<int>(rng() % 16) < density) v |= static_cast<std::uint8_t>(1u << k);
    }
    const Route r = fewest_switch_route(m);
    ASSERT_EQ(r.switches, brute_force_switches(m)) << "trial " << trial;
    expect_consistent(r, m);
  }
}

}  // namespace
}  // namespace bezga
