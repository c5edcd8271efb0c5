#pragma once
// The SIMD kernel behind fk_batch() (kinematics/fk.hpp, fk_batch.cpp): forward kinematics of many joint vectors,
// one sincos per joint and the six D-H products unrolled on 3x4 affine blocks (the last row
// is 0 0 0 1 throughout). The products sum in the order of Robot::frames' Eigen products
// (terms that are exact zeros there are left out), so the poses agree with Robot::fk to an
// ulp or two (xsimd's sincos is not std's).
#include <cstddef>
#include <limits>

#include <xsimd/xsimd.hpp>

#include "kernel_inputs.hpp"
#include "transpose.hpp"

namespace bezga::simd {

namespace {

template <class Arch>
struct FkKernel {
  using B = xsimd::batch<double, Arch>;
  static constexpr std::size_t kLanes = B::size;

  // T (3 x 4, rows) <- T * A(theta) for A = Rz(theta) Tz(d) Tx(a) Rx(alpha).
  static void times_dh(B (&t)[3][4], const B& ct, const B& st, double d, double a, double ca, double sa) {
    const B m01 = -(st * B(ca)), m11 = ct * B(ca), m02 = st * B(sa), m12 = -(ct * B(sa));
    const B m03 = B(a) * ct, m13 = B(a) * st;
    for (int r = 0; r < 3; ++r) {
      const B t0 = t[r][0], t1 = t[r][1], t2 = t[r][2], t3 = t[r][3];
      t[r][0] = t0 * ct + t1 * st;
      t[r][1] = (t0 * m01 + t1 * m11) + t2 * B(sa);
      t[r][2] = (t0 * m02 + t1 * m12) + t2 * B(ca);
      t[r][3] = ((t0 * m03 + t1 * m13) + t2 * B(d)) + t3;
    }
  }

  // Each lane's 4x4 pose (rows of t, then 0 0 0 1) to out + stride * lane: in-register transposes.
  static void write(const B (&t)[3][4], double* out, std::size_t stride) {
    const B entries[16] = {t[0][0], t[0][1], t[0][2], t[0][3], t[1][0], t[1][1], t[1][2], t[1][3],
                           t[2][0], t[2][1], t[2][2], t[2][3], B(0.),   B(0.),   B(0.),   B(1.)};
    store_rows<Arch>(entries, 16, out, stride);
  }

  static std::size_t run(const FkSetup& s, const double* q, std::size_t n, double* poses, double* frames) {
    const std::size_t whole = n - n % kLanes;
    alignas(64) double in[6][kLanes];
    const B finite_max(std::numeric_limits<double>::max());
    for (std::size_t i = 0; i < whole; i += kLanes) {
      for (std::size_t l = 0; l < kLanes; ++l)
        for (int j = 0; j < 6; ++j) in[j][l] = q[6 * (i + l) + j];
      B theta[6];
      auto finite = B(0.) == B(0.);
      for (int j = 0; j < 6; ++j) {
        const B v = B::load_aligned(in[j]);
        finite = finite & (xsimd::abs(v) <= finite_max);
        theta[j] = v * B(s.sign[j]) + B(s.offset[j]);
      }
      if (!xsimd::all(finite)) return i;
      B t[3][4];
      const B zero(0.), one(1.);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) t[r][c] = r == c ? one : zero;
      if (frames) write(t, frames + 7 * 16 * i, 7 * 16);
      for (int j = 0; j < 6; ++j) {
        const auto sc = xsimd::sincos(theta[j]);
        if (j == 0) {  // the identity times A_1 is A_1
          const B ct = sc.second, st = sc.first;
          const double ca = s.cos_alpha[0], sa = s.sin_alpha[0];
          t[0][0] = ct, t[0][1] = -(st * B(ca)), t[0][2] = st * B(sa), t[0][3] = B(s.a[0]) * ct;
          t[1][0] = st, t[1][1] = ct * B(ca), t[1][2] = -(ct * B(sa)), t[1][3] = B(s.a[0]) * st;
          t[2][0] = zero, t[2][1] = B(sa), t[2][2] = B(ca), t[2][3] = B(s.d[0]);
        } else {
          times_dh(t, sc.second, sc.first, s.d[j], s.a[j], s.cos_alpha[j], s.sin_alpha[j]);
        }
        if (frames) write(t, frames + 7 * 16 * i + 16 * (j + 1), 7 * 16);
      }
      if (poses) write(t, poses + 16 * i, 16);
    }
    return whole;
  }
};

}  // namespace
}  // namespace bezga::simd
