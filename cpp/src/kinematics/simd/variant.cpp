// The CPU-variant choice of the batch kernels.
//
// Run-time override: the environment variable BEZGA_SIMD = scalar | sse2 | avx2 | avx512
// caps the variant (tests and benchmarks use it to compare them in one process). It can
// only lower the pick: a variant above what the CPU supports or the build compiled is never
// used, and other values are ignored. It is read on every call, which costs far less than
// a single pose of the scalar path.
#include "variant.hpp"

#include <cstdlib>
#include <cstring>

#include "bezga/kinematics/ik.hpp"
#include "kernel_table.hpp"

namespace bezga {
namespace simd {
namespace {

constexpr const char* kVariantNames[] = {"scalar", "sse2", "avx2", "avx512"};

// The best variant this build compiled that this CPU runs.
Variant best_available() {
#if defined(BEZGA_SIMD_DISPATCH)
  static const Variant best = [] {
    __builtin_cpu_init();
    // __builtin_cpu_supports also checks that the OS saves the wider registers (XCR0).
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("fma") &&
        __builtin_cpu_supports("bmi2"))
      return Variant::kAvx512;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2"))
      return Variant::kAvx2;
    return Variant::kSse2;  // the x86-64 baseline
  }();
  return best;
#elif defined(BEZGA_SIMD_NATIVE)
  // One kernel, built for the build machine; named after the widest registers it uses.
#if defined(__AVX512F__)
  return Variant::kAvx512;
#elif defined(__AVX2__)
  return Variant::kAvx2;
#else
  return Variant::kSse2;
#endif
#else
  return Variant::kScalar;
#endif
}

}  // namespace

const char* variant_name(Variant v) { return kVariantNames[static_cast<int>(v)]; }

Variant chosen_variant() {
  Variant v = best_available();
  if (const char* cap = std::getenv("BEZGA_SIMD")) {
    for (int i = 0; i <= static_cast<int>(Variant::kAvx512); ++i)
      if (std::strcmp(cap, kVariantNames[i]) == 0 && i < static_cast<int>(v)) v = static_cast<Variant>(i);
  }
#if defined(BEZGA_SIMD_NATIVE)
  if (v != best_available()) v = Variant::kScalar;  // the native build has one kernel only
#endif
  return v;
}

const KernelTable* kernels_for(Variant v) {
#if defined(BEZGA_SIMD_DISPATCH)
  switch (v) {
    case Variant::kAvx512:
      return &kernels_avx512();
    case Variant::kAvx2:
      return &kernels_avx2();
    case Variant::kSse2:
      return &kernels_sse2();
    case Variant::kScalar:
      break;
  }
  return nullptr;
#elif defined(BEZGA_SIMD_NATIVE)
  return v == Variant::kScalar ? nullptr : &kernels_native();
#else
  (void)v;
  return nullptr;
#endif
}

}  // namespace simd

const char* simd_variant() { return simd::variant_name(simd::chosen_variant()); }

}  // namespace bezga
