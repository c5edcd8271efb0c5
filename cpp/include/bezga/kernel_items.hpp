#pragma once
// A hook for tests (defined in simd/dispatch.cpp): which path did a batch take?
#include <cstdint>

namespace bezga::detail {

// How many poses (solve_ik_batch, both forms) and joint vectors (fk_batch) the SIMD kernels
// have done in this process so far, all threads together; the others went through solve_ik /
// Robot::frames. A test reads it before and after a batch to see, without timing anything,
// that a robot (e.g. one with frames or reversed joints) ran on the kernels. One relaxed
// atomic addition per block of items.
std::uint64_t kernel_items();

}  // namespace bezga::detail
