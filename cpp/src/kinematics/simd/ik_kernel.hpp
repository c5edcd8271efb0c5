#pragma once
// The SIMD kernel behind branch_validity(): one tool rotation, many tool positions, the
// 8-branch validity of each. It is the closed form of solve_ik() (ik.cpp) written once over
// xsimd lanes, structure-of-arrays, with select() where the scalar code branches. Each
// ik_<arch>.cpp instantiates it for one instruction set (entries.hpp); variant.cpp picks one at
// run time and setup.cpp builds the ValiditySetup (everything that depends only on the robot
// and the rotation).
//
// Agreement with solve_ik: the same formulas in the same order (but cos/sin theta1 by the
// angle-sum rule, M expanded so that only theta1 and theta2 + theta3 vary, and theta6 from row
// 2 of M where solve_ik fits it to the whole of M: for the orthonormal rotations from rpy the
// two differ by rounding / sin theta5, under 1e-10 rad unless sin theta5 < 1e-6), so decisions
// differ only where rounding (xsimd's atan2/asin/sincos are not std's) moves an angle across
// a limit edge, or a point across a reach or singularity threshold, by a few ulps.
// Cost (callgrind and timings, bench/RESULTS.md, "IK throughput"): the xsimd atan2 calls
// dominate (11 per point for paper-limited), then sqrt and division; cos and sin of theta1 come
// by the angle-sum rule because that beat a sincos pair.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include <xsimd/xsimd.hpp>

#include "bezga/core/math.hpp"  // kPi, kTwoPi
#include "kernel_inputs.hpp"
#include "kinematics/ik_thresholds.hpp"

namespace bezga::simd {

// Singularity flags of ik.hpp.
constexpr int kWristSingularFlag = 1, kShoulderSingularFlag = 2, kElbowSingularFlag = 4;

// Internal linkage: every ik_<arch>.cpp compiles its own copy with its own flags, so the
// linker can never hand the SSE2 path a helper that was compiled for AVX-512.
namespace {

template <class Arch>
struct ValidityKernel {
  using B = xsimd::batch<double, Arch>;
  using Mask = typename B::batch_bool_type;
  static constexpr std::size_t kLanes = B::size;

  // std::atan2 semantics, including atan2(0, 0) = 0 (xsimd's gives NaN there; it happens
  // when the wrist centre sits on joint 2's axis, which only a2 = L3 allows).
  static B atan2(const B& y, const B& x) {
    const B angle = xsimd::atan2(y, x);
    return xsimd::select((y == B(0.)) & (x == B(0.)), B(0.), angle);
  }

  static B clamp_unit(const B& v) { return xsimd::max(B(-1.), xsimd::min(B(1.), v)); }

  // Robot::joint_within_limits: is some theta - offset + 2*pi*k within [lower, upper]? The
  // scalar code first wraps into (-pi, pi] and tests the range, then lifts to the smallest
  // alternative at or above the lower limit; for the bounded angles here the lift alone
  // decides the same (the wrap changes nothing but rounding), so that is all we do.
  static Mask within(const B& theta, const JointRange& range) {
    if (range.full_turn) return B(0.) == B(0.);
    const B q = theta - B(range.offset);
    const B turns = xsimd::ceil((B(range.lower) - q) * B(1.0 / kTwoPi));
    const B lifted = xsimd::fma(turns, B(kTwoPi), q);
    return lifted <= B(range.upper);
  }

  // One column of M = Rx(a3)^T Rz(t23)^T Rx(a1)^T Rz(t1)^T R'. The part right of Rz(t23)^T
  // depends on the shoulder only, so it is computed once per shoulder (shoulder_column).
  struct Column {
    B x, y, z;
  };
  static Column shoulder_column(const ValiditySetup& s, int col, const B& c1, const B& s1) {
    return shoulder_column(s, B(s.r_prime[0][col]), B(s.r_prime[1][col]), B(s.r_prime[2][col]), c1, s1);
  }
  // The same for a column (r0, r1, r2) of R' that varies from lane to lane.
  static Column shoulder_column(const ValiditySetup& s, const B& r0, const B& r1, const B& r2, const B& c1,
                                const B& s1) {
    const B row0 = c1 * r0 + s1 * r1;  // Rz(t1)^T R'
    const B row1 = c1 * r1 - s1 * r0;
    return {row0, B(s.cos_alpha1) * row1 + B(s.sin_alpha1) * r2,  // Rx(a1)^T
            B(s.cos_alpha1) * r2 - B(s.sin_alpha1) * row1};
  }
  static Column m_column(const ValiditySetup& s, const Column& n, const B& c23, const B& s23) {
    const B p0 = c23 * n.x + s23 * n.y;  // Rz(t23)^T
    const B p1 = c23 * n.y - s23 * n.x;
    return {p0, B(s.cos_alpha3) * p1 + B(s.sin_alpha3) * n.z,  // Rx(a3)^T
            B(s.cos_alpha3) * n.z - B(s.sin_alpha3) * p1};
  }

  // theta6 at a wrist singularity (theta5 = 0 or pi), the one that completes theta4 + theta6:
  // from column 0 of M and the setup's rows for cos(theta5) >= 0 and < 0.
  static B singular_theta6(const ValiditySetup& s, const Column& m0, const B& c5) {
    const Mask cos5_positive = c5 >= B(0.);
    B row_dot[2];
    for (int r = 0; r < 2; ++r) {
      const double* pos = s.singular_t6_rows[0][r];
      const double* neg = s.singular_t6_rows[1][r];
      row_dot[r] = xsimd::select(cos5_positive, B(pos[0]), B(neg[0])) * m0.x +
                   xsimd::select(cos5_positive, B(pos[1]), B(neg[1])) * m0.y +
                   xsimd::select(cos5_positive, B(pos[2]), B(neg[2])) * m0.z;
    }
    return atan2(row_dot[1], row_dot[0]);
  }

  // Validity of the two wrist branches (no flip, flip) for one shoulder/elbow pair.
  // wrist_singular_sine: below it sin(theta5) counts as 0 (larger at an elbow singularity).
  static void wrist(const ValiditySetup& s, const Column (&n)[3], const B& c23, const B& s23,
                    const B& wrist_singular_sine, Mask& noflip, Mask& flip) {
    const JointRange* joint = s.joint;
    const Column m2 = m_column(s, n[2], c23, s23);
    const B c5 = clamp_unit(B(-s.sigma4 * s.sigma5) * m2.z);
    const B sin5 = xsimd::sqrt(m2.x * m2.x + m2.y * m2.y);
    const Mask singular = sin5 < wrist_singular_sine;
    const bool any_singular = xsimd::any(singular);

    // Joint 5: t5 (no flip), -t5 (flip); at the singularity 0 or pi for both.
    if (!joint[4].full_turn) {
      const B t5 = atan2(sin5, c5);
      const B t5_singular = xsimd::select(c5 >= B(0.), B(0.), B(kPi));
      noflip = noflip & within(xsimd::select(singular, t5_singular, t5), joint[4]);
      flip = flip & within(xsimd::select(singular, t5_singular, -t5), joint[4]);
    }
    // Joint 4: t4, t4 + pi; at the singularity the reference's for both.
    if (!joint[3].full_turn) {
      const B t4 = atan2(B(s.sigma5) * m2.y, B(s.sigma5) * m2.x);
      const B t4_singular(s.singular_theta4);
      noflip = noflip & within(xsimd::select(singular, t4_singular, t4), joint[3]);
      flip = flip & within(xsimd::select(singular, t4_singular, t4 + B(kPi)), joint[3]);
    }
    // Joint 6: t6, t6 + pi; at the singularity the one that completes theta4 + theta6.
    if (!joint[5].full_turn) {
      const Column m0 = m_column(s, n[0], c23, s23);
      const Column m1 = m_column(s, n[1], c23, s23);
      const B t6 = atan2(B(-s.sigma4) * m1.z, B(s.sigma4) * m0.z);  // m21, m20
      const B t6_singular = any_singular ? singular_theta6(s, m0, c5) : B(0.);
      noflip = noflip & within(xsimd::select(singular, t6_singular, t6), joint[5]);
      flip = flip & within(xsimd::select(singular, t6_singular, t6 + B(kPi)), joint[5]);
    }
  }

  // Branch codes of one batch of wrist centres: bit b set when branch b is valid.
  static B branch_codes(const ValiditySetup& s, const B& cx, const B& cy, const B& cz) {
    const JointRange* joint = s.joint;
    // Far out of reach (or not finite): refused before squaring can overflow.
    const B bound(s.reach_bound);
    const Mask near = (xsimd::abs(cx) <= bound) & (xsimd::abs(cy) <= bound) & (xsimd::abs(cz) <= bound);

    // Joint 1: px sin(t1) - py cos(t1) = k.
    const B k(s.lateral);
    const B rho2 = cx * cx + cy * cy;
    const Mask in_cylinder = near & !(rho2 < B(s.lateral * s.lateral - kReachTolerance));
    const B rho = xsimd::sqrt(rho2);
    const Mask shoulder_singular = rho < B(kShoulderSingularRadius);
    const B beta = atan2(cy, cx);
    const B sin_delta = clamp_unit(k / rho);
    const B delta = xsimd::asin(sin_delta);
    const B theta1[2] = {xsimd::select(shoulder_singular, B(s.singular_theta1[0]), beta + delta),
                         xsimd::select(shoulder_singular, B(s.singular_theta1[1]), (beta + B(kPi)) - delta)};
    // cos and sin of theta1 = beta + delta and beta + pi - delta by the angle-sum rules, from
    // cos(beta) = cx / rho, sin(beta) = cy / rho and sin(delta): no sincos needed.
    const B cos_beta = cx / rho, sin_beta = cy / rho;
    const B cos_delta = xsimd::sqrt(xsimd::max(B(0.), B(1.) - sin_delta * sin_delta));
    const B cos_theta1[2] = {
        xsimd::select(shoulder_singular, B(s.singular_cos1[0]), cos_beta * cos_delta - sin_beta * sin_delta),
        xsimd::select(shoulder_singular, B(s.singular_cos1[1]), -(cos_beta * cos_delta + sin_beta * sin_delta))};
    const B sin_theta1[2] = {
        xsimd::select(shoulder_singular, B(s.singular_sin1[0]), sin_beta * cos_delta + cos_beta * sin_delta),
        xsimd::select(shoulder_singular, B(s.singular_sin1[1]), cos_beta * sin_delta - sin_beta * cos_delta)};
    const B y = B(s.sigma1) * (cz - B(s.d1));

    B codes(0.);
    for (int shoulder = 0; shoulder < 2; ++shoulder) {
      const B t1 = theta1[shoulder], c1 = cos_theta1[shoulder], s1 = sin_theta1[shoulder];
      // Wrist centre in the plane of joints 2 and 3.
      const B x = (c1 * cx + s1 * cy) - B(s.a1);
      const B cos_gamma = (((x * x + y * y) - B(s.a2_squared)) - B(s.forearm_squared)) / B(s.cos_gamma_denominator);
      const Mask reachable = in_cylinder & !(xsimd::abs(cos_gamma) > B(1.0 + kReachTolerance));
      const Mask shoulder_ok = reachable & within(t1, joint[0]);
      if (!xsimd::any(shoulder_ok)) continue;
      const B cg = clamp_unit(cos_gamma);
      const B sin_abs = xsimd::sqrt(xsimd::max(B(0.), B(1.) - cg * cg));
      const B wrist_singular_sine =
          xsimd::select(sin_abs < B(kElbowSingularSine), B(kWristSingularSineAtElbow), B(kWristSingularSine));
      const double up_sign = -s.sigma1 * (shoulder == 0 ? 1.0 : -1.0);
      // atan2 is odd in its first argument, so elbow down is elbow up mirrored.
      const B sg_up = B(up_sign) * sin_abs;
      const B gamma_up = atan2(sg_up, cg);
      const B elbow_up = atan2(B(s.forearm) * sg_up, B(s.a2) + B(s.forearm) * cg);
      const B to_wrist = atan2(y, x);

      // Columns 0 and 1 of M only feed theta6.
      const B zero(0.);
      Column n[3] = {{zero, zero, zero}, {zero, zero, zero}, {zero, zero, zero}};
      if (s.wrist_needed) {
        n[2] = shoulder_column(s, 2, c1, s1);
        if (!joint[5].full_turn) n[0] = shoulder_column(s, 0, c1, s1), n[1] = shoulder_column(s, 1, c1, s1);
      }

      for (int elbow = 0; elbow < 2; ++elbow) {
        const B gamma = elbow == 0 ? gamma_up : -gamma_up;
        const B t3 = gamma - B(s.forearm_angle);
        const B t2 = to_wrist - (elbow == 0 ? elbow_up : -elbow_up);
        const Mask arm = shoulder_ok & within(t2, joint[1]) & within(t3, joint[2]);
        Mask noflip = arm, flip = arm;
        if (s.wrist_needed && xsimd::any(arm)) {
          const auto sin_cos23 = xsimd::sincos(t2 + t3);
          wrist(s, n, sin_cos23.second, sin_cos23.first, wrist_singular_sine, noflip, flip);
        }
        const int b = 4 * shoulder + 2 * elbow;
        codes = codes + xsimd::select(noflip, B(double(1 << b)), B(0.)) + xsimd::select(flip, B(double(2 << b)), B(0.));
      }
    }
    return codes;
  }

  // Eight bits to eight bytes 0/1: replicate the byte, keep bit b in byte b, then carry
  // "non-zero" into each byte's top bit (0x7f + 2^b never carries into the next byte).
  static std::uint64_t bits_to_bytes(unsigned code) {
    const std::uint64_t spread = (code * 0x0101010101010101ull) & 0x8040201008040201ull;
    return ((spread + 0x7f7f7f7f7f7f7f7full) >> 7) & 0x0101010101010101ull;
  }

  static std::size_t run(const ValiditySetup& s, const double* positions, std::size_t n, std::uint8_t* valid) {
    static_assert(kLanes <= 8, "codes are written 8 lanes at a time at most");
    const std::size_t whole = n - n % kLanes;
    const B w0(s.wrist_offset[0]), w1(s.wrist_offset[1]), w2(s.wrist_offset[2]);
    alignas(64) double px[kLanes], py[kLanes], pz[kLanes], codes[kLanes];
    for (std::size_t i = 0; i < whole; i += kLanes) {
      // Deinterleave x y z x y z ... into lanes.
      const double* p = positions + 3 * i;
      for (std::size_t l = 0; l < kLanes; ++l) px[l] = p[3 * l], py[l] = p[3 * l + 1], pz[l] = p[3 * l + 2];
      const B cx = B::load_aligned(px) - w0, cy = B::load_aligned(py) - w1, cz = B::load_aligned(pz) - w2;
      branch_codes(s, cx, cy, cz).store_aligned(codes);
      for (std::size_t l = 0; l < kLanes; ++l) {
        const std::uint64_t bytes = bits_to_bytes(static_cast<unsigned>(codes[l]));
        std::memcpy(valid + 8 * (i + l), &bytes, 8);  // little-endian: byte b is branch b
      }
    }
    return whole;
  }
};

}  // namespace
}  // namespace bezga::simd
