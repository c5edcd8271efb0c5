// A plan that cannot fit is refused before it allocates (issue 15): InvalidArgument with the
// estimate and the memory available, never std::bad_alloc part way through.
#include <gtest/gtest.h>

#include <string>

#include "bezga/core/error.hpp"
#include "bezga/planning/plan_size.hpp"
#include "bezga/planning/planner.hpp"

namespace bezga {
namespace {

TEST(PlanMemory, EstimateGrowsWithPopulationPointsAndThreads) {
  const auto base = plan_memory_bytes(100, 3, 1000, 1);
  EXPECT_GT(base, 100u * 6 * 8 * 2);  // at least two generations of genes
  EXPECT_GT(plan_memory_bytes(1000, 3, 1000, 1), base);
  EXPECT_GT(plan_memory_bytes(100, 3, 10000, 1), base);
  EXPECT_GT(plan_memory_bytes(100, 3, 1000, 4), base);
  EXPECT_GT(plan_memory_bytes(1'000'000'000, 3, 1000, 1), 40'000'000'000u);  // 1e9 x 6 genes x 8 B x 2, and more
}

TEST(PlanMemory, AvailableMemoryIsKnownOnLinux) {
#ifdef __linux__
  EXPECT_GT(available_memory_bytes(), 0u);
#endif
}

TEST(PlanMemory, PlannerRefusesAPopulationBeyondMemoryWithTheEstimate) {
  if (available_memory_bytes() == 0) GTEST_SKIP() << "available memory unknown";
  GAConfig config;
  config.population = 2'000'000'000;
  config.generations = 1;
  config.threads = 1;
  Scenario scenario;
  scenario.points = 50;
  const Planner planner(Robot::preset("paper-limited"), scenario, config);
  try {
    planner.plan(10);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("ga.population 2000000000"), std::string::npos) << what;
    EXPECT_NE(what.find("GB of memory available"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace bezga
