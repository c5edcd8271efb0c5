#pragma once
// The general-pose SIMD kernel of the three-parallel-axes family (robot.hpp,
// IkFamily::kThreeParallelAxes: the Universal Robots arms): solve_three_parallel_ik()
// (ik_three_parallel.cpp) for a batch of poses, all eight branches with their angles, validity,
// reachability and singularity flags, with or without a reference. It shares the spherical-wrist
// kernel's loops, pose check, angle wrap, limit tests and stores (pose_kernel.hpp); only the
// closed form differs.
//
// The closed form, as ik_three_parallel.cpp: theta1 from the wrist point's offset (the same
// formulas as the spherical kernel's), then per shoulder theta5 from the angle of axis 6 to the
// parallel axes and theta6 from the parallel axis seen in the flange frame, then per shoulder and
// wrist frame 4 in frame 1 and the planar three-link arm (theta2, theta3, theta4). Agreement with
// the scalar solver: the same formulas, the same thresholds, the same free angles at
// singularities, with cos and sin of theta1 by the angle-sum rule, those of theta5 and theta6
// from the normalised vectors that gave their atan2 (the scalar code takes cos and sin of the
// angle), frame 4 built from the columns it needs (the scalar code multiplies whole 4x4
// transforms) and the kernels' atan2 (3 ulps) for std's: a few ulps on well-conditioned angles,
// and a decision differs only where such ulps cross a limit edge or a threshold.
//
// Work per pose: 2 atan2 for theta1, per shoulder 2 (theta5, theta6), per shoulder and wrist 4
// (the planar arm's direction, the wrist point's direction, theta3, the elbow angle): 22 atan2;
// 17 square roots and 11 divisions besides the atan2s'; 48 final angles (wrap, limit test,
// in-limit equivalent).
#include <limits>

#include "atan2.hpp"
#include "ik_kernel.hpp"
#include "masked.hpp"
#include "pose_kernel.hpp"

namespace bezga::simd {
namespace {

template <class Arch>
struct ThreeParallelKernel {
  using P = PoseKernel<Arch>;
  using K = ValidityKernel<Arch>;
  using A = Atan2<Arch>;
  using M = Masked<Arch>;
  using B = typename K::B;
  using Mask = typename K::Mask;
  using Out = typename P::Out;
  using Angle = typename P::Angle;

  // atan2(y, x) with std::atan2's 0 at (0, 0), where A's gives NaN.
  static B atan2_origin_zero(const B& y, const B& x) {
    return xsimd::select((y == B(0.)) & (x == B(0.)), B(0.), A::eval(y, x));
  }

  // The final angle of joint j (PoseKernel::final_angle with the wrap's bound said per joint:
  // theta4 = phi - theta2 - theta3 can reach 4 pi, beyond the short wrap's reach).
  template <bool kReference, bool kShort>
  static Angle final_angle(const ValiditySetup& s, const B& theta, int j, bool bounded) {
    const JointRange& range = s.joint[j];
    const B q = P::template joint_angle<kShort>(theta, range.offset, bounded);
    if constexpr (kReference) return P::nearest(q, range, s.reference[j]);
    if constexpr (kShort) return {q, Mask()};
    return {q, P::joint_ok(q, range)};
  }

  static void solve(const ValiditySetup& s, const B (&rp)[3][3], const B& cx, const B& cy, const B& cz, Out& out) {
    solve_dispatched<ThreeParallelKernel>(s, rp, cx, cy, cz, out);
  }

  // rp: R' = R Rx(alpha6)^T per lane (its column 2 is axis 6, z5); (cx, cy, cz) the origin of
  // frame 5. Stage-major, as the spherical kernel: each step for both shoulders (then for the
  // four shoulder-wrist pairs) before the next.
  template <bool kReference, bool kReversed, bool kShort>
  [[gnu::flatten]] static void solve_as(const ValiditySetup& s, const B (&rp)[3][3], const B& cx, const B& cy,
                                        const B& cz, Out& out) {
    const ThreeParallelSetup& t = s.three_parallel;
    const B nan(std::numeric_limits<double>::quiet_NaN());
    const B bound(s.reach_bound);
    const Mask near = (xsimd::abs(cx) <= bound) & (xsimd::abs(cy) <= bound) & (xsimd::abs(cz) <= bound);

    // 1. Joint 1, as the spherical kernel (ik.cpp, solve_joint1).
    const B k(s.lateral);
    const B rho2 = cx * cx + cy * cy;
    const Mask in_cylinder = near & !(rho2 < B(s.lateral * s.lateral - kReachTolerance));
    const B rho = xsimd::sqrt(rho2);
    const Mask on_axis = rho < B(kShoulderSingularRadius);
    const B beta = A::eval(cy, cx);  // NaN at (0, 0): on_axis takes over
    const B sin_delta = K::clamp_unit(k / rho);
    const B cos_delta = xsimd::sqrt(xsimd::max(B(0.), B(1.) - sin_delta * sin_delta));
    const B delta = A::eval(sin_delta, cos_delta);
    const B theta1[2] = {xsimd::select(on_axis, B(s.singular_theta1[0]), beta + delta),
                         xsimd::select(on_axis, B(s.singular_theta1[1]), (beta + B(kPi)) - delta)};
    const B cos_beta = cx / rho, sin_beta = cy / rho;
    const B cos_theta1[2] = {
        xsimd::select(on_axis, B(s.singular_cos1[0]), cos_beta * cos_delta - sin_beta * sin_delta),
        xsimd::select(on_axis, B(s.singular_cos1[1]), -(cos_beta * cos_delta + sin_beta * sin_delta))};
    const B sin_theta1[2] = {
        xsimd::select(on_axis, B(s.singular_sin1[0]), sin_beta * cos_delta + cos_beta * sin_delta),
        xsimd::select(on_axis, B(s.singular_sin1[1]), cos_beta * sin_delta - sin_beta * cos_delta)};
    // The wrist point in the plane of axes 1 and 2, where the two theta1 meet.
    const Mask shoulder_singular = on_axis | (xsimd::sqrt(xsimd::max(B(0.), rho2 - B(s.lateral * s.lateral))) <
                                              B(kOffsetShoulderSingularDistance));
    out.valid = out.reachable = out.singular = B(0.);

    // 2, 3. Joints 5 and 6 per shoulder: z1 = sigma1 (sin t1, -cos t1, 0), the parallel axes.
    const B z5x = rp[0][2], z5y = rp[1][2], z5z = rp[2][2];
    B sin5[2], cos5[2], w0[2], w1[2], t5[2], t6[2];
    Mask wrist_singular[2];
#pragma GCC unroll 8
    for (int sh = 0; sh < 2; ++sh) {
      const B z1x = B(s.sigma1) * sin_theta1[sh], z1y = B(-s.sigma1) * cos_theta1[sh];
      cos5[sh] = K::clamp_unit(B(-s.sigma4 * s.sigma5) * (z5x * z1x + z5y * z1y));
      const B ex = -(z5z * z1y), ey = z5z * z1x, ez = z5x * z1y - z5y * z1x;  // z5 x z1
      sin5[sh] = xsimd::sqrt(ex * ex + ey * ey + ez * ez);
      wrist_singular[sh] = sin5[sh] < B(kWristSingularSine);
      w0[sh] = rp[0][0] * z1x + rp[1][0] * z1y;  // w = R'^T z1 = Rx(alpha6) R^T z1
      w1[sh] = rp[0][1] * z1x + rp[1][1] * z1y;
    }
#pragma GCC unroll 8
    for (int sh = 0; sh < 2; ++sh) t5[sh] = A::upper(sin5[sh], cos5[sh]);  // wrist 0; wrist 1 has -t5
#pragma GCC unroll 8
    for (int sh = 0; sh < 2; ++sh)  // wrist 0 (sin t5 > 0 scales both arguments); wrist 1 has t6 + pi
      t6[sh] = A::eval(B(-s.sigma4) * w1[sh], B(s.sigma4) * w0[sh]);

    // cos and sin of theta5 and theta6 per shoulder and wrist, pair = 2 shoulder + wrist.
    B c5[4], s5[4], c6[4], s6[4], th5[4], th6[4];
#pragma GCC unroll 8
    for (int sh = 0; sh < 2; ++sh) {
      const B inv5 = B(1.) / xsimd::sqrt(sin5[sh] * sin5[sh] + cos5[sh] * cos5[sh]);
      const B inv6 = B(1.) / xsimd::sqrt(w0[sh] * w0[sh] + w1[sh] * w1[sh]);  // infinite where singular
      const B unit_c5 = cos5[sh] * inv5, unit_s5 = sin5[sh] * inv5;
      const B unit_c6 = B(s.sigma4) * w0[sh] * inv6, unit_s6 = B(-s.sigma4) * w1[sh] * inv6;
      const Mask& singular = wrist_singular[sh];
      const B singular_c5 = xsimd::select(cos5[sh] >= B(0.), B(1.), B(-1.));
      const B singular_t5 = xsimd::select(cos5[sh] >= B(0.), B(0.), B(kPi));
#pragma GCC unroll 8
      for (int wrist = 0; wrist < 2; ++wrist) {
        const int pair = 2 * sh + wrist;
        const double sign = wrist == 0 ? 1.0 : -1.0;
        c5[pair] = xsimd::select(singular, singular_c5, unit_c5);
        s5[pair] = xsimd::select(singular, B(0.), B(sign) * unit_s5);
        c6[pair] = xsimd::select(singular, B(t.cos_singular_theta6), B(sign) * unit_c6);
        s6[pair] = xsimd::select(singular, B(t.sin_singular_theta6), B(sign) * unit_s6);
        th5[pair] = xsimd::select(singular, singular_t5, wrist == 0 ? t5[sh] : -t5[sh]);
        th6[pair] = xsimd::select(singular, B(t.singular_theta6), wrist == 0 ? t6[sh] : t6[sh] + B(kPi));
      }
    }

    // 4. Frame 4 in frame 1 per pair: R4 = R' Rz(t6)^T Rx(alpha5)^T Rz(t5)^T, its origin
    // c - a5 R5 e_x - d5 R5 (0, sin alpha5, cos alpha5) with R5 = R' Rz(t6)^T; then the planar arm.
    const B ca1(s.cos_alpha1), sa1(s.sin_alpha1), ca5(s.cos_alpha5), sa5(s.sin_alpha5);
    B px[4], py[4], phi[4];
#pragma GCC unroll 8
    for (int pair = 0; pair < 4; ++pair) {
      const int sh = pair / 2;
      // Rz(t6)^T applied to x4 = (c5, -s5 cos alpha5, s5 sin alpha5), z4 = (0, sin alpha5, cos alpha5), x5 = e_x.
      const B vx = c5[pair], vy = -(s5[pair] * ca5), vz = s5[pair] * sa5;
      const B ux = c6[pair] * vx + s6[pair] * vy, uy = c6[pair] * vy - s6[pair] * vx;
      const B zx = s6[pair] * sa5, zy = c6[pair] * sa5;
      B x4[3], pos4[3];
#pragma GCC unroll 8
      for (int row = 0; row < 3; ++row) {
        x4[row] = (rp[row][0] * ux + rp[row][1] * uy) + rp[row][2] * vz;
        const B z4 = (rp[row][0] * zx + rp[row][1] * zy) + rp[row][2] * ca5;
        const B x5 = rp[row][0] * c6[pair] - rp[row][1] * s6[pair];
        const B c_row = row == 0 ? cx : row == 1 ? cy : cz;
        pos4[row] = (c_row - B(t.a5) * x5) - B(t.d5) * z4;
      }
      const B c1 = cos_theta1[sh], s1 = sin_theta1[sh];
      const B axis_x = c1 * x4[0] + s1 * x4[1], axis_y = ca1 * (c1 * x4[1] - s1 * x4[0]) + sa1 * x4[2];
      phi[pair] = A::eval(axis_y, axis_x);
      const B ux1 = pos4[0] - B(s.a1) * c1, uy1 = pos4[1] - B(s.a1) * s1;
      px[pair] = c1 * ux1 + s1 * uy1;
      py[pair] = ca1 * (c1 * uy1 - s1 * ux1) + sa1 * (pos4[2] - B(s.d1));
      if (t.a4 != 0) {  // the planar arm's last link, along phi
        const B inv = B(1.) / xsimd::sqrt(axis_x * axis_x + axis_y * axis_y);
        px[pair] = px[pair] - B(t.a4) * (axis_x * inv);
        py[pair] = py[pair] - B(t.a4) * (axis_y * inv);
      }
    }
    B c3[4], sin3[4], t3[4], to_wrist[4], elbow_angle[4];
    Mask reachable[4], on_shoulder[4];
#pragma GCC unroll 8
    for (int pair = 0; pair < 4; ++pair) {
      const int sh = pair / 2, wrist = pair % 2;
      const B r2 = px[pair] * px[pair] + py[pair] * py[pair];
      const B cos3 = ((r2 - B(t.a2_squared)) - B(t.a3_squared)) / B(t.cos3_denominator);
      reachable[pair] = in_cylinder & !(xsimd::abs(cos3) > B(1.0 + kReachTolerance));
      c3[pair] = K::clamp_unit(cos3);
      sin3[pair] = xsimd::sqrt(xsimd::max(B(0.), B(1.) - c3[pair] * c3[pair]));
      on_shoulder[pair] = xsimd::sqrt(r2) < B(kShoulderSingularRadius);
      const Mask elbow_singular = (sin3[pair] < B(kElbowSingularSine)) | on_shoulder[pair];
      // Bytes 4 shoulder + wrist and 4 shoulder + 2 + wrist: this pair's two elbows.
      const std::uint64_t pair_bytes = 0x00010001ull << (8 * (4 * sh + wrist));
      out.reachable = M::or_where(reachable[pair], out.reachable, pair_bytes);
      out.singular = M::or_where(reachable[pair] & shoulder_singular, out.singular, kShoulderSingularFlag * pair_bytes);
      out.singular = M::or_where(reachable[pair] & elbow_singular, out.singular, kElbowSingularFlag * pair_bytes);
      out.singular = M::or_where(reachable[pair] & wrist_singular[sh], out.singular, kWristSingularFlag * pair_bytes);
    }
#pragma GCC unroll 8
    for (int pair = 0; pair < 4; ++pair) t3[pair] = A::upper(sin3[pair], c3[pair]);  // elbow 0; elbow 1 -t3
#pragma GCC unroll 8
    for (int pair = 0; pair < 4; ++pair) to_wrist[pair] = A::eval(py[pair], px[pair]);  // NaN at (0, 0): on_shoulder
#pragma GCC unroll 8
    for (int pair = 0; pair < 4; ++pair)
      elbow_angle[pair] = atan2_origin_zero(B(t.a3) * sin3[pair], B(t.a2) + B(t.a3) * c3[pair]);

#pragma GCC unroll 8
    for (int sh = 0; sh < 2; ++sh) {
      const Angle q1 = final_angle<kReference, kShort>(s, theta1[sh], 0, false);
#pragma GCC unroll 8
      for (int wrist = 0; wrist < 2; ++wrist) {
        const int pair = 2 * sh + wrist;
        const bool all_reachable = xsimd::all(reachable[pair]);
        const Angle q5 = final_angle<kReference, kShort>(s, th5[pair], 4, true),
                    q6 = final_angle<kReference, kShort>(s, th6[pair], 5, true);
        const Mask wrist_ok = P::template within_limits<kReference, kShort>(
            s,
            P::template within_limits<kReference, kShort>(
                s, P::template within_limits<kReference, kShort>(s, reachable[pair], q1, 0), q5, 4),
            q6, 5);
#pragma GCC unroll 8
        for (int elbow = 0; elbow < 2; ++elbow) {
          const int b = 4 * sh + 2 * elbow + wrist;
          const B theta3 = elbow == 0 ? t3[pair] : -t3[pair];
          const B theta2 = xsimd::select(on_shoulder[pair], B(s.singular_theta2),
                                         to_wrist[pair] - (elbow == 0 ? elbow_angle[pair] : -elbow_angle[pair]));
          const B theta4 = (phi[pair] - theta2) - theta3;
          const Angle q2 = final_angle<kReference, kShort>(s, theta2, 1, true),
                      q3 = final_angle<kReference, kShort>(s, theta3, 2, true),
                      q4 = final_angle<kReference, kShort>(s, theta4, 3, false);
          const B angles[6] = {q1.q, q2.q, q3.q, q4.q, q5.q, q6.q};
#pragma GCC unroll 8
          for (int j = 0; j < 6; ++j) {
            B user = P::template user_angle<kReference, kReversed>(s, angles[j], j);
            if constexpr (!kReference)
              if (s.joint[j].lifts) user = P::in_limit_equivalent(s, user, j);
            out.q[b][j] = all_reachable ? user : xsimd::select(reachable[pair], user, nan);
          }
          const Mask valid = P::template within_limits<kReference, kShort>(
              s,
              P::template within_limits<kReference, kShort>(
                  s, P::template within_limits<kReference, kShort>(s, wrist_ok, q2, 1), q3, 2),
              q4, 3);
          out.valid = M::or_where(valid, out.valid, 1ull << (8 * b));
        }
      }
    }
  }

  static std::size_t run_poses(const ValiditySetup& s, const double* poses, std::size_t n, const PoseOutput& out) {
    return P::template run_poses_with<ThreeParallelKernel>(s, poses, n, out);
  }
  static std::size_t run_rotations(const ValiditySetup& s, const double* rotations, const double* positions,
                                   std::size_t n, const PoseOutput& out) {
    return P::template run_rotations_with<ThreeParallelKernel>(s, rotations, positions, n, out);
  }
  static std::size_t run_positions(const ValiditySetup& s, const double* positions, std::size_t n,
                                   const PoseOutput& out) {
    return P::template run_positions_with<ThreeParallelKernel>(s, positions, n, out);
  }
};

}  // namespace
}  // namespace bezga::simd
