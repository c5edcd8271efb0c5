#include "bezga/planning/plan_size.hpp"

#include <unistd.h>

#include <fstream>
#include <string>

#include "bezga/core/error.hpp"
#include "detail/number_format.hpp"

namespace bezga {
namespace {

std::string gigabytes(std::uint64_t bytes) { return detail::significant(static_cast<double>(bytes) / 1e9, 3) + " GB"; }

}  // namespace

std::uint64_t plan_memory_bytes(int population, int order, int points, int threads) {
  const std::uint64_t pop = population > 0 ? static_cast<std::uint64_t>(population) : 0;
  const std::uint64_t n = points > 0 ? static_cast<std::uint64_t>(points) : 0;
  const std::uint64_t t = threads > 0 ? static_cast<std::uint64_t>(threads) : 1;
  const std::uint64_t genes = order > 1 ? static_cast<std::uint64_t>(order - 1) * 3 : 0;
  // Two generations of genes, fitness and flags, plus the selection's index vector.
  const std::uint64_t ga = pop * (2 * (genes * 8 + 8 + 1) + 4);
  // Each thread's workspace: path (3 doubles), 8 branch flags, a mask and a flag per point, and
  // the sampler's Bernstein weights ((order + 1) doubles per point).
  const std::uint64_t workspaces = t * n * (24 + 8 + 1 + 1) + n * (static_cast<std::uint64_t>(order) + 1) * 8;
  // The analysed result: path, availability (4 + 8), route configuration, joint angles, near flags.
  const std::uint64_t result = n * (24 + 4 + 8 + 4 + 48 + 1);
  return ga + workspaces + result;
}

std::uint64_t available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::uint64_t value = 0;
  std::string unit;
  while (meminfo >> key >> value >> unit)
    if (key == "MemAvailable:") return value * 1024;
#if defined(_SC_AVPHYS_PAGES) && defined(_SC_PAGESIZE)
  const long pages = sysconf(_SC_AVPHYS_PAGES), size = sysconf(_SC_PAGESIZE);
  if (pages > 0 && size > 0) return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(size);
#endif
  return 0;
}

void check_plan_memory(const GAConfig& config, const Scenario& scenario, int order, int threads) {
  const std::uint64_t need = plan_memory_bytes(config.population, order, scenario.points, threads);
  const std::uint64_t have = available_memory_bytes();
  if (have != 0 && need > have)
    throw_invalid("ga.population ", config.population, " x scenario.points ", scenario.points, " at order ", order,
                  " on ", threads, " threads needs about ", gigabytes(need), ", more than the ", gigabytes(have),
                  " of memory available");
}

}  // namespace bezga
