// SSE2: the x86-64 baseline, two lanes.
// Compiled with its own flags (cpp/CMakeLists.txt); only called when the CPU has them.
#include "ik_kernel.hpp"

namespace bezga::simd {

std::size_t branch_validity_sse2(const ValiditySetup& setup, const double* positions, std::size_t n, std::uint8_t* valid) {
  return ValidityKernel<xsimd::sse2>::run(setup, positions, n, valid);
}

}  // namespace bezga::simd
