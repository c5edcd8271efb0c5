// AVX2 + FMA (Haswell and later, Zen), four lanes.
// Compiled with its own flags (cpp/CMakeLists.txt); only called when the CPU has them.
#include "entries.hpp"

namespace bezga::simd {

const KernelTable& kernels_avx2() {
  static constexpr KernelTable table = kernel_table<xsimd::fma3<xsimd::avx2>>();
  return table;
}

}  // namespace bezga::simd
