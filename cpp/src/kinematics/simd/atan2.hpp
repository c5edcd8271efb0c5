#pragma once
// atan2 over xsimd lanes in 33 operations and two divisions, where xsimd 8's takes about 40 and
// four (its Cephes kernel forms both y / x and its reciprocal, and a rational function): the
// general-pose IK kernel calls it 20 times a pose, so it was a large share of the kernel's
// instructions (bench/RESULTS.md, "General-pose IK and FK"). It is written for a short dependency chain too (one
// division deep, the polynomial by Estrin's scheme): the kernel's time follows its chains' latency
// as much as its instruction count.
//
// The method: t = min(|x|, |y|) / max(|x|, |y|) in [0, 1]; above tan(pi/8) it is moved to
// u = (t - 1) / (t + 1) (formed from the arguments) with atan t = pi/4 + atan u, so |u| <= tan(pi/8); atan u = u + u z
// P(z), z = u^2, with P of degree 10 (below); then the octant and the sign are restored. Accuracy: within 3 ulps of
// std::atan2 on finite arguments, as xsimd's (tests/cpp/test_simd_atan2.cpp). Semantics as std::atan2 for finite
// arguments, signed zeros included, but (0, 0) gives NaN, as xsimd's does: callers that can meet it select their own
// value there.
//
// P: the Chebyshev interpolant of degree 10 of (atan(sqrt z) / sqrt z - 1) / z on
// [0, tan^2(pi/8)], computed for this file in 50-digit arithmetic (mpmath.chebyfit); its largest
// error there is 3.2e-17, 5e-18 on atan u, a tenth of an ulp. Highest degree first.
#include <cstddef>

#include <xsimd/xsimd.hpp>

#include "bezga/core/math.hpp"  // kPi
#include "masked.hpp"

namespace bezga::simd {
namespace {

template <class Arch>
struct Atan2 {
  using B = xsimd::batch<double, Arch>;
  using Mask = typename B::batch_bool_type;

  using M = Masked<Arch>;

  static B eval(const B& y, const B& x) {
    return upper(xsimd::abs(y), x) | (y & B(-0.));  // atan2 is odd in y (signed zeros too)
  }

  // atan2(y, x) for y >= 0 (or +0), in [0, pi]: three operations fewer.
  static B upper(const B& ay, const B& x) {
    constexpr double kTanPi8 = 0.41421356237309504880;  // sqrt(2) - 1
    constexpr double kPi2 = kPi / 2, kPi4 = kPi / 4;
    constexpr double kPi4Low = 3.061616997868383e-17;  // pi/4 - kPi4
    const B ax = xsimd::abs(x);
    const Mask steep = ay > ax;
    const B low = xsimd::min(ax, ay), high = xsimd::max(ax, ay);
    // t = low / high and its reduction (t - 1) / (t + 1) = (low - high) / (low + high) are two
    // independent divisions, and far is known before either: the chain is one division long.
    const Mask far = low > B(kTanPi8) * high;
    const B u = xsimd::select(far, (low - high) / (low + high), low / high);
    const B z = u * u;
    // P(z) by Estrin's scheme: 13 operations 5 deep where Horner's 10 are 10 deep, for the
    // kernel's dependency chains (the coefficients are P's, highest degree last here).
    const B z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
    const B p01 = xsimd::fma(B(0.1999999999999552), z, B(-0.3333333333333333));
    const B p23 = xsimd::fma(B(0.11111111015256361), z, B(-0.14285714284666542));
    const B p45 = xsimd::fma(B(0.07692183190826087), z, B(-0.09090904578123903));
    const B p67 = xsimd::fma(B(0.0585814891280221), z, B(-0.06664511447381948));
    const B p89 = xsimd::fma(B(0.03923165829558719), z, B(-0.0508544973794026));
    const B p03 = xsimd::fma(p23, z2, p01), p47 = xsimd::fma(p67, z2, p45);
    const B p8x = xsimd::fma(B(-0.01917688711906226), z2, p89);
    const B p = xsimd::fma(p8x, z8, xsimd::fma(p47, z4, p03));
    B r = xsimd::fma(u * z, p, u);               // atan u
    r = M::add_where(far, r, kPi4Low);           // atan t: the angle of (max, min) in [0, pi/4], pi/4
    r = M::add_where(far, r, kPi4);              // in two parts (the low one first) for a last bit
    r = M::reverse_where(steep, r, kPi2);        // of (|x|, |y|) in [0, pi/2]
    return M::reverse_where(x < B(0.), r, kPi);  // of (x, |y|) in [0, pi]
  }

  // For the accuracy test (detail::simd_atan2): the largest multiple of the lane count.
  static std::size_t run(const double* y, const double* x, std::size_t n, double* out) {
    const std::size_t whole = n - n % B::size;
    for (std::size_t i = 0; i < whole; i += B::size)
      eval(B::load_unaligned(y + i), B::load_unaligned(x + i)).store_unaligned(out + i);
    return whole;
  }
};

}  // namespace

}  // namespace bezga::simd
