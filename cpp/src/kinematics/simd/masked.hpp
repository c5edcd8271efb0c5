#pragma once
// Masked lane operations for the kernels (atan2.hpp, pose_kernel.hpp). On AVX-512 each is one
// instruction under a mask register; xsimd 8 has none (a select costs an operation more) and does
// & of two masks through a general register, so these take the intrinsics there and xsimd's
// select elsewhere.
#include <cstdint>
#include <cstring>

#include <xsimd/xsimd.hpp>

#include "transpose.hpp"  // kIsAvx512

namespace bezga::simd {
namespace {

template <class Arch>
struct Masked {
  using B = xsimd::batch<double, Arch>;
  using Mask = typename B::batch_bool_type;

  // a + c where mask, a elsewhere.
  static B add_where(const Mask& mask, const B& a, double c) {
    if constexpr (kIsAvx512<Arch>)
      return B(_mm512_mask_add_pd(a, mask, a, _mm512_set1_pd(c)));
    else
      return xsimd::select(mask, a + B(c), a);
  }
  // c - a where mask, a elsewhere.
  static B reverse_where(const Mask& mask, const B& a, double c) {
    if constexpr (kIsAvx512<Arch>)
      return B(_mm512_mask_sub_pd(a, mask, _mm512_set1_pd(c), a));
    else
      return xsimd::select(mask, B(c) - a, a);
  }
  // The bit pattern of a | bits where mask, a elsewhere (lanes holding bytes, not numbers).
  static B or_where(const Mask& mask, const B& a, std::uint64_t bits) {
    if constexpr (kIsAvx512<Arch>) {
      const __m512i v = _mm512_castpd_si512(a);
      return B(_mm512_castsi512_pd(_mm512_mask_or_epi64(v, mask, v, _mm512_set1_epi64(static_cast<long long>(bits)))));
    } else {
      double pattern;
      std::memcpy(&pattern, &bits, sizeof pattern);
      return a | xsimd::select(mask, B(pattern), B(0.));
    }
  }
  // mask & (lower <= q <= upper): two compares under the mask.
  static Mask in_range(const Mask& mask, const B& q, double lower, double upper) {
    if constexpr (kIsAvx512<Arch>) {
      const __mmask8 above = _mm512_mask_cmp_pd_mask(mask, q, _mm512_set1_pd(lower), _CMP_GE_OQ);
      return Mask(_mm512_mask_cmp_pd_mask(above, q, _mm512_set1_pd(upper), _CMP_LE_OQ));
    } else {
      return mask & (q >= B(lower)) & (q <= B(upper));
    }
  }
};

}  // namespace
}  // namespace bezga::simd
