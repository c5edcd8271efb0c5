// SSE2: the x86-64 baseline, two lanes.
// Compiled with its own flags (cpp/CMakeLists.txt); only called when the CPU has them.
#include "entries.hpp"

namespace bezga::simd {

const KernelTable& kernels_sse2() {
  static constexpr KernelTable table = kernel_table<xsimd::sse2>();
  return table;
}

}  // namespace bezga::simd
