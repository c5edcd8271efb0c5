// SSE2: the x86-64 baseline, two lanes.
// Compiled with its own flags (cpp/CMakeLists.txt); only called when the CPU has them.
#include "entries.hpp"

namespace bezga::simd {

BEZGA_SIMD_ENTRIES(sse2, xsimd::sse2)

}  // namespace bezga::simd
