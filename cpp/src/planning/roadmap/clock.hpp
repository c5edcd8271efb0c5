#pragma once
// Private to the roadmap: the wall-clock times it reports (RoadmapResult, RoadmapGrid).
#include <chrono>

namespace bezga::roadmap {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace bezga::roadmap
