#pragma once
// The general-pose SIMD kernel of the Panda's sub-arm (robot.hpp, IkFamily::kHeldJoint7 on the
// Panda: joint 7 held at 0): solve_panda_at_q7() (ik_panda.cpp) with the sub-arm's mapping
// (sub_arm.cpp PandaSubArmIk, ik_held_joint.cpp) for a batch of poses, all eight branches in their
// slots with their angles, validity, reachability and singularity flags, with or without a
// reference. It shares the spherical-wrist kernel's loops, pose check, angle wrap, limit tests
// and stores (pose_kernel.hpp); only the closed form differs.
//
// The closed form, as ik_panda.cpp: frame 6 and the shoulder point seen from it (p); q4 from
// |p|, two roots (elbow); per elbow q6 from p_x s6 + p_y c6 = v_y, two roots (wrist), then q5;
// per elbow and wrist the Z-Y-Z angles of R_03, two signs of sin q2 (shoulder). Slot b =
// 4 shoulder + 2 elbow + wrist, as solve_panda_at_q7 states them.
//
// Agreement with the scalar solver: the same formulas, thresholds and values at singular poses.
// The differences: cos and sin of q4 and q6 by the angle-sum rule from the vectors that give
// their angles (the scalar code takes cos and sin of the angle), frame 6 as mount R' times a
// constant and the wrist point by one tool offset (the scalar code multiplies 4x4 transforms),
// and the kernels' atan2 (3 ulps) for std's: a few ulps on well-conditioned angles, and a
// decision differs only where such ulps cross a limit edge or a threshold.
//
// Work per pose: 1 atan2 for q4, 1 + 2 for q6, 4 for q5, 12 for q1-q3 (3 more where axes 1 and 3
// are in line): 20 atan2; 48 final angles (wrap, limit test, in-limit equivalent).
#include <limits>

#include "atan2.hpp"
#include "ik_kernel.hpp"
#include "masked.hpp"
#include "pose_kernel.hpp"

namespace bezga::simd {
namespace {

// ik_panda.cpp's: rounding beyond a root's range (as a cosine), two roots as one (as a sine), a
// free q1 (|sin q2|), the shoulder on axis 5 (m).
constexpr double kPandaKernelReachCosine = 1e-10;
constexpr double kPandaKernelDoubleRootSine = 1e-7;
constexpr double kPandaKernelInLineSine = 1e-10;
constexpr double kPandaKernelOnAxisDistance = 1e-9;

template <class Arch>
struct PandaKernel {
  using P = PoseKernel<Arch>;
  using K = ValidityKernel<Arch>;
  using A = Atan2<Arch>;
  using B = typename K::B;
  using Mask = typename K::Mask;
  using Out = typename P::Out;
  using Angle = typename P::Angle;
  using M = Masked<Arch>;

  struct M3 {
    B m[3][3];
  };
  static M3 product(const M3& a, const M3& b) {
    M3 r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.m[i][j] = (a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j]) + a.m[i][2] * b.m[2][j];
    return r;
  }
  static M3 constant(const double (&c)[3][3]) {
    M3 r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.m[i][j] = B(c[i][j]);
    return r;
  }

  // The final angle of joint j from the Panda's angle q: the canonical angle sign_j q, wrapped
  // (the sub-arm's D-H offsets are not the Panda's: PandaSubArmIk hands out the Panda's angles).
  template <bool kReference, bool kShort>
  static Angle final_angle(const ValiditySetup& s, const B& q, int j) {
    const JointRange& range = s.joint[j];
    const B canonical = P::template joint_angle<kShort>(range.sign < 0 ? -q : q, 0.0, j > 0);
    if constexpr (kReference) return P::nearest(canonical, range, s.reference[j]);
    if constexpr (kShort) return {canonical, Mask()};
    return {canonical, P::joint_ok(canonical, range)};
  }

  static void solve(const ValiditySetup& s, const B (&rp)[3][3], const B& cx, const B& cy, const B& cz, Out& out) {
    solve_dispatched<PandaKernel>(s, rp, cx, cy, cz, out);
  }

  // rp: R' = R_C Rx(alpha_6)^T per lane (R_C the sub-arm's canonical frame 6); (cx, cy, cz) the
  // Panda's wrist point in the sub-arm's frame 0.
  template <bool kReference, bool kReversed, bool kShort>
  [[gnu::flatten]] static void solve_as(const ValiditySetup& s, const B (&rp)[3][3], const B& cx, const B& cy,
                                        const B& cz, Out& out) {
    const PandaSetup& t = s.panda;
    const B nan(std::numeric_limits<double>::quiet_NaN());
    out.valid = out.reachable = out.singular = B(0.);

    // 1. Frame 6 (in the Panda's base frame) and the shoulder seen from it.
    M3 r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.m[i][j] = rp[i][j];
    const M3 turned = product(r, constant(t.right));  // R_6 in the sub-arm's frame 0
    const M3 r6 = product(constant(t.mount), turned);
    const B dx = B(t.shoulder[0]) - cx, dy = B(t.shoulder[1]) - cy, dz = B(t.shoulder[2]) - cz;
    B p[3];
    for (int k = 0; k < 3; ++k) p[k] = (turned.m[0][k] * dx + turned.m[1][k] * dy) + turned.m[2][k] * dz;

    // 2. q4: P c4 + Q s4 = |p|^2 - L, roots phi -+ delta.
    const B k4 = ((p[0] * p[0] + p[1] * p[1]) + p[2] * p[2]) - B(t.length2);
    const Mask reachable = xsimd::abs(k4) <= B(t.elbow_radius * (1 + kPandaKernelReachCosine));
    const B cos_delta4 = K::clamp_unit(k4 / B(t.elbow_radius));
    const B sin_delta4 = xsimd::sqrt(xsimd::max(B(0.), (B(1.) - cos_delta4) * (B(1.) + cos_delta4)));
    const Mask elbow_double = sin_delta4 < B(kPandaKernelDoubleRootSine);
    const B delta4 = A::upper(sin_delta4, cos_delta4);
    const B cphi(t.cos_elbow_phi), sphi(t.sin_elbow_phi);

    // 3. Per elbow q6 (p_y c6 + p_x s6 = v_y), its angle phi6 shared by both.
    const B rho6 = xsimd::sqrt(p[1] * p[1] + p[0] * p[0]);
    const B inv_rho6 = B(1.) / rho6;
    const B cos_phi6 = p[1] * inv_rho6, sin_phi6 = p[0] * inv_rho6;
    const B phi6 = A::eval(p[0], p[1]);
    const B ca4(t.rx4[1][1]), sa4(t.rx4[2][1]);

#pragma GCC unroll 2
    for (int elbow = 0; elbow < 2; ++elbow) {
      const double sign4 = elbow == 0 ? -1.0 : 1.0;  // phi - delta, then phi + delta
      const B q4 = B(t.elbow_phi) + B(sign4) * delta4;
      const B c4 = cphi * cos_delta4 - B(sign4) * (sphi * sin_delta4);
      const B s4 = sphi * cos_delta4 + B(sign4) * (cphi * sin_delta4);
      const B vx = ((B(-t.a4) * c4) - B(t.d3) * s4) - B(t.a5), vy = ((B(t.a4) * s4) - B(t.d3) * c4) - B(t.d5);
      const Mask wrist_reach = reachable & (rho6 > B(0.)) & (xsimd::abs(vy) <= rho6 * B(1 + kPandaKernelReachCosine));
      const B cos_delta6 = K::clamp_unit(vy * inv_rho6);
      const B sin_delta6 = xsimd::sqrt(xsimd::max(B(0.), (B(1.) - cos_delta6) * (B(1.) + cos_delta6)));
      const Mask wrist_double = sin_delta6 < B(kPandaKernelDoubleRootSine);
      const B delta6 = A::upper(sin_delta6, cos_delta6);
      const Mask on_axis5 = xsimd::abs(vx) < B(kPandaKernelOnAxisDistance);
      // r34 = Rx(alpha4) Rz(q4).
      M3 r34;
      r34.m[0][0] = c4, r34.m[0][1] = -s4, r34.m[0][2] = B(0.);
      r34.m[1][0] = ca4 * s4, r34.m[1][1] = ca4 * c4, r34.m[1][2] = -sa4;
      r34.m[2][0] = sa4 * s4, r34.m[2][1] = sa4 * c4, r34.m[2][2] = ca4;
      const Angle a4 = final_angle<kReference, kShort>(s, q4, 3);
#pragma GCC unroll 2
      for (int wrist = 0; wrist < 2; ++wrist) {
        const double sign6 = wrist == 0 ? -1.0 : 1.0;
        const B q6 = phi6 + B(sign6) * delta6;
        const B c6 = cos_phi6 * cos_delta6 - B(sign6) * (sin_phi6 * sin_delta6);
        const B s6 = sin_phi6 * cos_delta6 + B(sign6) * (cos_phi6 * sin_delta6);
        const B qx = c6 * p[0] - s6 * p[1], qz = p[2];
        const B y = qz * vx, x = qx * vx;
        const B inv_norm = B(1.) / xsimd::sqrt(x * x + y * y);
        const B q5 = xsimd::select(on_axis5, B(0.), A::eval(y, x));
        const B c5 = xsimd::select(on_axis5, B(1.), x * inv_norm), s5 = xsimd::select(on_axis5, B(0.), y * inv_norm);
        // r36 = r34 Ry(q5) Rz(q6); m = R_6 r36^T = R_03.
        M3 ry_rz;
        ry_rz.m[0][0] = c5 * c6, ry_rz.m[0][1] = -(c5 * s6), ry_rz.m[0][2] = s5;
        ry_rz.m[1][0] = s6, ry_rz.m[1][1] = c6, ry_rz.m[1][2] = B(0.);
        ry_rz.m[2][0] = -(s5 * c6), ry_rz.m[2][1] = s5 * s6, ry_rz.m[2][2] = c5;
        const M3 r36 = product(r34, ry_rz);
        M3 m;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            m.m[i][j] = (r6.m[i][0] * r36.m[j][0] + r6.m[i][1] * r36.m[j][1]) + r6.m[i][2] * r36.m[j][2];
        const B s2 = xsimd::sqrt(m.m[0][2] * m.m[0][2] + m.m[1][2] * m.m[1][2]);
        const Mask in_line = s2 < B(kPandaKernelInLineSine);
        B q1 = A::eval(m.m[1][2], m.m[0][2]);
        B q2 = A::upper(s2, m.m[2][2]);
        B q3 = A::eval(m.m[2][1], -m.m[2][0]);
        if (xsimd::any(in_line)) {
          const Mask up = m.m[2][2] >= B(0.);
          q1 = xsimd::select(in_line, B(0.), q1);
          q2 = xsimd::select(in_line, xsimd::select(up, B(0.), B(kPi)), q2);
          const B line3 = xsimd::select(up, A::eval(m.m[1][0], m.m[0][0]), A::eval(m.m[0][1], m.m[1][1]));
          q3 = xsimd::select(in_line, line3, q3);
        }
        const int pair = 2 * elbow + wrist;
        const std::uint64_t pair_bytes = 0x0000000100000001ull << (8 * pair);  // both shoulders
        out.reachable = M::or_where(wrist_reach, out.reachable, pair_bytes);
        out.singular = M::or_where(wrist_reach & in_line, out.singular, kShoulderSingularFlag * pair_bytes);
        out.singular = M::or_where(wrist_reach & elbow_double, out.singular, kElbowSingularFlag * pair_bytes);
        out.singular =
            M::or_where(wrist_reach & (on_axis5 | wrist_double), out.singular, kWristSingularFlag * pair_bytes);
        const bool all_reach = xsimd::all(wrist_reach);
        const Angle a5 = final_angle<kReference, kShort>(s, q5, 4), a6 = final_angle<kReference, kShort>(s, q6, 5);
        const Mask wrist_ok = P::template within_limits<kReference, kShort>(
            s,
            P::template within_limits<kReference, kShort>(
                s, P::template within_limits<kReference, kShort>(s, wrist_reach, a4, 3), a5, 4),
            a6, 5);
#pragma GCC unroll 2
        for (int shoulder = 0; shoulder < 2; ++shoulder) {
          const int b = 4 * shoulder + pair;
          const B th1 = shoulder == 0 ? q1 : xsimd::select(in_line, q1, q1 + B(kPi));
          const B th2 = shoulder == 0 ? q2 : xsimd::select(in_line, q2, -q2);
          const B th3 = shoulder == 0 ? q3 : xsimd::select(in_line, q3, q3 + B(kPi));
          const Angle a1 = final_angle<kReference, kShort>(s, th1, 0), a2 = final_angle<kReference, kShort>(s, th2, 1),
                      a3 = final_angle<kReference, kShort>(s, th3, 2);
          const B angles[6] = {a1.q, a2.q, a3.q, a4.q, a5.q, a6.q};
#pragma GCC unroll 6
          for (int j = 0; j < 6; ++j) {
            B user = P::template user_angle<kReference, kReversed>(s, angles[j], j);
            if constexpr (!kReference)
              if (s.joint[j].lifts) user = P::in_limit_equivalent(s, user, j);
            out.q[b][j] = all_reach ? user : xsimd::select(wrist_reach, user, nan);
          }
          const Mask valid = P::template within_limits<kReference, kShort>(
              s,
              P::template within_limits<kReference, kShort>(
                  s, P::template within_limits<kReference, kShort>(s, wrist_ok, a1, 0), a2, 1),
              a3, 2);
          out.valid = M::or_where(valid, out.valid, 1ull << (8 * b));
        }
      }
    }
  }

  static std::size_t run_poses(const ValiditySetup& s, const double* poses, std::size_t n, const PoseOutput& out) {
    return P::template run_poses_with<PandaKernel>(s, poses, n, out);
  }
  static std::size_t run_rotations(const ValiditySetup& s, const double* rotations, const double* positions,
                                   std::size_t n, const PoseOutput& out) {
    return P::template run_rotations_with<PandaKernel>(s, rotations, positions, n, out);
  }
  static std::size_t run_positions(const ValiditySetup& s, const double* positions, std::size_t n,
                                   const PoseOutput& out) {
    return P::template run_positions_with<PandaKernel>(s, positions, n, out);
  }
};

}  // namespace
}  // namespace bezga::simd
