// Throughput of single AVX-512 instructions on this machine, in ns per instruction, over eight
// independent chains (so latency does not set the pace), and of the pairs that show which of them
// share an execution unit. bench/tools/instruction_mix.py weighs the IK kernel's instruction mix
// with these figures to tell how far the kernel is from the machine's limit (bench/RESULTS.md,
// "General-pose IK and FK"). Standalone, not part of the build:
//
//   g++ -O2 -march=native -o build/zmm_throughput bench/tools/zmm_throughput.cpp
//   taskset -c 0 build/zmm_throughput > build/zmm_throughput.txt
#include <immintrin.h>

#include <chrono>
#include <cstdio>

namespace {

constexpr int kIterations = 2'000'000;
alignas(64) double g_buffer[8 * 8];

// Best of 7 timings of f, in ns per instruction (f runs `ops` instructions an iteration).
template <class F>
double ns_per_instruction(F f, int ops) {
  double best = 1e30;
  for (int r = 0; r < 7; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = s < best ? s : best;
  }
  return best / (double(kIterations) * ops) * 1e9;
}

// Eight chains with distinct starting values, so the compiler cannot merge them; kept in
// registers and published at the end so none of the work is dropped.
#define CHAINS                                                                                                    \
  __m512d x0 = _mm512_set1_pd(1.1), x1 = _mm512_set1_pd(1.2), x2 = _mm512_set1_pd(1.3), x3 = _mm512_set1_pd(1.4), \
          x4 = _mm512_set1_pd(1.5), x5 = _mm512_set1_pd(1.6), x6 = _mm512_set1_pd(1.7), x7 = _mm512_set1_pd(1.8); \
  const __m512d b = _mm512_set1_pd(1.0000001), e = _mm512_set1_pd(1e-9);                                          \
  (void)b, (void)e
#define PUBLISH asm volatile("" ::"v"(x0), "v"(x1), "v"(x2), "v"(x3), "v"(x4), "v"(x5), "v"(x6), "v"(x7))
// S on each chain x, whose index is k.
#define ON_EACH(S)       \
  {                      \
    __m512d& x = x0;     \
    constexpr int k = 0; \
    (void)k;             \
    S                    \
  }                      \
  {                      \
    __m512d& x = x1;     \
    constexpr int k = 1; \
    (void)k;             \
    S                    \
  }                      \
  {                      \
    __m512d& x = x2;     \
    constexpr int k = 2; \
    (void)k;             \
    S                    \
  }                      \
  {                      \
    __m512d& x = x3;     \
    constexpr int k = 3; \
    (void)k;             \
    S                    \
  }                      \
  {                      \
    __m512d& x = x4;     \
    constexpr int k = 4; \
    (void)k;             \
    S                    \
  }                      \
  {                      \
    __m512d& x = x5;     \
    constexpr int k = 5; \
    (void)k;             \
    S                    \
  }                      \
  {                      \
    __m512d& x = x6;     \
    constexpr int k = 6; \
    (void)k;             \
    S                    \
  }                      \
  {                      \
    __m512d& x = x7;     \
    constexpr int k = 7; \
    (void)k;             \
    S                    \
  }
#define MEASURE(NAME, OPS, S)                               \
  std::printf("%-22s %.4f\n", NAME,                         \
              ns_per_instruction(                           \
                  [] {                                      \
                    CHAINS;                                 \
                    for (int i = 0; i < kIterations; ++i) { \
                      ON_EACH(S)                            \
                    }                                       \
                    PUBLISH;                                \
                  },                                        \
                  8 * (OPS)))

}  // namespace

int main() {
  std::printf("# instruction (or pair)  ns per instruction, best of 7, %d x 8 chains\n", kIterations);
  MEASURE("fma", 1, x = _mm512_fmadd_pd(x, b, e););
  MEASURE("mul", 1, x = _mm512_mul_pd(x, b););
  MEASURE("add", 1, x = _mm512_add_pd(x, e););
  MEASURE("fma+add", 2, x = _mm512_fmadd_pd(x, b, e); x = _mm512_add_pd(x, e););
  MEASURE("cmp+masked-fma", 2, const __mmask8 m = _mm512_cmp_pd_mask(x, e, _CMP_LE_OQ);
          x = _mm512_mask_fmadd_pd(x, m, b, e););
  MEASURE("shuffle", 1, x = _mm512_shuffle_f64x2(x, x, 0x4e););
  MEASURE("fma+shuffle", 2, x = _mm512_fmadd_pd(x, b, e); x = _mm512_shuffle_f64x2(x, x, 0x4e););
  MEASURE("add+shuffle", 2, x = _mm512_add_pd(x, e); x = _mm512_shuffle_f64x2(x, x, 0x4e););
  MEASURE("blend", 1, x = _mm512_mask_blend_pd(0x55, x, b););
  MEASURE("div", 1, x = _mm512_div_pd(b, x););
  MEASURE("sqrt", 1, x = _mm512_sqrt_pd(x););
  MEASURE("div+4fma", 5, x = _mm512_div_pd(b, x); x = _mm512_fmadd_pd(x, b, e); x = _mm512_fmadd_pd(x, b, e);
          x = _mm512_fmadd_pd(x, b, e); x = _mm512_fmadd_pd(x, b, e););
  // Stores and loads of whole 64-byte lines in L1, and broadcasts of one double.
  MEASURE("store", 1, _mm512_store_pd(g_buffer + 8 * k, x); asm volatile("" ::: "memory"););
  MEASURE("load", 1, x = _mm512_add_pd(x, _mm512_load_pd(g_buffer + 8 * k)); asm volatile("" ::: "memory"););
  MEASURE("broadcast+add", 2, x = _mm512_add_pd(x, _mm512_set1_pd(g_buffer[8 * k])); asm volatile("" ::: "memory"););
  return 0;
}
