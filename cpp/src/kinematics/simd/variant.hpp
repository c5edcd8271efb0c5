#pragma once
// Which instruction set the batch kernels run on (variant.cpp).
namespace bezga::simd {

enum class Variant { kScalar, kSse2, kAvx2, kAvx512 };

// "scalar", "sse2", "avx2", "avx512".
const char* variant_name(Variant v);

// The best variant this build compiled that this CPU runs, capped by the environment variable
// BEZGA_SIMD (variant.cpp); read on every call.
Variant chosen_variant();

}  // namespace bezga::simd
