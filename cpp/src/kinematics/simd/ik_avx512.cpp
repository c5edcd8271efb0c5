// AVX-512 F/CD/DQ/BW/VL (Skylake-SP and later, Zen 4), eight lanes.
// Compiled with its own flags (cpp/CMakeLists.txt); only called when the CPU has them.
// GCC 12's AVX-512 intrinsics trip -W(maybe-)uninitialized on their own _mm512_undefined_pd()
// (GCC bug 105593, fixed in 13).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include "entries.hpp"

namespace bezga::simd {

const KernelTable& kernels_avx512() {
  static constexpr KernelTable table = kernel_table<xsimd::avx512bw>();
  return table;
}

}  // namespace bezga::simd
