#pragma once
// Square transposes of lanes x lanes doubles in registers, for moving between the kernels'
// structure of arrays (one batch per value, a lane per pose) and the callers' arrays of
// structures (the values of one pose in a row). In registers a transpose is lanes * log2(lanes)
// shuffles; through memory it is lanes^2 scalar loads and stores, a large part of the general-pose
// IK kernel's time (bench/RESULTS.md, "General-pose IK and FK").
//
// AVX-512 and AVX2 use their own intrinsics (xsimd 8's zip_lo/zip_hi interleave within 128-bit
// lanes on these instruction sets, so they are not a transpose step); any other architecture goes
// through memory. Each instantiation lives in the translation unit compiled for its instruction set.
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include <immintrin.h>
#include <xsimd/xsimd.hpp>

namespace bezga::simd {
namespace {

template <class Arch>
constexpr bool kIsAvx512 = std::is_base_of_v<xsimd::avx512f, Arch>&& xsimd::batch<double, Arch>::size == 8;
template <class Arch>
constexpr bool kIsAvx2 = std::is_base_of_v<xsimd::avx2, Arch>&& xsimd::batch<double, Arch>::size == 4;

// rows[k] lane l  ->  rows[l] lane k.
// Always inlined: out of line (GCC's budget did that in some of store_rows_shifted's eight
// instantiations) the rows travel through memory.
template <class Arch>
[[gnu::always_inline]] inline void transpose(xsimd::batch<double, Arch> (&rows)[xsimd::batch<double, Arch>::size]) {
  using B = xsimd::batch<double, Arch>;
  constexpr std::size_t kLanes = B::size;
  if constexpr (kIsAvx512<Arch>) {
    // Pairs within 128-bit chunks, then chunks gathered in two rounds of shuffle_f64x2.
    __m512d t[8], s[8];
    for (int k = 0; k < 4; ++k) {
      t[2 * k] = _mm512_unpacklo_pd(rows[2 * k], rows[2 * k + 1]);
      t[2 * k + 1] = _mm512_unpackhi_pd(rows[2 * k], rows[2 * k + 1]);
    }
    for (int h = 0; h < 2; ++h)      // even (h = 0) and odd (h = 1) columns
      for (int g = 0; g < 2; ++g) {  // rows 0-3 (g = 0) and 4-7
        const __m512d a = t[4 * g + h], b = t[4 * g + 2 + h];
        s[4 * h + 2 * g] = _mm512_shuffle_f64x2(a, b, 0x88);      // chunks 0, 2 of a and of b
        s[4 * h + 2 * g + 1] = _mm512_shuffle_f64x2(a, b, 0xDD);  // chunks 1, 3
      }
    for (int h = 0; h < 2; ++h)
      for (int m = 0; m < 2; ++m) {  // chunk m gives column 2 m + h, chunk m + 2 column 2 m + 4 + h
        const __m512d a = s[4 * h + m], b = s[4 * h + 2 + m];
        rows[2 * m + h] = B(_mm512_shuffle_f64x2(a, b, 0x88));
        rows[2 * m + 4 + h] = B(_mm512_shuffle_f64x2(a, b, 0xDD));
      }
  } else if constexpr (kIsAvx2<Arch>) {
    const __m256d t0 = _mm256_unpacklo_pd(rows[0], rows[1]), t1 = _mm256_unpackhi_pd(rows[0], rows[1]);
    const __m256d t2 = _mm256_unpacklo_pd(rows[2], rows[3]), t3 = _mm256_unpackhi_pd(rows[2], rows[3]);
    rows[0] = B(_mm256_permute2f128_pd(t0, t2, 0x20));
    rows[1] = B(_mm256_permute2f128_pd(t1, t3, 0x20));
    rows[2] = B(_mm256_permute2f128_pd(t0, t2, 0x31));
    rows[3] = B(_mm256_permute2f128_pd(t1, t3, 0x31));
  } else if constexpr (kLanes > 1) {
    alignas(64) double m[kLanes][kLanes];
    for (std::size_t k = 0; k < kLanes; ++k) rows[k].store_aligned(m[k]);
    for (std::size_t l = 0; l < kLanes; ++l) {
      alignas(64) double column[kLanes];
      for (std::size_t k = 0; k < kLanes; ++k) column[k] = m[k][l];
      rows[l] = B::load_aligned(column);
    }
  }
}

// values[0 .. count) (count a multiple of the lane count), one batch per value, to lane l's row
// out + l * stride (count doubles each, unaligned).
template <class Arch>
inline void store_rows(const xsimd::batch<double, Arch>* values, std::size_t count, double* out, std::size_t stride) {
  using B = xsimd::batch<double, Arch>;
  constexpr std::size_t kLanes = B::size;
  static_assert(kLanes == 1 || kLanes == 2 || kLanes == 4 || kLanes == 8, "a power-of-two lane count");
  for (std::size_t g = 0; g < count; g += kLanes) {
    B block[kLanes];
    for (std::size_t k = 0; k < kLanes; ++k) block[k] = values[g + k];
    transpose<Arch>(block);
    for (std::size_t l = 0; l < kLanes; ++l) block[l].store_unaligned(out + l * stride + g);
  }
}

// store_rows for rows that follow each other (stride == count, a multiple of the lane count), by
// whole 64-byte lines. An output array rarely starts on a line (malloc and NumPy give 16 bytes),
// and then every unaligned 64-byte store splits across two lines, a measurable part of the
// general-pose kernel's time on AVX-512 (bench/RESULTS.md, "General-pose IK and FK"). So on AVX-512 the transposed rows
// are shifted in registers (valignq) and written line by line, the partial first and last lines by
// masked stores. stream: whole lines go out by non-temporal stores (no read of a line before it is
// written; for outputs far larger than the caches); the caller fences (stream_fence) before the
// values are read elsewhere. Where it does not pay (rows_by_lines_pays) it is store_rows.
template <class Arch>
inline bool rows_by_lines_pays(const double* out, bool stream) {
  const std::uintptr_t address = reinterpret_cast<std::uintptr_t>(out);
  if constexpr (kIsAvx512<Arch>) return address % 8 == 0 && (stream || address % 64 != 0);
  if constexpr (kIsAvx2<Arch>) return stream && address % 32 == 0;  // 32-byte stores split at most 1 in 2
  return false;
}

#if defined(__AVX512F__)
// Output lines m = G l + g of the rows (G = kCount / 8 groups of 8 values a row, l the row): line m
// holds the tail of value block m - 1 and the head of block m, so block G - 1 of every row is
// transposed first and kept for the lines that start the next row.
template <int kShift, std::size_t kCount, class Arch>
[[gnu::flatten]] inline void store_rows_shifted(const xsimd::batch<double, Arch>* values, double* out, bool stream) {
  using B = xsimd::batch<double, Arch>;
  constexpr std::size_t kGroups = kCount / 8;
  double* const line = out - kShift;  // on a line
  const auto put = [&](std::size_t m, __m512d v) {
    if (stream)
      _mm512_stream_pd(line + 8 * m, v);
    else
      _mm512_store_pd(line + 8 * m, v);
  };
  // Lanes kShift.. of the result come from `head`, lanes ..kShift - 1 from the tail of `tail`.
  const auto join = [](__m512d head, __m512d tail) {
    if constexpr (kShift == 0) return head;
    return _mm512_castsi512_pd(
        _mm512_alignr_epi64(_mm512_castpd_si512(head), _mm512_castpd_si512(tail), (8 - kShift) % 8));
  };
  const auto group = [&](std::size_t g, B(&block)[8]) {
    for (std::size_t k = 0; k < 8; ++k) block[k] = values[8 * g + k];
    transpose<Arch>(block);
  };
  B last[8], prev[8], cur[8];
  group(kGroups - 1, last);
  if constexpr (kGroups == 1) {
    for (std::size_t l = 0; l < 8; ++l) prev[l] = last[l];
  } else {
    group(0, prev);
  }
  // Line 0, and the first line of every later row.
  if constexpr (kShift == 0)
    put(0, prev[0]);
  else
    _mm512_mask_storeu_pd(line, static_cast<__mmask8>(0xFFu << kShift), join(prev[0], prev[0]));
  for (std::size_t l = 1; l < 8; ++l) put(kGroups * l, join(prev[l], last[l - 1]));
  for (std::size_t g = 1; g + 1 < kGroups; ++g) {
    group(g, cur);
    for (std::size_t l = 0; l < 8; ++l) put(kGroups * l + g, join(cur[l], prev[l]));
    for (std::size_t l = 0; l < 8; ++l) prev[l] = cur[l];
  }
  if constexpr (kGroups > 1)
    for (std::size_t l = 0; l < 8; ++l) put(kGroups * l + kGroups - 1, join(last[l], prev[l]));
  if constexpr (kShift != 0)  // the tail of the last row's last block
    _mm512_mask_storeu_pd(line + 8 * kCount, static_cast<__mmask8>((1u << kShift) - 1), join(last[7], last[7]));
}
#endif

template <std::size_t kCount, class Arch>
inline void store_rows_by_lines(const xsimd::batch<double, Arch>* values, double* out, [[maybe_unused]] bool stream) {
  static_assert(kCount % 8 == 0, "whole groups of eight values");
  if constexpr (kIsAvx512<Arch>) {
#if defined(__AVX512F__)
    switch ((reinterpret_cast<std::uintptr_t>(out) / 8) % 8) {
      case 0:
        return store_rows_shifted<0, kCount>(values, out, stream);
      case 1:
        return store_rows_shifted<1, kCount>(values, out, stream);
      case 2:
        return store_rows_shifted<2, kCount>(values, out, stream);
      case 3:
        return store_rows_shifted<3, kCount>(values, out, stream);
      case 4:
        return store_rows_shifted<4, kCount>(values, out, stream);
      case 5:
        return store_rows_shifted<5, kCount>(values, out, stream);
      case 6:
        return store_rows_shifted<6, kCount>(values, out, stream);
      default:
        return store_rows_shifted<7, kCount>(values, out, stream);
    }
#endif
  } else if constexpr (kIsAvx2<Arch>) {  // on a 32-byte boundary, streamed (rows_by_lines_pays)
    for (std::size_t g = 0; g < kCount; g += 4) {
      xsimd::batch<double, Arch> block[4];
      for (std::size_t k = 0; k < 4; ++k) block[k] = values[g + k];
      transpose<Arch>(block);
      for (std::size_t l = 0; l < 4; ++l) _mm256_stream_pd(out + l * kCount + g, block[l]);
    }
    return;
  }
  store_rows<Arch>(values, kCount, out, kCount);
}

// After non-temporal stores: they are weakly ordered, so fence before another thread (or the
// caller's next load through another path) may read them.
inline void stream_fence() { _mm_sfence(); }

// The inverse: lane l's row in + l * stride (count doubles) to one batch per value.
template <class Arch>
inline void load_rows(const double* in, std::size_t stride, std::size_t count, xsimd::batch<double, Arch>* values) {
  using B = xsimd::batch<double, Arch>;
  constexpr std::size_t kLanes = B::size;
  for (std::size_t g = 0; g < count; g += kLanes) {
    B block[kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) block[l] = B::load_unaligned(in + l * stride + g);
    transpose<Arch>(block);
    for (std::size_t k = 0; k < kLanes; ++k) values[g + k] = block[k];
  }
}

}  // namespace
}  // namespace bezga::simd
