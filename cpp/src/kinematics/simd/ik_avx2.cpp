// AVX2 + FMA (Haswell and later, Zen), four lanes.
// Compiled with its own flags (cpp/CMakeLists.txt); only called when the CPU has them.
#include "entries.hpp"

namespace bezga::simd {

BEZGA_SIMD_ENTRIES(avx2, xsimd::fma3<xsimd::avx2>)

}  // namespace bezga::simd
