#pragma once
// The general-pose SIMD kernel of an S-R-S arm's sub-arm with joint 7 held (robot.hpp,
// IkFamily::kHeldJoint7 on an arm-angle arm: the iiwa): solve_arm_angle_at_joint7()
// (ik_arm_angle.cpp) with the sub-arm's mapping (sub_arm.cpp, ik_held_joint.cpp) for a batch of
// poses, all eight branches with their angles, validity, reachability and singularity flags,
// with or without a reference. It shares the spherical-wrist kernel's loops, pose check, angle
// wrap, limit tests and stores (pose_kernel.hpp); only the closed form differs.
//
// The closed form, as ik_arm_angle.cpp: the shoulder-to-wrist vector x_sw fixes cos theta4; per
// elbow the reference configuration's R_03 and axis 5 (z_ref), and the arm angles where axis 5 is
// perpendicular to the held frame 6's axis w = R' e_z: a sin psi + b cos psi + c = 0, two roots.
// Per elbow and root: R_03 = R(u, psi) R_03^ref gives the shoulder's Euler angles, R_04^T R_07
// Rx(alpha_7)^T the wrist's, of which the wrist branch whose theta7 is the held one is kept;
// where that theta7 misses the held one by more than rounding, Newton steps on theta7(psi) with
// the scalar solver's secant, its thresholds and its count of steps, for the lanes that need them.
//
// Agreement with the scalar solver: the same formulas, thresholds and free angles (canonical 0 at
// singular poses, as the sub-arm gives no reference to the closed form). The differences: cos and
// sin of theta1, theta2 (of the reference), theta4, phi, delta and psi from the vectors that give
// their angles (the scalar code takes cos and sin of the angle, and rotates by Eigen's
// AngleAxis), R_07 as R' times a constant and the wrist centre by one tool offset (the scalar code
// multiplies 4x4 transforms), and the kernels' atan2 (3 ulps) for std's: a few ulps on
// well-conditioned angles, and a decision differs only where such ulps cross a limit edge or a
// threshold.
//
// Work per pose: 1 atan2 (theta4), per elbow and root 6 (three Euler angles each for the shoulder
// and the wrist): 25 atan2; 48 final angles (wrap, limit test, in-limit equivalent).
#include <limits>

#include "atan2.hpp"
#include "ik_kernel.hpp"
#include "masked.hpp"
#include "pose_kernel.hpp"

namespace bezga::simd {
namespace {

// ik_arm_angle.cpp's: the largest miss of the held theta7 that is still the held branch, the miss
// below which no Newton step is taken, the most steps, and the secant's step (rad).
constexpr double kArmAngleHeldMiss = 1e-6;
constexpr double kArmAngleHeldMet = 1e-14;
constexpr int kArmAngleHeldRefinements = 3;
constexpr double kArmAngleSecantStep = 1e-7;

template <class Arch>
struct ArmAngleKernel {
  using P = PoseKernel<Arch>;
  using K = ValidityKernel<Arch>;
  using A = Atan2<Arch>;
  using B = typename K::B;
  using Mask = typename K::Mask;
  using Out = typename P::Out;
  using Angle = typename P::Angle;
  using M = Masked<Arch>;

  struct V3 {
    B x, y, z;
  };
  struct M3 {
    B m[3][3];
    V3 col(int c) const { return {m[0][c], m[1][c], m[2][c]}; }
  };

  static B dot(const V3& a, const V3& b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }
  static V3 cross(const V3& a, const V3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
  }
  // R(u, psi) v by Rodrigues' formula, (c, s) = (cos psi, sin psi).
  static V3 turn(const V3& u, const B& c, const B& s, const V3& v) {
    const V3 uv = cross(u, v);
    const B k = (B(1.) - c) * dot(u, v);
    return {c * v.x + s * uv.x + k * u.x, c * v.y + s * uv.y + k * u.y, c * v.z + s * uv.z + k * u.z};
  }
  static V3 times(const M3& a, const V3& v) {
    return {(a.m[0][0] * v.x + a.m[0][1] * v.y) + a.m[0][2] * v.z,
            (a.m[1][0] * v.x + a.m[1][1] * v.y) + a.m[1][2] * v.z,
            (a.m[2][0] * v.x + a.m[2][1] * v.y) + a.m[2][2] * v.z};
  }
  static V3 transposed_times(const M3& a, const V3& v) {
    return {(a.m[0][0] * v.x + a.m[1][0] * v.y) + a.m[2][0] * v.z,
            (a.m[0][1] * v.x + a.m[1][1] * v.y) + a.m[2][1] * v.z,
            (a.m[0][2] * v.x + a.m[1][2] * v.y) + a.m[2][2] * v.z};
  }
  static M3 product(const M3& a, const M3& b) {
    M3 r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.m[i][j] = (a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j]) + a.m[i][2] * b.m[2][j];
    return r;
  }
  // Rz(theta) Rx(alpha) from cos and sin of theta.
  static M3 z_then_x(const B& c, const B& s, double cos_alpha, double sin_alpha) {
    const B ca(cos_alpha), sa(sin_alpha), zero(0.);
    return {{{c, -(s * ca), s * sa}, {s, c * ca, -(c * sa)}, {zero, sa, ca}}};
  }
  static B wrap(const B& angle) { return P::template joint_angle<false>(angle, 0.0, false); }

  // M = Rz(a) Rx(alpha_a) Rz(b) Rx(alpha_b) Rz(c) from its columns 0 and 2 (ik_arm_angle.cpp
  // solve_euler): the first solution (sin b >= 0) by cos and sin of a and b and the angle c; at
  // sin b below kWristSingularSine a is the free 0 and b is 0 or pi.
  struct Euler {
    B cos_a, sin_a, cos_b, sin_b, c;
    Mask singular;
  };
  static Euler euler(const V3& m0, const V3& m2, int alpha_a, int alpha_b, double sign, const ArmAngleSetup& t) {
    const double sb = t.sign_alpha[alpha_b];
    Euler e;
    const B cos_b = K::clamp_unit(B(-sign) * m2.z);
    const B sin_b = xsimd::sqrt(m2.x * m2.x + m2.y * m2.y);
    e.singular = sin_b < B(kWristSingularSine);
    const B inv = B(sb) / sin_b;  // infinite where singular: the selects take over
    e.cos_a = xsimd::select(e.singular, B(1.), m2.x * inv);
    e.sin_a = xsimd::select(e.singular, B(0.), m2.y * inv);
    e.cos_b = xsimd::select(e.singular, xsimd::select(cos_b >= B(0.), B(1.), B(-1.)), cos_b);
    e.sin_b = xsimd::select(e.singular, B(0.), sin_b);
    // c from the whole of M: Rz(c) e_x = (Rz(a) Rx(alpha_a) Rz(b) Rx(alpha_b))^T m0.
    const B v1x = e.cos_a * m0.x + e.sin_a * m0.y, v1y = e.cos_a * m0.y - e.sin_a * m0.x;
    const B v2y = B(t.cos_alpha[alpha_a]) * v1y + B(t.sin_alpha[alpha_a]) * m0.z;
    const B v2z = B(t.cos_alpha[alpha_a]) * m0.z - B(t.sin_alpha[alpha_a]) * v1y;
    const B v3x = e.cos_b * v1x + e.sin_b * v2y, v3y = e.cos_b * v2y - e.sin_b * v1x;
    const B rest10 = B(t.cos_alpha[alpha_b]) * v3y + B(t.sin_alpha[alpha_b]) * v2z;
    e.c = A::eval(rest10, v3x);
    return e;
  }
  // The angles a and b of the first solution.
  static B euler_a(const Euler& e) { return A::eval(e.sin_a, e.cos_a); }
  static B euler_b(const Euler& e) { return A::upper(e.sin_b, e.cos_b); }

  // Per elbow: what the arm angle does not change.
  struct Elbow {
    B cos4, sin4;
    V3 shoulder_x, shoulder_z;  // R_03^ref e_x and R_03^ref (0, sin alpha_3, cos alpha_3): M's columns at psi = 0
    M3 r04;                     // R_03^ref Rz(theta4) Rx(alpha_4)
    Mask roots;                 // the held theta7 has arm angles
    B cos_psi[2], sin_psi[2];   // the two roots: phi - delta, phi + delta
    Mask double_root;
  };
  // The branch pair of one elbow and root at an arm angle.
  struct AtPsi {
    Euler shoulder, wrist;
    B miss;          // the kept wrist branch's theta7 - the held one, wrapped
    Mask wrist_one;  // the kept wrist branch is the second
  };

  static AtPsi at_psi(const ArmAngleSetup& t, const V3& u, const Elbow& e, const V3 (&held)[2], const B& c,
                      const B& s) {
    AtPsi r;
    r.shoulder = euler(turn(u, c, s, e.shoulder_x), turn(u, c, s, e.shoulder_z), 0, 1, t.shoulder_sign, t);
    r.wrist = wrist_at(t, u, e, held, c, s);
    const B miss0 = P::template joint_angle<false>(r.wrist.c, t.theta7, false);
    const B miss1 =
        xsimd::select(r.wrist.singular, miss0, P::template joint_angle<false>(r.wrist.c + B(kPi), t.theta7, false));
    r.wrist_one = xsimd::abs(miss1) < xsimd::abs(miss0);
    r.miss = xsimd::select(r.wrist_one, miss1, miss0);
    return r;
  }
  // The wrist's Euler angles at an arm angle: M = R_04^T R_07 Rx(alpha_7)^T, R_04 = R(u, psi) R_04^ref.
  static Euler wrist_at(const ArmAngleSetup& t, const V3& u, const Elbow& e, const V3 (&held)[2], const B& c,
                        const B& s) {
    const B minus_s = -s;
    const V3 m0 = transposed_times(e.r04, turn(u, c, minus_s, held[0]));
    const V3 m2 = transposed_times(e.r04, turn(u, c, minus_s, held[1]));
    return euler(m0, m2, 4, 5, t.wrist_sign, t);
  }

  template <bool kReference, bool kShort>
  static Angle final_angle(const ValiditySetup& s, const B& theta, int j) {
    const JointRange& range = s.joint[j];
    const B q = P::template joint_angle<kShort>(theta, range.offset, j > 0);
    if constexpr (kReference) return P::nearest(q, range, s.reference[j]);
    if constexpr (kShort) return {q, Mask()};
    return {q, P::joint_ok(q, range)};
  }

  static void solve(const ValiditySetup& s, const B (&rp)[3][3], const B& cx, const B& cy, const B& cz, Out& out) {
    solve_dispatched<ArmAngleKernel>(s, rp, cx, cy, cz, out);
  }

  // rp: R' = R_06 Rx(alpha_6)^T per lane (its column 2 is w, the held frame 6's axis that axis 5
  // must meet at a right angle); (cx, cy, cz) the wrist centre W.
  template <bool kReference, bool kReversed, bool kShort>
  [[gnu::flatten]] static void solve_as(const ValiditySetup& s, const B (&rp)[3][3], const B& cx, const B& cy,
                                        const B& cz, Out& out) {
    const ArmAngleSetup& t = s.arm_angle;
    const B nan(std::numeric_limits<double>::quiet_NaN());
    out.valid = out.reachable = out.singular = B(0.);

    // 1. The shoulder-to-wrist vector and the elbow it fixes.
    const V3 x_sw = {cx, cy, cz - B(t.d1)};
    const B length = xsimd::sqrt(dot(x_sw, x_sw));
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

    // 2. The reference configuration: theta1 towards the wrist (0 on axis 1), theta2 from the
    // planar remainder, by cos and sin.
    const B rho = xsimd::sqrt(cx * cx + cy * cy);
    const Mask on_axis = rho < B(kShoulderSingularRadius);
    const B inv_rho = B(1.) / rho;
    const B c1 = xsimd::select(on_axis, B(1.), cx * inv_rho), s1 = xsimd::select(on_axis, B(0.), cy * inv_rho);
    // t = (Rz(t1) Rx(alpha_1))^T x_sw: its x and y.
    const B tx = c1 * cx + s1 * cy;
    const B ty = B(t.cos_alpha[0]) * (c1 * cy - s1 * cx) + B(t.sin_alpha[0]) * x_sw.z;
    const B inv_t = B(1.) / xsimd::sqrt(tx * tx + ty * ty);
    const B utx = tx * inv_t, uty = ty * inv_t;
    const M3 first = z_then_x(c1, s1, t.cos_alpha[0], t.sin_alpha[0]);
    const V3 held[2] = {{(rp[0][0] * B(t.held[0][0]) + rp[0][1] * B(t.held[1][0])) + rp[0][2] * B(t.held[2][0]),
                         (rp[1][0] * B(t.held[0][0]) + rp[1][1] * B(t.held[1][0])) + rp[1][2] * B(t.held[2][0]),
                         (rp[2][0] * B(t.held[0][0]) + rp[2][1] * B(t.held[1][0])) + rp[2][2] * B(t.held[2][0])},
                        {(rp[0][0] * B(t.held[0][2]) + rp[0][1] * B(t.held[1][2])) + rp[0][2] * B(t.held[2][2]),
                         (rp[1][0] * B(t.held[0][2]) + rp[1][1] * B(t.held[1][2])) + rp[1][2] * B(t.held[2][2]),
                         (rp[2][0] * B(t.held[0][2]) + rp[2][1] * B(t.held[1][2])) + rp[2][2] * B(t.held[2][2])}};
    const V3 w = {rp[0][2], rp[1][2], rp[2][2]};
    const Mask shoulder_flag_common = on_axis | on_shoulder;

    Elbow elbows[2];
#pragma GCC unroll 2
    for (int elbow = 0; elbow < 2; ++elbow) {
      Elbow& e = elbows[elbow];
      e.cos4 = c4;
      e.sin4 = elbow == 0 ? sin4 : -sin4;
      // The wrist in frame 2 (ik_arm_angle.cpp wrist_in_frame2), then in frame 1's turn by alpha_2.
      const B d5(t.d5);
      const B qx = e.sin4 * B(t.sin_alpha[3]) * d5, qy = -(e.cos4 * B(t.sin_alpha[3]) * d5);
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
      const M3 r03 = product(first, second);
      e.shoulder_x = r03.col(0);
      e.shoulder_z = times(r03, {B(0.), B(t.sin_alpha[2]), B(t.cos_alpha[2])});
      e.r04 = product(r03, z_then_x(e.cos4, e.sin4, t.cos_alpha[3], t.sin_alpha[3]));
      // 3. The arm angles at which axis 5, R(u, psi) z_ref, meets w at a right angle.
      const V3 z_ref = e.r04.col(2);
      const B along = dot(u, z_ref) * dot(u, w);
      const B a = dot(cross(u, z_ref), w), b = dot(z_ref, w) - along, c = along;
      const B r = xsimd::sqrt(a * a + b * b);
      e.roots = reachable & (r > B(0.)) & (xsimd::abs(c) <= r * B(1 + kReachTolerance));
      const B inv_r = B(1.) / r;
      const B cos_delta = K::clamp_unit(-c * inv_r);
      const B sin_delta = xsimd::sqrt(xsimd::max(B(0.), (B(1.) - cos_delta) * (B(1.) + cos_delta)));
      e.double_root = sin_delta < B(kWristSingularSine);
      const B cos_phi = b * inv_r, sin_phi = a * inv_r;
      e.cos_psi[0] = cos_phi * cos_delta + sin_phi * sin_delta,
      e.sin_psi[0] = sin_phi * cos_delta - cos_phi * sin_delta;
      e.cos_psi[1] = cos_phi * cos_delta - sin_phi * sin_delta,
      e.sin_psi[1] = sin_phi * cos_delta + cos_phi * sin_delta;
    }

    // 4. Per elbow and root: the branches at that arm angle, refined where the held theta7 is missed.
    const B cos_step(std::cos(kArmAngleSecantStep)), sin_step(std::sin(kArmAngleSecantStep));
    AtPsi found[4];
#pragma GCC unroll 4
    for (int pair = 0; pair < 4; ++pair) {
      const int elbow = pair / 2, root = pair % 2;
      const Elbow& e = elbows[elbow];
      B cp = e.cos_psi[root], sp = e.sin_psi[root];
      AtPsi at = at_psi(t, u, e, held, cp, sp);
      Mask active = e.roots;
      for (int step = 0; step < kArmAngleHeldRefinements; ++step) {
        const B size = xsimd::abs(at.miss);
        const Mask need = active & (size > B(kArmAngleHeldMet)) & (size < B(kArmAngleHeldMiss));
        if (!xsimd::any(need)) break;
        const Euler ahead = wrist_at(t, u, e, held, cp * cos_step - sp * sin_step, sp * cos_step + cp * sin_step);
        const B slope = wrap(ahead.c - at.wrist.c) / B(kArmAngleSecantStep);
        active = need & (xsimd::abs(slope) > B(0.));
        const B move = xsimd::select(active, -at.miss / slope, B(0.));
        const auto [sin_move, cos_move] = xsimd::sincos(move);
        const B next_c = cp * cos_move - sp * sin_move, next_s = sp * cos_move + cp * sin_move;
        cp = xsimd::select(active, next_c, cp), sp = xsimd::select(active, next_s, sp);
        const AtPsi next = at_psi(t, u, e, held, cp, sp);
        at = select_at(active, next, at);
      }
      found[pair] = at;
    }

    // 5. The angles, flags and limit tests per branch, b = 4 shoulder + 2 elbow + root.
#pragma GCC unroll 4
    for (int pair = 0; pair < 4; ++pair) {
      const int elbow = pair / 2;
      const Elbow& e = elbows[elbow];
      const AtPsi& at = found[pair];
      const Mask slot = e.roots & (xsimd::abs(at.miss) < B(kArmAngleHeldMiss));
      const bool all_slot = xsimd::all(slot);
      const std::uint64_t pair_bytes = 0x0000000100000001ull << (8 * pair);  // both shoulders
      out.reachable = M::or_where(slot, out.reachable, pair_bytes);
      out.singular = M::or_where(slot & (shoulder_flag_common | at.shoulder.singular), out.singular,
                                 kShoulderSingularFlag * pair_bytes);
      out.singular = M::or_where(slot & elbow_singular, out.singular, kElbowSingularFlag * pair_bytes);
      out.singular =
          M::or_where(slot & (at.wrist.singular | e.double_root), out.singular, kWristSingularFlag * pair_bytes);
      const B sa = euler_a(at.shoulder), sb = euler_b(at.shoulder);
      const B wa0 = euler_a(at.wrist), wb0 = euler_b(at.wrist);
      const B wa = xsimd::select(at.wrist_one, wa0 + B(kPi), wa0), wb = xsimd::select(at.wrist_one, -wb0, wb0);
      const B th4 = elbow == 0 ? theta4 : -theta4;
      const Angle q4 = final_angle<kReference, kShort>(s, th4, 3), q5 = final_angle<kReference, kShort>(s, wa, 4),
                  q6 = final_angle<kReference, kShort>(s, wb, 5);
      const Mask arm_ok = P::template within_limits<kReference, kShort>(
          s,
          P::template within_limits<kReference, kShort>(
              s, P::template within_limits<kReference, kShort>(s, slot, q4, 3), q5, 4),
          q6, 5);
#pragma GCC unroll 2
      for (int shoulder = 0; shoulder < 2; ++shoulder) {
        const int b = 4 * shoulder + pair;
        const Mask& single = at.shoulder.singular;
        const B th1 = shoulder == 0 ? sa : xsimd::select(single, sa, sa + B(kPi));
        const B th2 = shoulder == 0 ? sb : xsimd::select(single, sb, -sb);
        const B th3 = shoulder == 0 ? at.shoulder.c : xsimd::select(single, at.shoulder.c, at.shoulder.c + B(kPi));
        const Angle q1 = final_angle<kReference, kShort>(s, th1, 0), q2 = final_angle<kReference, kShort>(s, th2, 1),
                    q3 = final_angle<kReference, kShort>(s, th3, 2);
        const B angles[6] = {q1.q, q2.q, q3.q, q4.q, q5.q, q6.q};
#pragma GCC unroll 6
        for (int j = 0; j < 6; ++j) {
          B user = P::template user_angle<kReference, kReversed>(s, angles[j], j);
          if constexpr (!kReference)
            if (s.joint[j].lifts) user = P::in_limit_equivalent(s, user, j);
          out.q[b][j] = all_slot ? user : xsimd::select(slot, user, nan);
        }
        const Mask valid = P::template within_limits<kReference, kShort>(
            s,
            P::template within_limits<kReference, kShort>(
                s, P::template within_limits<kReference, kShort>(s, arm_ok, q1, 0), q2, 1),
            q3, 2);
        out.valid = M::or_where(valid, out.valid, 1ull << (8 * b));
      }
    }
  }

  static Euler select_euler(const Mask& m, const Euler& a, const Euler& b) {
    return {xsimd::select(m, a.cos_a, b.cos_a), xsimd::select(m, a.sin_a, b.sin_a),
            xsimd::select(m, a.cos_b, b.cos_b), xsimd::select(m, a.sin_b, b.sin_b),
            xsimd::select(m, a.c, b.c),         (m & a.singular) | ((!m) & b.singular)};
  }
  static AtPsi select_at(const Mask& m, const AtPsi& a, const AtPsi& b) {
    return {select_euler(m, a.shoulder, b.shoulder), select_euler(m, a.wrist, b.wrist),
            xsimd::select(m, a.miss, b.miss), (m & a.wrist_one) | ((!m) & b.wrist_one)};
  }

  static std::size_t run_poses(const ValiditySetup& s, const double* poses, std::size_t n, const PoseOutput& out) {
    return P::template run_poses_with<ArmAngleKernel>(s, poses, n, out);
  }
  static std::size_t run_rotations(const ValiditySetup& s, const double* rotations, const double* positions,
                                   std::size_t n, const PoseOutput& out) {
    return P::template run_rotations_with<ArmAngleKernel>(s, rotations, positions, n, out);
  }
  static std::size_t run_positions(const ValiditySetup& s, const double* positions, std::size_t n,
                                   const PoseOutput& out) {
    return P::template run_positions_with<ArmAngleKernel>(s, positions, n, out);
  }
};

}  // namespace
}  // namespace bezga::simd
