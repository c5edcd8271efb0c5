#pragma once
// What a plan needs in memory, checked before anything is allocated: a population of
// 1e9 or ten million points on a small machine is refused with the estimate and the memory
// available (InvalidArgument), instead of std::bad_alloc part way through.
#include <cstdint>

#include "bezga/planning/ga.hpp"
#include "bezga/planning/scenario.hpp"

namespace bezga {

// Bytes a plan of this order needs at its peak (populations, per-thread workspaces, the result),
// a lower estimate: the check refuses only what cannot fit.
std::uint64_t plan_memory_bytes(int population, int order, int points, int threads);

// MemAvailable of /proc/meminfo (Linux), else the free physical pages; 0 when neither is known.
std::uint64_t available_memory_bytes();

// Throws InvalidArgument when plan_memory_bytes is above the available memory:
// "ga.population 1000000000 x scenario.points 1000 at order 3 needs about 24 GB, more than the 3.1 GB available".
void check_plan_memory(const GAConfig& config, const Scenario& scenario, int order, int threads);

}  // namespace bezga
