#pragma once
// The SIMD kernel of a seven-joint S-R-S arm (the iiwa) at a given arm angle psi per pose:
// solve_arm_angle() (ik_arm_angle.cpp) for a batch of canonical flange poses, all eight branches
// with their seven angles (the user's, wrapped into (-pi, pi]), reachability and singularity
// flags. The limit tests, the in-limit equivalents, the nearest alternatives to a reference and
// the order nearest a reference are the scalar solver's own code, run after the kernel
// (redundant_batch.cpp), so this kernel holds the closed form only.
//
// The closed form, as ik_arm_angle.cpp: the wrist W = p - R d_7 (0, sin alpha_7, cos alpha_7) and
// the shoulder-to-wrist vector x_sw fix cos theta4; per elbow the reference configuration's R_03
// (arm_angle_kernel.hpp's, by cos and sin), then R_03 = R(u, psi) R_03^ref gives the shoulder's
// Euler angles and R_04^T R_07 Rx(alpha_7)^T the wrist's, each with two solutions. Slot b =
// 4 shoulder + 2 elbow + wrist, as solve_arm_angle.
//
// Agreement with the scalar solver: the same formulas, thresholds and free angles (theta_1 and
// theta_5 per pose at singular poses, from the input: 0 without a reference, the reference's
// canonical angles with one). The differences: R(u, psi) applied to vectors by Rodrigues' formula
// from xsimd's cos and sin of psi (the scalar code builds Eigen's AngleAxis matrix), cos and sin
// of theta1, theta2 of the reference by the vectors that give their angles, the wrist centre by
// one product, the kernels' atan2 (3 ulps) for std's, and the second solutions' angles a + pi
// wrapped once (the scalar code wraps a + pi, then sign (a + pi - offset)): a few ulps on
// well-conditioned angles, more near singular poses (as for any closed form), and a flag differs
// only where such ulps cross a threshold.
//
// Work per pose: one sincos (psi), 1 atan2 (theta4), per elbow 6 (three Euler angles each for the
// shoulder and the wrist): 13 atan2; 56 wraps.
#include <limits>

#include "arm_angle_kernel.hpp"
#include "atan2.hpp"
#include "ik_kernel.hpp"
#include "masked.hpp"
#include "pose_kernel.hpp"
#include "transpose.hpp"

namespace bezga::simd {
namespace {

template <class Arch>
struct ArmAnglePsiKernel {
  using H = ArmAngleKernel<Arch>;
  using P = PoseKernel<Arch>;
  using K = ValidityKernel<Arch>;
  using A = Atan2<Arch>;
  using M = Masked<Arch>;
  using B = typename K::B;
  using Mask = typename K::Mask;
  using V3 = typename H::V3;
  using M3 = typename H::M3;
  static constexpr std::size_t kLanes = K::kLanes;

  // The flags travel as bytes, as the pose kernel's (byte b of a lane: branch b).
  struct Out {
    B q[8][7];
    B reachable, singular;
  };

  // A free angle per lane (ik_arm_angle.cpp's ref_theta entry) with its cos and sin.
  struct Free {
    B angle, cos, sin;
  };

  // M = Rz(a) Rx(alpha_a) Rz(b) Rx(alpha_b) Rz(c) from its columns 0 and 2 (ik_arm_angle.cpp
  // solve_euler): the first solution's angles (sin b >= 0); at sin b below kWristSingularSine a is
  // the free angle, b is 0 or pi and c follows from the whole of M, as there.
  struct Euler {
    B a, b, c;
    Mask singular;
  };
  static Euler euler(const V3& m0, const V3& m2, int alpha_a, int alpha_b, double sign, const ArmAngleSetup& t,
                     const Free& free) {
    const double sb = t.sign_alpha[alpha_b];
    Euler e;
    const B cos_b = K::clamp_unit(B(-sign) * m2.z);
    const B sin_b = xsimd::sqrt(m2.x * m2.x + m2.y * m2.y);
    e.singular = sin_b < B(kWristSingularSine);
    const B inv = B(sb) / sin_b;  // infinite where singular: the selects take over
    const B cos_a = xsimd::select(e.singular, free.cos, m2.x * inv);
    const B sin_a = xsimd::select(e.singular, free.sin, m2.y * inv);
    const Mask b_up = cos_b >= B(0.);
    const B cb = xsimd::select(e.singular, xsimd::select(b_up, B(1.), B(-1.)), cos_b);
    const B sbv = xsimd::select(e.singular, B(0.), sin_b);
    // c from the whole of M: Rz(c) e_x = (Rz(a) Rx(alpha_a) Rz(b) Rx(alpha_b))^T m0.
    const B v1x = cos_a * m0.x + sin_a * m0.y, v1y = cos_a * m0.y - sin_a * m0.x;
    const B v2y = B(t.cos_alpha[alpha_a]) * v1y + B(t.sin_alpha[alpha_a]) * m0.z;
    const B v2z = B(t.cos_alpha[alpha_a]) * m0.z - B(t.sin_alpha[alpha_a]) * v1y;
    const B v3x = cb * v1x + sbv * v2y, v3y = cb * v2y - sbv * v1x;
    const B rest10 = B(t.cos_alpha[alpha_b]) * v3y + B(t.sin_alpha[alpha_b]) * v2z;
    e.c = A::eval(rest10, v3x);
    e.a = xsimd::select(e.singular, free.angle, A::eval(sin_a, cos_a));
    e.b = xsimd::select(e.singular, xsimd::select(b_up, B(0.), B(kPi)), A::upper(sin_b, cos_b));
    return e;
  }

  // The user's angle of joint j from the canonical theta: wrap(sign (theta - offset)) as the
  // scalar code (RedundantArm::solve): wrap(theta - offset) is std::remainder's (pose_kernel.hpp
  // joint_angle), and wrap(-x) = -wrap(x) but at -pi, which is pi.
  static B user_angle(const ArmAnglePsiSetup& s, const B& theta, int j) {
    const B q = P::template joint_angle<false>(theta, s.offset[j], false);
    if (s.sign[j] > 0) return q;
    const B v = -q;
    return M::add_where(v <= B(-kPi), v, kTwoPi);
  }

  // r: the canonical flange rotation R_07, p its position, (cp, sp) cos and sin of psi.
  [[gnu::flatten]] static void solve(const ArmAnglePsiSetup& s, const B (&r)[3][3], const B (&p)[3], const B& cp,
                                     const B& sp, const Free (&free)[2], Out& out) {
    const ArmAngleSetup& t = s.arm_angle;
    const B nan(std::numeric_limits<double>::quiet_NaN());
    out.reachable = out.singular = B(0.);

    // 1. The wrist, the shoulder-to-wrist vector and the elbow it fixes.
    B w[3];
    for (int row = 0; row < 3; ++row)
      w[row] = p[row] -
               ((r[row][0] * B(s.tool_along7[0]) + r[row][1] * B(s.tool_along7[1])) + r[row][2] * B(s.tool_along7[2]));
    const B cx = w[0], cy = w[1];
    const V3 x_sw = {cx, cy, w[2] - B(t.d1)};
    const B length = xsimd::sqrt(H::dot(x_sw, x_sw));
    const B cos4 = (B(t.cos4_numerator) - length * length) / B(t.cos4_denominator);
    const Mask reachable = xsimd::abs(cos4) <= B(1.0 + kReachTolerance);
    const B c4 = K::clamp_unit(cos4);
    const B sin4 = xsimd::sqrt(xsimd::max(B(0.), B(1.) - c4 * c4));
    const Mask elbow_singular = sin4 < B(kElbowSingularSine);
    const Mask on_shoulder = length <= B(kShoulderSingularRadius);
    const B inv_length = B(1.) / length;
    const V3 u = {xsimd::select(on_shoulder, B(0.), cx * inv_length),
                  xsimd::select(on_shoulder, B(0.), cy * inv_length),
                  xsimd::select(on_shoulder, B(1.), x_sw.z * inv_length)};
    const B theta4 = A::upper(sin4, c4);  // elbow 0; elbow 1 has -theta4

    // 2. The reference configuration: theta1 towards the wrist (the free theta1 on axis 1), theta2
    // from the planar remainder, by cos and sin (arm_angle_kernel.hpp's).
    const B rho = xsimd::sqrt(cx * cx + cy * cy);
    const Mask on_axis = rho < B(kShoulderSingularRadius);
    const B inv_rho = B(1.) / rho;
    const B c1 = xsimd::select(on_axis, free[0].cos, cx * inv_rho);
    const B s1 = xsimd::select(on_axis, free[0].sin, cy * inv_rho);
    const B tx = c1 * cx + s1 * cy;
    const B ty = B(t.cos_alpha[0]) * (c1 * cy - s1 * cx) + B(t.sin_alpha[0]) * x_sw.z;
    const B inv_t = B(1.) / xsimd::sqrt(tx * tx + ty * ty);
    const B utx = tx * inv_t, uty = ty * inv_t;
    const M3 first = H::z_then_x(c1, s1, t.cos_alpha[0], t.sin_alpha[0]);
    // R_07 Rx(alpha_7)^T's columns 0 and 2, which the wrist's M takes.
    const V3 held0 = {r[0][0], r[1][0], r[2][0]};
    const B ca7(t.cos_alpha[6]), sa7(t.sin_alpha[6]);
    const V3 held2 = {r[0][1] * sa7 + r[0][2] * ca7, r[1][1] * sa7 + r[1][2] * ca7, r[2][1] * sa7 + r[2][2] * ca7};
    const Mask shoulder_common = on_axis | on_shoulder;
    const bool all_reachable = xsimd::all(reachable);
    out.reachable = M::or_where(reachable, out.reachable, 0x0101010101010101ull);
    out.singular = M::or_where(reachable & elbow_singular, out.singular, kElbowSingularFlag * 0x0101010101010101ull);

#pragma GCC unroll 2
    for (int elbow = 0; elbow < 2; ++elbow) {
      const B sin4e = elbow == 0 ? sin4 : -sin4;
      // The wrist in frame 2 (ik_arm_angle.cpp wrist_in_frame2), then in frame 1's turn by alpha_2.
      const B d5(t.d5);
      const B qx = sin4e * B(t.sin_alpha[3]) * d5, qy = -(c4 * B(t.sin_alpha[3]) * d5);
      const B qz = B(t.cos_alpha[3] * t.d5);
      const B py = B(t.cos_alpha[2]) * qy - B(t.sin_alpha[2]) * qz,
              pz = B(t.sin_alpha[2]) * qy + B(t.cos_alpha[2]) * qz;
      const B fx = B(t.cos_theta3) * qx - B(t.sin_theta3) * py, fy = B(t.sin_theta3) * qx + B(t.cos_theta3) * py;
      const B fz = pz + B(t.d3);
      const B wx = fx, wy = B(t.cos_alpha[1]) * fy - B(t.sin_alpha[1]) * fz;
      const B inv_w = B(1.) / xsimd::sqrt(wx * wx + wy * wy);
      const B uwx = wx * inv_w, uwy = wy * inv_w;
      const B c2 = utx * uwx + uty * uwy, s2 = uty * uwx - utx * uwy;  // theta2 = angle(t) - angle(w)
      M3 second;
      for (int c = 0; c < 3; ++c) {
        second.m[0][c] = c2 * B(t.middle[0][c]) - s2 * B(t.middle[1][c]);
        second.m[1][c] = s2 * B(t.middle[0][c]) + c2 * B(t.middle[1][c]);
        second.m[2][c] = B(t.middle[2][c]);
      }
      const M3 r03 = H::product(first, second);
      const M3 r04 = H::product(r03, H::z_then_x(c4, sin4e, t.cos_alpha[3], t.sin_alpha[3]));

      // 3. At psi: R_03 = R(u, psi) R_03^ref, R_04 = R(u, psi) R_04^ref.
      const V3 shoulder_x = r03.col(0);
      const V3 shoulder_z = H::times(r03, {B(0.), B(t.sin_alpha[2]), B(t.cos_alpha[2])});
      const Euler sh =
          euler(H::turn(u, cp, sp, shoulder_x), H::turn(u, cp, sp, shoulder_z), 0, 1, t.shoulder_sign, t, free[0]);
      const B minus_sp = -sp;
      const V3 m0 = H::transposed_times(r04, H::turn(u, cp, minus_sp, held0));
      const V3 m2 = H::transposed_times(r04, H::turn(u, cp, minus_sp, held2));
      const Euler wr = euler(m0, m2, 4, 5, t.wrist_sign, t, free[1]);

      // 4. The branches of this elbow, b = 4 shoulder + 2 elbow + wrist.
      const std::uint64_t elbow_bytes = 0x0000010100000101ull << (16 * elbow);  // both shoulders, both wrists
      out.singular =
          M::or_where(reachable & (shoulder_common | sh.singular), out.singular, kShoulderSingularFlag * elbow_bytes);
      out.singular = M::or_where(reachable & wr.singular, out.singular, kWristSingularFlag * elbow_bytes);
      const B th4 = elbow == 0 ? theta4 : -theta4;
      const B q4 = user_angle(s, th4, 3);
      B shoulder_q[2][3], wrist_q[2][3];
#pragma GCC unroll 2
      for (int k = 0; k < 2; ++k) {
        const B a = k == 0 ? sh.a : xsimd::select(sh.singular, sh.a, sh.a + B(kPi));
        const B b = k == 0 ? sh.b : xsimd::select(sh.singular, sh.b, -sh.b);
        const B c = k == 0 ? sh.c : xsimd::select(sh.singular, sh.c, sh.c + B(kPi));
        shoulder_q[k][0] = user_angle(s, a, 0), shoulder_q[k][1] = user_angle(s, b, 1);
        shoulder_q[k][2] = user_angle(s, c, 2);
        const B wa = k == 0 ? wr.a : xsimd::select(wr.singular, wr.a, wr.a + B(kPi));
        const B wb = k == 0 ? wr.b : xsimd::select(wr.singular, wr.b, -wr.b);
        const B wc = k == 0 ? wr.c : xsimd::select(wr.singular, wr.c, wr.c + B(kPi));
        wrist_q[k][0] = user_angle(s, wa, 4), wrist_q[k][1] = user_angle(s, wb, 5);
        wrist_q[k][2] = user_angle(s, wc, 6);
      }
#pragma GCC unroll 4
      for (int branch = 0; branch < 4; ++branch) {
        const int shoulder = branch / 2, wrist = branch % 2;
        const int b = 4 * shoulder + 2 * elbow + wrist;
        const B angles[7] = {shoulder_q[shoulder][0], shoulder_q[shoulder][1], shoulder_q[shoulder][2], q4,
                             wrist_q[wrist][0],       wrist_q[wrist][1],       wrist_q[wrist][2]};
#pragma GCC unroll 7
        for (int j = 0; j < 7; ++j) out.q[b][j] = all_reachable ? angles[j] : xsimd::select(reachable, angles[j], nan);
      }
    }
  }

  static Free free_angle(const B& angle) {
    const auto [sin_a, cos_a] = xsimd::sincos(angle);
    return {angle, cos_a, sin_a};
  }

  static std::size_t run(const ArmAnglePsiSetup& s, const ArmAnglePsiInput& in, std::size_t n,
                         const SevenJointOutput& out) {
    using Bytes = xsimd::batch<std::uint8_t, Arch>;
    const std::size_t whole = n - n % kLanes;
    alignas(64) double lanes[15][kLanes];
    Out o;
    const Free zero = {B(0.), B(1.), B(0.)};
    for (std::size_t i = 0; i < whole; i += kLanes) {
      for (std::size_t l = 0; l < kLanes; ++l) {
        const double* f = in.flanges + 12 * (i + l);
        for (int k = 0; k < 12; ++k) lanes[k][l] = f[k];
        lanes[12][l] = in.psi[i + l];
        if (in.free) lanes[13][l] = in.free[2 * (i + l)], lanes[14][l] = in.free[2 * (i + l) + 1];
      }
      B r[3][3], p[3];
      for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) r[row][col] = B::load_aligned(lanes[3 * row + col]);
      for (int row = 0; row < 3; ++row) p[row] = B::load_aligned(lanes[9 + row]);
      const auto [sp, cp] = xsimd::sincos(B::load_aligned(lanes[12]));
      Free free[2] = {zero, zero};
      if (in.free) free[0] = free_angle(B::load_aligned(lanes[13])), free[1] = free_angle(B::load_aligned(lanes[14]));
      solve(s, r, p, cp, sp, free, o);
      store_rows<Arch>(&o.q[0][0], 56, out.q + 56 * i, 56);
      if (out.reachable) xsimd::bitwise_cast<Bytes>(o.reachable).store_unaligned(out.reachable + 8 * i);
      if (out.singular) xsimd::bitwise_cast<Bytes>(o.singular).store_unaligned(out.singular + 8 * i);
    }
    return whole;
  }
};

}  // namespace
}  // namespace bezga::simd
