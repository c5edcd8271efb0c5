// AVX2 + FMA (Haswell and later, Zen), four lanes.
// Compiled with its own flags (cpp/CMakeLists.txt); only called when the CPU has them.
#include "angles_kernel.hpp"
#include "ik_kernel.hpp"

namespace bezga::simd {

std::size_t branch_validity_avx2(const ValiditySetup& setup, const double* positions, std::size_t n, std::uint8_t* valid) {
  return ValidityKernel<xsimd::fma3<xsimd::avx2>>::run(setup, positions, n, valid);
}

std::size_t branch_angles_avx2(const ValiditySetup& setup, const double* positions, std::size_t n, double* q,
                               std::uint8_t* valid, std::uint8_t* singular) {
  return AnglesKernel<xsimd::fma3<xsimd::avx2>>::run(setup, positions, n, q, valid, singular);
}

}  // namespace bezga::simd
