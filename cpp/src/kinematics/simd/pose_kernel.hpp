#pragma once
// The general-pose SIMD kernel: solve_ik() (ik.cpp) for a batch of poses, every lane with its
// own rotation, all eight branches with their angles, validity, reachability and singularity
// flags, with or without a reference. It is built from the validity kernel's pieces
// (ik_kernel.hpp: the columns of M, the singular theta6) and the kernels' atan2 (atan2.hpp), so
// there is one closed form over xsimd lanes; the fixed-rotation entry (branch_angles, the
// executable objective) is this kernel with the rotation broadcast to every lane.
//
// It solves the canonical arm (robot.hpp): the caller (ik_batch.cpp) hands it canonical
// flange poses and a canonical reference; limits and tests are canonical too. The angles it
// writes are the user's (each joint's sign applied, user_angle), so no pass over the
// 8 x 6 angles of a pose follows.
//
// Agreement with solve_ik: the same formulas in the same order, theta6 fitted to the whole of
// M as there, the same thresholds (the wrist's is the elbow's at an elbow singularity), the
// reference's free angles and Robot::nearest_alternative / joint_within_limits per joint. The
// differences: cos and sin of theta1 by the angle-sum rule (as the validity kernel), delta by an
// atan2 where solve_ik takes an asin, M with R' multiplied in a different order, the kernels'
// atan2 (3 ulps) for std's; together a few ulps on well-conditioned angles (more where the pose
// is near a singularity, as for any closed form), and a decision differs only where such ulps
// cross a limit edge or a threshold.
//
// Work per pose: 1 + 1 atan2 for theta1, per shoulder 3 (gamma, the elbow angle, the wrist-centre
// direction), per shoulder-elbow pair 3 (theta4, theta5, theta6): 20 atan2 (two divisions and
// about 30 operations each), no other transcendental (cos and sin of theta2 + theta3 come from
// the unit vectors the shoulder already has, cos_sin_theta23); 16 sqrt and 9 more divisions;
// 34 wraps and 36 limit tests (short forms where ValiditySetup::short_forms: most presets) or,
// with a reference, 34 nearest-alternative roundings. The instructions a pose takes, counted by
// bench/tools/step_count.c, are in bench/RESULTS.md, "General-pose IK and FK". Lanes move in and out
// through in-register transposes, and the angles leave by whole 64-byte lines (transpose.hpp). With or without a
// reference, reversed joints and the short forms are template parameters (solve_as), decided once per block.
#include <limits>

#include "atan2.hpp"
#include "ik_kernel.hpp"
#include "masked.hpp"
#include "transpose.hpp"

namespace bezga::simd {

constexpr double kRotationToleranceKernel = 1e-6;  // robot.hpp kRotationTolerance

// A kernel's solve for one block of lanes: its solve_as<kReference, kReversed, kShort> with the
// three choices (a reference, reversed joints, the short forms) made once per block, the same for
// every kernel (this one, three_parallel_kernel.hpp, arm_angle_kernel.hpp, panda_kernel.hpp).
template <class Kernel, bool kReference, bool kShort, class B, class Out>
void solve_reversed_or_not(const ValiditySetup& s, bool reversed, const B (&rp)[3][3], const B& cx, const B& cy,
                           const B& cz, Out& out) {
  reversed ? Kernel::template solve_as<kReference, true, kShort>(s, rp, cx, cy, cz, out)
           : Kernel::template solve_as<kReference, false, kShort>(s, rp, cx, cy, cz, out);
}
template <class Kernel, class B, class Out>
void solve_dispatched(const ValiditySetup& s, const B (&rp)[3][3], const B& cx, const B& cy, const B& cz, Out& out) {
  bool reversed = false;
  for (const JointRange& joint : s.joint) reversed = reversed || joint.sign < 0;
  if (s.has_reference)
    s.short_forms ? solve_reversed_or_not<Kernel, true, true>(s, reversed, rp, cx, cy, cz, out)
                  : solve_reversed_or_not<Kernel, true, false>(s, reversed, rp, cx, cy, cz, out);
  else
    s.short_forms ? solve_reversed_or_not<Kernel, false, true>(s, reversed, rp, cx, cy, cz, out)
                  : solve_reversed_or_not<Kernel, false, false>(s, reversed, rp, cx, cy, cz, out);
}

namespace {

template <class Arch>
struct PoseKernel {
  using K = ValidityKernel<Arch>;
  using A = Atan2<Arch>;
  using M = Masked<Arch>;
  using B = typename K::B;
  using Mask = typename K::Mask;
  using Column = typename K::Column;
  static constexpr std::size_t kLanes = K::kLanes;

  // The flags travel as bytes already: byte b of each lane (a double's bit pattern, never used as a
  // number) is branch b's flag, so store() writes them as they are.
  struct Out {
    B q[8][6];
    B valid, reachable, singular;
  };

  // A::upper(y, x) with std::atan2's 0 at (0, 0), where A's gives NaN (elbow_up meets it when
  // a2 = L3 and the elbow is folded).
  static B upper_at_origin_zero(const B& y, const B& x) {
    return xsimd::select((y == B(0.)) & (x == B(0.)), B(0.), A::upper(y, x));
  }

  // wrap_angle(theta - offset): into (-pi, pi] (std::remainder's rounding of the quotient).
  // kShort (the setup's short_forms) and bounded (|theta| <= 2 pi: joints 2-6, whose angles are
  // sums of two atan2 or of one and a constant within pi, or the reference's free angles, wrap +
  // offset): with |offset| <= pi q lies within 3 pi, and one turn off or on brings it home;
  // q -+ 2 pi is exact there (Sterbenz's lemma), so this is std::remainder's exact answer, in four
  // operations instead of six.
  template <bool kShort>
  static B joint_angle(const B& theta, double offset, bool bounded) {
    const B q = theta - B(offset);
    if (kShort && bounded) {
      const B down = M::add_where(q > B(kPi), q, -kTwoPi);
      return M::add_where(down <= B(-kPi), down, kTwoPi);
    }
    const B y = xsimd::fnma(xsimd::nearbyint(q * B(1.0 / kTwoPi)), B(kTwoPi), q);
    return M::add_where(y <= B(-kPi), y, kTwoPi);
  }

  // A joint's final angle and whether it is within limits.
  struct Angle {
    B q;
    Mask ok;
  };

  // Robot::nearest_alternative for one joint (q finite or NaN; NaN stays NaN), and whether an
  // alternative lies within limits (Robot::joint_within_limits of it, but for an ulp at an
  // edge). The turns are counted with a product by 1/(2 pi) where the scalar code divides: a
  // division per joint and branch would cost more than all the atan2 calls together (vdivpd),
  // and the two differ only when an angle lies within an ulp of a limit edge (or halfway between
  // two turns).
  static Angle nearest(const B& q, const JointRange& range, double reference) {
    const B turn(1.0 / kTwoPi);
    const B k_min = xsimd::ceil((B(range.lower) - q) * turn);
    const B k_max = xsimd::floor((B(range.upper) - q) * turn);
    const B k = xsimd::min(k_max, xsimd::max(k_min, xsimd::round((B(reference) - q) * turn)));
    const Mask inside = k_min <= k_max;  // also for a full turn: false only for NaN
    return {xsimd::select(inside, q + B(kTwoPi) * k, q), inside};
  }

  // Robot::joint_within_limits for q from joint_angle, in (-pi, pi + a few ulps]: in range as it
  // is, or its lift to the lower edge is (the turns counted as in nearest()).
  static Mask joint_ok(const B& q, const JointRange& range) {
    if (range.full_turn) return q == q;  // every finite angle
    const B lo(range.lower), hi(range.upper);
    const B lifted = q + B(kTwoPi) * xsimd::ceil((lo - q) * B(1.0 / kTwoPi));
    return ((q >= lo) & (q <= hi)) | (lifted <= hi);
  }

  // The final angle of joint j; ok (within limits) where the kernel does not test it later in
  // within_limits.
  template <bool kReference, bool kShort>
  static Angle final_angle(const ValiditySetup& s, const B& theta, int j) {
    const JointRange& range = s.joint[j];
    const B q = joint_angle<kShort>(theta, range.offset, j > 0);
    if constexpr (kReference) return nearest(q, range, s.reference[j]);
    if constexpr (kShort) return {q, Mask()};
    return {q, joint_ok(q, range)};
  }

  // mask & (joint j's angle a within limits). kShort without a reference: no lift to another turn
  // can help (ValiditySetup::short_forms), so it is two compares under the mask with the range (a
  // full turn's infinite; a NaN angle, of an unreachable branch, fails, and is masked anyway).
  template <bool kReference, bool kShort>
  static Mask within_limits(const ValiditySetup& s, const Mask& mask, const Angle& a, int j) {
    if constexpr (kShort && !kReference) return M::in_range(mask, a.q, s.joint[j].short_lower, s.joint[j].short_upper);
    return mask & a.ok;
  }

  // The user's angle from the canonical one q (Robot::from_canonical), as solve_ik returns it:
  // a reversed joint's angle changes sign. Without a reference solve_ik wraps sign (theta -
  // offset) into (-pi, pi]; q is joint_angle's, in (-pi, pi + a few ulps], so -q lies in
  // [-pi - ulps, pi), where that wrap is "at or below -pi: + 2 pi" (exact there, by Sterbenz's
  // lemma; above -pi std::remainder leaves it as it is). With a reference q is the alternative
  // nearest the canonical reference within the canonical limits, the mirror image of
  // Robot::nearest_alternative in the user's terms: negated only. NaN stays NaN.
  // kReversed: some joint of the robot is reversed. Then every joint takes the branch-free form
  // (q times its sign is exact, and q from joint_angle lies above -pi, so for a joint that is not
  // reversed the wrap changes nothing).
  template <bool kReference, bool kReversed>
  static B user_angle(const ValiditySetup& s, const B& q, int j) {
    if constexpr (!kReversed) return q;
    const B v = q * B(s.joint[j].sign);
    if constexpr (kReference) return v;
    return M::add_where(v <= B(-kPi), v, kTwoPi);
  }

  // Without a reference, the user's angle v (user_angle) as it is within the joint's range, else
  // its 2 pi equivalent inside nearest it, as ik.cpp's in_limit_equivalent (the turns counted as
  // in nearest()); an angle with none, or NaN, stays as it is. Called for the joints whose range
  // lets an angle move (JointRange::lifts).
  static B in_limit_equivalent(const ValiditySetup& s, const B& v, int j) {
    const JointRange& range = s.joint[j];
    const double lo = range.sign > 0 ? range.lower : -range.upper, hi = range.sign > 0 ? range.upper : -range.lower;
    const Mask below = v < B(lo), outside = below | (v > B(hi));
    if (!xsimd::any(outside)) return v;
    const B turn(1.0 / kTwoPi);
    const B k = xsimd::select(below, xsimd::ceil((B(lo) - v) * turn), xsimd::floor((B(hi) - v) * turn));
    const B moved = v + B(kTwoPi) * k;
    return xsimd::select(outside & (moved >= B(lo)) & (moved <= B(hi)), moved, v);
  }

  // rp: R' = R Rx(alpha6)^T per lane; (cx, cy, cz) the wrist centre.
  // cos and sin of theta2 + theta3 for elbow up [0] and down [1], without a sincos: the angle is
  // to_wrist -+ elbow_up +- gamma_up - forearm_angle, and each of those is known by its cos and sin:
  // (x, y) / |(x, y)|, (a2 + L3 cos gamma, L3 sin gamma) normalised, (cos gamma, sin gamma), and the
  // constant. With P = e^(i (to_wrist - forearm_angle)) and Q = e^(i (gamma_up - elbow_up)), elbow
  // up is P Q and elbow down P conj(Q). Where the wrist centre sits on joint 2's axis theta2 is the
  // setup's, and the angle is (singular_theta2 - forearm_angle) +- gamma_up. Two divisions and a
  // square root per shoulder in place of two sincos (their share: bench/RESULTS.md, "General-pose IK and FK").
  static void cos_sin_theta23(const ValiditySetup& s, const B& x, const B& y, const B& to_wrist_distance, const B& cg,
                              const B& sg_up, const Mask& on_shoulder, B (&cos23)[2], B (&sin23)[2]) {
    const B inv_r = B(1.) / to_wrist_distance;  // infinite on the axis, where the select below takes over
    const B ax = x * inv_r, ay = y * inv_r;
    // (a2 + L3 cos gamma, L3 sin gamma) is (0, 0) when a2 = L3 and the elbow is folded: there
    // elbow_up is atan2(0, 0) = 0, so its unit vector is (1, 0).
    const B ex = B(s.a2) + B(s.forearm) * cg, ey = B(s.forearm) * sg_up;
    const B e2 = ex * ex + ey * ey;
    const Mask zero_e = e2 == B(0.);
    const B inv_e = B(1.) / xsimd::sqrt(e2);
    const B ux = xsimd::select(zero_e, B(1.), ex * inv_e), uy = xsimd::select(zero_e, B(0.), ey * inv_e);
    const B cf(s.cos_forearm_angle), sf(s.sin_forearm_angle);
    const B px = ax * cf + ay * sf, py = ay * cf - ax * sf;
    const B qx = cg * ux + sg_up * uy, qy = sg_up * ux - cg * uy;
    const B sx(s.cos_singular_t23), sy(s.sin_singular_t23);
    cos23[0] = xsimd::select(on_shoulder, sx * cg - sy * sg_up, px * qx - py * qy);
    sin23[0] = xsimd::select(on_shoulder, sx * sg_up + sy * cg, px * qy + py * qx);
    cos23[1] = xsimd::select(on_shoulder, sx * cg + sy * sg_up, px * qx + py * qy);
    sin23[1] = xsimd::select(on_shoulder, sy * cg - sx * sg_up, py * qx - px * qy);
  }

  static void solve(const ValiditySetup& s, const B (&rp)[3][3], const B& cx, const B& cy, const B& cz, Out& out) {
    solve_dispatched<PoseKernel>(s, rp, cx, cy, cz, out);
  }

  // With or without a reference, with or without reversed joints, short forms or not: decided
  // once per block rather than per angle (a branch per angle cost instructions: bench/RESULTS.md).
  // Flattened: every helper inlined, whatever GCC's budget says (left to it, it put an atan2 or
  // cos_sin_theta23 out of line as the kernel grew, with arguments through memory).
  template <bool kReference, bool kReversed, bool kShort>
  [[gnu::flatten]] static void solve_as(const ValiditySetup& s, const B (&rp)[3][3], const B& cx, const B& cy,
                                        const B& cz, Out& out) {
    const B nan(std::numeric_limits<double>::quiet_NaN());
    const B bound(s.reach_bound);
    const Mask near = (xsimd::abs(cx) <= bound) & (xsimd::abs(cy) <= bound) & (xsimd::abs(cz) <= bound);
    const B k(s.lateral);
    const B rho2 = cx * cx + cy * cy;
    const Mask in_cylinder = near & !(rho2 < B(s.lateral * s.lateral - kReachTolerance));
    const B rho = xsimd::sqrt(rho2);
    const Mask shoulder_singular = rho < B(kShoulderSingularRadius);
    const B beta = A::eval(cy, cx);  // NaN at (0, 0): shoulder_singular takes over
    const B sin_delta = K::clamp_unit(k / rho);
    // delta = asin(sin_delta), from the cos_delta the angle-sum rule needs anyway: an atan2 costs
    // less than xsimd's asin.
    const B cos_delta = xsimd::sqrt(xsimd::max(B(0.), B(1.) - sin_delta * sin_delta));
    const B delta = A::eval(sin_delta, cos_delta);
    const B theta1[2] = {xsimd::select(shoulder_singular, B(s.singular_theta1[0]), beta + delta),
                         xsimd::select(shoulder_singular, B(s.singular_theta1[1]), (beta + B(kPi)) - delta)};
    // cos, sin of theta1 by the angle-sum rule, as the validity kernel.
    const B cos_beta = cx / rho, sin_beta = cy / rho;
    const B cos_theta1[2] = {
        xsimd::select(shoulder_singular, B(s.singular_cos1[0]), cos_beta * cos_delta - sin_beta * sin_delta),
        xsimd::select(shoulder_singular, B(s.singular_cos1[1]), -(cos_beta * cos_delta + sin_beta * sin_delta))};
    const B sin_theta1[2] = {
        xsimd::select(shoulder_singular, B(s.singular_sin1[0]), sin_beta * cos_delta + cos_beta * sin_delta),
        xsimd::select(shoulder_singular, B(s.singular_sin1[1]), cos_beta * sin_delta - sin_beta * cos_delta)};
    const B y = B(s.sigma1) * (cz - B(s.d1));
    out.valid = out.reachable = out.singular = B(0.);

    // Stage-major: each step runs for both shoulders (and then for the four shoulder-elbow pairs)
    // before the next, so independent chains sit side by side in the instruction stream, where the
    // out-of-order window can overlap them; branch by branch, one chain of dependent atan2s,
    // divisions and square roots filled the window (the gain: bench/RESULTS.md, "General-pose IK and FK").
    // The operations are the same, but GCC may fuse another product into an FMA, so an angle can
    // differ from the branch-major form's in its last bits (no flag did: 1 M poses each of three robots).
    // The loops are unrolled: left rolled, their indexing cost 25 instructions a pose.
    B x[2], cg[2], sin_abs[2], to_wrist_distance[2], sg_up[2], gamma_up[2], elbow_up[2], to_wrist[2];
    B wrist_singular_sine[2];
    Mask reachable[2], on_shoulder[2];
#pragma GCC unroll 8
    for (int sh = 0; sh < 2; ++sh) {
      x[sh] = (cos_theta1[sh] * cx + sin_theta1[sh] * cy) - B(s.a1);
      const B cos_gamma =
          (((x[sh] * x[sh] + y * y) - B(s.a2_squared)) - B(s.forearm_squared)) / B(s.cos_gamma_denominator);
      reachable[sh] = in_cylinder & !(xsimd::abs(cos_gamma) > B(1.0 + kReachTolerance));
      cg[sh] = K::clamp_unit(cos_gamma);
      to_wrist_distance[sh] = xsimd::sqrt(x[sh] * x[sh] + y * y);
    }
#pragma GCC unroll 8
    for (int sh = 0; sh < 2; ++sh) {
      sin_abs[sh] = xsimd::sqrt(xsimd::max(B(0.), B(1.) - cg[sh] * cg[sh]));
      const Mask elbow_singular = sin_abs[sh] < B(kElbowSingularSine);
      on_shoulder[sh] = to_wrist_distance[sh] < B(kShoulderSingularRadius);
      // Bytes 4 shoulder .. 4 shoulder + 3: this shoulder's branches.
      const std::uint64_t shoulder_bytes = 0x01010101ull << (32 * sh);
      out.reachable = M::or_where(reachable[sh], out.reachable, shoulder_bytes);
      out.singular =
          M::or_where(reachable[sh] & shoulder_singular, out.singular, kShoulderSingularFlag * shoulder_bytes);
      out.singular = M::or_where(reachable[sh] & (elbow_singular | on_shoulder[sh]), out.singular,
                                 kElbowSingularFlag * shoulder_bytes);
      wrist_singular_sine[sh] = xsimd::select(elbow_singular, B(kWristSingularSineAtElbow), B(kWristSingularSine));
      sg_up[sh] = B(up_sign(s, sh)) * sin_abs[sh];
    }
// atan2 is odd in y, and sg_up = up_sign sin_abs with sin_abs >= 0 (and forearm >= 0).
#pragma GCC unroll 8
    for (int sh = 0; sh < 2; ++sh)
      gamma_up[sh] = B(up_sign(s, sh)) * A::upper(sin_abs[sh], cg[sh]);  // (cg, sin_abs): a unit vector
#pragma GCC unroll 8
    for (int sh = 0; sh < 2; ++sh)
      elbow_up[sh] =
          B(up_sign(s, sh)) * upper_at_origin_zero(B(s.forearm) * sin_abs[sh], B(s.a2) + B(s.forearm) * cg[sh]);
#pragma GCC unroll 8
    for (int sh = 0; sh < 2; ++sh) to_wrist[sh] = A::eval(y, x[sh]);  // NaN at (0, 0): on_shoulder takes over
    B cos23[2][2], sin23[2][2];
    Column n0[2], n2[2];
#pragma GCC unroll 8
    for (int sh = 0; sh < 2; ++sh) {
      cos_sin_theta23(s, x[sh], y, to_wrist_distance[sh], cg[sh], sg_up[sh], on_shoulder[sh], cos23[sh], sin23[sh]);
      n0[sh] = K::shoulder_column(s, rp[0][0], rp[1][0], rp[2][0], cos_theta1[sh], sin_theta1[sh]);
      n2[sh] = K::shoulder_column(s, rp[0][2], rp[1][2], rp[2][2], cos_theta1[sh], sin_theta1[sh]);
    }

    // The four shoulder-elbow pairs, pair = 2 shoulder + elbow.
    B t2[4], t3[4], c5[4], sin5[4], t4[4], t5[4], t6[4];
    Column m0[4], m2[4];
    Mask wrist_singular[4];
#pragma GCC unroll 8
    for (int pair = 0; pair < 4; ++pair) {
      const int sh = pair / 2, elbow = pair % 2;
      const B gamma = elbow == 0 ? gamma_up[sh] : -gamma_up[sh];
      t3[pair] = gamma - B(s.forearm_angle);
      t2[pair] = xsimd::select(on_shoulder[sh], B(s.singular_theta2),
                               to_wrist[sh] - (elbow == 0 ? elbow_up[sh] : -elbow_up[sh]));
      m2[pair] = K::m_column(s, n2[sh], cos23[sh][elbow], sin23[sh][elbow]);
      m0[pair] = K::m_column(s, n0[sh], cos23[sh][elbow], sin23[sh][elbow]);
      c5[pair] = K::clamp_unit(B(-s.sigma4 * s.sigma5) * m2[pair].z);
      sin5[pair] = xsimd::sqrt(m2[pair].x * m2[pair].x + m2[pair].y * m2[pair].y);
      wrist_singular[pair] = sin5[pair] < wrist_singular_sine[sh];
    }
#pragma GCC unroll 8
    for (int pair = 0; pair < 4; ++pair)
      t5[pair] = A::upper(sin5[pair], c5[pair]);  // (c5, sin5 >= 0): a unit vector to rounding
#pragma GCC unroll 8
    for (int pair = 0; pair < 4; ++pair)  // NaN at (0, 0): wrist_singular
      t4[pair] = A::eval(B(s.sigma5) * m2[pair].y, B(s.sigma5) * m2[pair].x);
#pragma GCC unroll 8
    for (int pair = 0; pair < 4; ++pair) {
      // theta6 from the whole of M given theta4 and theta5, Rz(t6) = N^T M (ik.cpp), with
      // (cos4, sin4) = sigma5 (m2.x, m2.y) / sin5 and (cos5, sin5) = (c5, sin5) / p: both
      // arguments of the atan2 are taken times sin5 p > 0, which leaves the angle as it is and
      // takes the two divisions out (the divider is the kernel's second busiest unit).
      const Column& n = m0[pair];
      const B sigma5(s.sigma5), ca4(s.cos_alpha4), sa4(s.sin_alpha4);
      const B p = xsimd::sqrt(sin5[pair] * sin5[pair] + c5[pair] * c5[pair]);
      const B x1 = sigma5 * (m2[pair].x * n.x + m2[pair].y * n.y), y1 = sigma5 * (m2[pair].x * n.y - m2[pair].y * n.x);
      const B nz = sin5[pair] * n.z;
      const B y2 = ca4 * y1 + sa4 * nz, z2 = ca4 * nz - sa4 * y1;
      const B x3 = c5[pair] * x1 + sin5[pair] * y2, y3 = c5[pair] * y2 - sin5[pair] * x1;
      t6[pair] = A::eval(B(s.cos_alpha5) * y3 + B(s.sin_alpha5) * (p * z2), x3);  // cos, sin of theta6, scaled
    }

#pragma GCC unroll 8
    for (int sh = 0; sh < 2; ++sh) {
      const Angle q1 = final_angle<kReference, kShort>(s, theta1[sh], 0);
      // Unreachable lanes' angles are NaN; in most blocks every lane is reachable.
      const bool all_reachable = xsimd::all(reachable[sh]);
#pragma GCC unroll 8
      for (int elbow = 0; elbow < 2; ++elbow) {
        const int pair = 2 * sh + elbow;
        const B t5_singular = xsimd::select(c5[pair] >= B(0.), B(0.), B(kPi));
        const B t6_singular = xsimd::any(wrist_singular[pair]) ? K::singular_theta6(s, m0[pair], c5[pair]) : B(0.);
        const Angle q2 = final_angle<kReference, kShort>(s, t2[pair], 1),
                    q3 = final_angle<kReference, kShort>(s, t3[pair], 2);
        const Mask arm = within_limits<kReference, kShort>(
            s, within_limits<kReference, kShort>(s, within_limits<kReference, kShort>(s, reachable[sh], q1, 0), q2, 1),
            q3, 2);
        const std::uint64_t pair_bytes = 0x0101ull << (16 * pair);  // both wrists
        out.singular = M::or_where(reachable[sh] & wrist_singular[pair], out.singular, kWristSingularFlag * pair_bytes);
#pragma GCC unroll 8
        for (int wrist = 0; wrist < 2; ++wrist) {
          const int b = 2 * pair + wrist;
          const B th4 =
              xsimd::select(wrist_singular[pair], B(s.singular_theta4), wrist == 0 ? t4[pair] : t4[pair] + B(kPi));
          const B th5 = xsimd::select(wrist_singular[pair], t5_singular, wrist == 0 ? t5[pair] : -t5[pair]);
          const B th6 = xsimd::select(wrist_singular[pair], t6_singular, wrist == 0 ? t6[pair] : t6[pair] + B(kPi));
          const Angle q4 = final_angle<kReference, kShort>(s, th4, 3), q5 = final_angle<kReference, kShort>(s, th5, 4),
                      q6 = final_angle<kReference, kShort>(s, th6, 5);
          const B angles[6] = {q1.q, q2.q, q3.q, q4.q, q5.q, q6.q};
#pragma GCC unroll 8
          for (int j = 0; j < 6; ++j) {
            B user = user_angle<kReference, kReversed>(s, angles[j], j);
            if constexpr (!kReference)
              if (s.joint[j].lifts) user = in_limit_equivalent(s, user, j);
            out.q[b][j] = all_reachable ? user : xsimd::select(reachable[sh], user, nan);
          }
          const Mask valid = within_limits<kReference, kShort>(
              s, within_limits<kReference, kShort>(s, within_limits<kReference, kShort>(s, arm, q4, 3), q5, 4), q6, 5);
          out.valid = M::or_where(valid, out.valid, 1ull << (8 * b));
        }
      }
    }
  }

  // The elbow-up sign of a shoulder: -sigma1 for the first, +sigma1 for the second.
  static double up_sign(const ValiditySetup& s, int shoulder) { return -s.sigma1 * (shoulder == 0 ? 1.0 : -1.0); }

  // Lanes to the caller's arrays, pose-major: lane l's flags are its 8 bytes of Out's, in place
  // (little-endian: byte b is branch b); its angles are row l of the transposed o.q, and they go
  // out by whole lines where that pays (store_rows_by_lines: an output not on a 64-byte line, or
  // streamed).
  static void store(const Out& o, std::size_t i, const PoseOutput& out) {
    using Bytes = xsimd::batch<std::uint8_t, Arch>;
    if (out.q) {
      double* q = out.q + i * 48;
      if (rows_by_lines_pays<Arch>(q, out.stream)) {
        store_rows_by_lines<48>(&o.q[0][0], q, out.stream);
      } else {
        store_rows<Arch>(&o.q[0][0], 48, q, 48);
      }
    }
    xsimd::bitwise_cast<Bytes>(o.valid).store_unaligned(out.valid + 8 * i);
    if (out.reachable) xsimd::bitwise_cast<Bytes>(o.reachable).store_unaligned(out.reachable + 8 * i);
    if (out.singular) xsimd::bitwise_cast<Bytes>(o.singular).store_unaligned(out.singular + 8 * i);
  }

  // R' = R Rx(alpha6)^T and the wrist centre p - R tool_in_wrist, per lane.
  static void prepare(const ValiditySetup& s, const B (&r)[3][3], const B (&p)[3], B (&rp)[3][3], B (&c)[3]) {
    const B ca(s.cos_alpha6), sa(s.sin_alpha6);
    const B t0(s.tool_in_wrist[0]), t1(s.tool_in_wrist[1]), t2(s.tool_in_wrist[2]);
    for (int row = 0; row < 3; ++row) {
      rp[row][0] = r[row][0];
      rp[row][1] = r[row][1] * ca - r[row][2] * sa;
      rp[row][2] = r[row][1] * sa + r[row][2] * ca;
      c[row] = p[row] - ((r[row][0] * t0 + r[row][1] * t1) + r[row][2] * t2);
    }
  }

  // check_pose on lanes: finite, last row exactly (0 0 0 1), |R^T R - I| <= tolerance, det >= 0.
  static Mask pose_ok(const B (&v)[16]) {
    const B finite_max(std::numeric_limits<double>::max());
    Mask ok = (v[12] == B(0.)) & (v[13] == B(0.)) & (v[14] == B(0.)) & (v[15] == B(1.));
    // The translation must be finite; a rotation entry that is not (or is huge) makes its column's
    // squared norm below inf or NaN, which the orthonormality test refuses, as check_pose does.
    for (int k = 3; k < 12; k += 4) ok = ok & (xsimd::abs(v[k]) <= finite_max);
    const B tol(kRotationToleranceKernel);
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) {
        const B g = (v[a] * v[b] + v[4 + a] * v[4 + b]) + v[8 + a] * v[8 + b];
        ok = ok & (xsimd::abs(a == b ? g - B(1.) : g) <= tol);
      }
    const B det =
        v[0] * (v[5] * v[10] - v[6] * v[9]) - v[1] * (v[4] * v[10] - v[6] * v[8]) + v[2] * (v[4] * v[9] - v[5] * v[8]);
    return ok & (det >= B(0.));
  }

  static std::size_t run_poses(const ValiditySetup& s, const double* poses, std::size_t n, const PoseOutput& out) {
    return run_poses_with<PoseKernel>(s, poses, n, out);
  }
  static std::size_t run_rotations(const ValiditySetup& s, const double* rotations, const double* positions,
                                   std::size_t n, const PoseOutput& out) {
    return run_rotations_with<PoseKernel>(s, rotations, positions, n, out);
  }
  static std::size_t run_positions(const ValiditySetup& s, const double* positions, std::size_t n,
                                   const PoseOutput& out) {
    return run_positions_with<PoseKernel>(s, positions, n, out);
  }

  // The loops over lanes, for any closed form with this kernel's solve() signature and Out
  // (this one, and three_parallel_kernel.hpp's).
  template <class Solver>
  static std::size_t run_poses_with(const ValiditySetup& s, const double* poses, std::size_t n, const PoseOutput& out) {
    const std::size_t whole = n - n % kLanes;
    Out o;
    for (std::size_t i = 0; i < whole; i += kLanes) {
      B in[16];  // entry k of each lane's pose (row-major 4x4)
      load_rows<Arch>(poses + 16 * i, 16, 16, in);
      if (!xsimd::all(pose_ok(in))) {  // the caller finds and reports the bad pose
        if (out.stream) stream_fence();
        return i;
      }
      B r[3][3], t[3], rp[3][3], c[3];
      for (int row = 0; row < 3; ++row) {
        for (int col = 0; col < 3; ++col) r[row][col] = in[4 * row + col];
        t[row] = in[4 * row + 3];
      }
      prepare(s, r, t, rp, c);
      Solver::solve(s, rp, c[0], c[1], c[2], o);
      store(o, i, out);
    }
    if (out.stream) stream_fence();
    return whole;
  }

  template <class Solver>
  static std::size_t run_rotations_with(const ValiditySetup& s, const double* rotations, const double* positions,
                                        std::size_t n, const PoseOutput& out) {
    const std::size_t whole = n - n % kLanes;
    alignas(64) double in[12][kLanes];
    Out o;
    for (std::size_t i = 0; i < whole; i += kLanes) {
      for (std::size_t l = 0; l < kLanes; ++l) {
        for (int k = 0; k < 9; ++k) in[k][l] = rotations[9 * (i + l) + k];
        for (int k = 0; k < 3; ++k) in[9 + k][l] = positions[3 * (i + l) + k];
      }
      B r[3][3], t[3], rp[3][3], c[3];
      for (int row = 0; row < 3; ++row) {
        for (int col = 0; col < 3; ++col) r[row][col] = B::load_aligned(in[3 * row + col]);
        t[row] = B::load_aligned(in[9 + row]);
      }
      prepare(s, r, t, rp, c);
      Solver::solve(s, rp, c[0], c[1], c[2], o);
      store(o, i, out);
    }
    if (out.stream) stream_fence();
    return whole;
  }

  template <class Solver>
  static std::size_t run_positions_with(const ValiditySetup& s, const double* positions, std::size_t n,
                                        const PoseOutput& out) {
    const std::size_t whole = n - n % kLanes;
    const B w0(s.wrist_offset[0]), w1(s.wrist_offset[1]), w2(s.wrist_offset[2]);
    B rp[3][3];
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) rp[row][col] = B(s.r_prime[row][col]);
    alignas(64) double px[kLanes], py[kLanes], pz[kLanes];
    Out o;
    for (std::size_t i = 0; i < whole; i += kLanes) {
      const double* p = positions + 3 * i;
      for (std::size_t l = 0; l < kLanes; ++l) px[l] = p[3 * l], py[l] = p[3 * l + 1], pz[l] = p[3 * l + 2];
      Solver::solve(s, rp, B::load_aligned(px) - w0, B::load_aligned(py) - w1, B::load_aligned(pz) - w2, o);
      store(o, i, out);
    }
    if (out.stream) stream_fence();
    return whole;
  }
};

}  // namespace
}  // namespace bezga::simd
