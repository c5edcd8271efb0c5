// The best instruction set of the build machine (BEZGA_SIMD=native, -march=native).
// Compiled with its own flags (cpp/CMakeLists.txt); only called when the CPU has them.
// GCC 12's AVX-512 intrinsics trip -Wmaybe-uninitialized on their own _mm512_undefined_pd()
// (GCC bug 105593, fixed in 13).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "angles_kernel.hpp"
#include "ik_kernel.hpp"

namespace bezga::simd {

std::size_t branch_validity_native(const ValiditySetup& setup, const double* positions, std::size_t n, std::uint8_t* valid) {
  return ValidityKernel<xsimd::default_arch>::run(setup, positions, n, valid);
}

std::size_t branch_angles_native(const ValiditySetup& setup, const double* positions, std::size_t n, double* q,
                               std::uint8_t* valid, std::uint8_t* singular) {
  return AnglesKernel<xsimd::default_arch>::run(setup, positions, n, q, valid, singular);
}

}  // namespace bezga::simd
