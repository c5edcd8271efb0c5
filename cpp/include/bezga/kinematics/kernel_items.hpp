#pragma once
// Hooks for tests (defined in simd/kernel_items.cpp): which path did a batch take, and the
// kernels' own atan2.
#include <cstddef>
#include <cstdint>

namespace bezga::detail {

// How many poses (solve_ik_batch, both forms) and joint vectors (fk_batch) the SIMD kernels
// have done in this process so far, all threads together; the others went through solve_ik /
// Robot::frames. A test reads it before and after a batch to see, without timing anything,
// that a robot (e.g. one with frames or reversed joints) ran on the kernels. One relaxed
// atomic addition per block of items.
std::uint64_t kernel_items();

// out[i] = the SIMD kernels' atan2(y[i], x[i]) (simd/atan2.hpp) on the chosen variant (BEZGA_SIMD
// caps it, as for the kernels); std::atan2 on a scalar build and for the tail.
void simd_atan2(const double* y, const double* x, std::size_t n, double* out);

}  // namespace bezga::detail
