#pragma once
// The SIMD kernel behind branch_angles() (ik.hpp): the validity kernel's closed form
// (ik_kernel.hpp) carried through to all six joint angles of all eight branches, for the
// executable objective's continuity walk. Same formulas as solve_ik() without a reference;
// the angles agree with it to a few ulps (xsimd's atan2/asin/sincos are not std's), the
// validity and singularity flags except where such ulps cross a threshold.
// Output per point i: q[(8 i + b) * 6 + j] wrapped to (-pi, pi] (NaN where branch b is out of
// reach), valid[8 i + b] 0/1, singular[8 i + b] (ik.hpp flags).
#include "ik_kernel.hpp"

namespace bezga::simd {

std::size_t branch_angles_sse2(const ValiditySetup& setup, const double* positions, std::size_t n, double* q,
                               std::uint8_t* valid, std::uint8_t* singular);
std::size_t branch_angles_avx2(const ValiditySetup& setup, const double* positions, std::size_t n, double* q,
                               std::uint8_t* valid, std::uint8_t* singular);
std::size_t branch_angles_avx512(const ValiditySetup& setup, const double* positions, std::size_t n, double* q,
                                 std::uint8_t* valid, std::uint8_t* singular);
std::size_t branch_angles_native(const ValiditySetup& setup, const double* positions, std::size_t n, double* q,
                                 std::uint8_t* valid, std::uint8_t* singular);


namespace {

template <class Arch>
struct AnglesKernel {
  using K = ValidityKernel<Arch>;
  using B = typename K::B;
  using Mask = typename K::Mask;
  using Column = typename K::Column;
  static constexpr std::size_t kLanes = K::kLanes;

  // wrap_angle(theta - offset): into (-pi, pi].
  static B joint_angle(const B& theta, double offset) {
    const B q = theta - B(offset);
    const B y = xsimd::fnma(xsimd::nearbyint(q * B(1.0 / kTwoPi)), B(kTwoPi), q);
    return xsimd::select(y <= B(-kPi), y + B(kTwoPi), y);
  }

  struct Out {
    B q[8][6];
    Mask valid[8];
    B singular[8];  // flag values as doubles
  };

  static void solve(const ValiditySetup& s, const B& cx, const B& cy, const B& cz, Out& out) {
    const JointRange* joint = s.joint;
    const B nan(std::numeric_limits<double>::quiet_NaN());
    const B finite_max(std::numeric_limits<double>::max());
    const Mask finite = (xsimd::abs(cx) <= finite_max) & (xsimd::abs(cy) <= finite_max) & (xsimd::abs(cz) <= finite_max);
    const B k(s.lateral);
    const B rho2 = cx * cx + cy * cy;
    const Mask in_cylinder = finite & !(rho2 < B(s.lateral * s.lateral - kReachTolerance));
    const B rho = xsimd::sqrt(rho2);
    const Mask shoulder_singular = rho < B(kShoulderSingularRadius);
    const B beta = K::atan2(cy, cx);
    const B sin_delta = K::clamp_unit(k / rho);
    const B delta = xsimd::asin(sin_delta);
    const B theta1[2] = {xsimd::select(shoulder_singular, B(s.singular_theta1[0]), beta + delta),
                         xsimd::select(shoulder_singular, B(s.singular_theta1[1]), (beta + B(kPi)) - delta)};
    const B y = B(s.sigma1) * (cz - B(s.d1));
    const B shoulder_flag = xsimd::select(shoulder_singular, B(2.), B(0.));

    for (int shoulder = 0; shoulder < 2; ++shoulder) {
      const B t1 = theta1[shoulder];
      const auto sc1 = xsimd::sincos(t1);
      const B s1 = sc1.first, c1 = sc1.second;
      const B x = (c1 * cx + s1 * cy) - B(s.a1);
      const B cos_gamma = (((x * x + y * y) - B(s.a2_squared)) - B(s.forearm_squared)) / B(s.cos_gamma_denominator);
      const Mask reachable = in_cylinder & !(xsimd::abs(cos_gamma) > B(1.0 + kReachTolerance));
      const B cg = K::clamp_unit(cos_gamma);
      const B sin_abs = xsimd::sqrt(xsimd::max(B(0.), B(1.) - cg * cg));
      const Mask on_shoulder = xsimd::sqrt(x * x + y * y) < B(kShoulderSingularRadius);
      const B elbow_flag = xsimd::select((sin_abs < B(kElbowSingularSine)) | on_shoulder, B(4.), B(0.));
      const double up_sign = -s.sigma1 * (shoulder == 0 ? 1.0 : -1.0);
      const B sg_up = B(up_sign) * sin_abs;
      const B gamma_up = K::atan2(sg_up, cg);
      const B elbow_up = K::atan2(B(s.forearm) * sg_up, B(s.a2) + B(s.forearm) * cg);
      const B to_wrist = K::atan2(y, x);
      const Column n[3] = {K::shoulder_column(s, 0, c1, s1), K::shoulder_column(s, 1, c1, s1),
                           K::shoulder_column(s, 2, c1, s1)};
      const B q1 = joint_angle(t1, joint[0].offset);

      for (int elbow = 0; elbow < 2; ++elbow) {
        const B gamma = elbow == 0 ? gamma_up : -gamma_up;
        const B t3 = gamma - B(s.forearm_angle);
        const B t2 = xsimd::select(on_shoulder, B(joint[1].offset), to_wrist - (elbow == 0 ? elbow_up : -elbow_up));
        const auto sc23 = xsimd::sincos(t2 + t3);
        const B c23 = sc23.second, s23 = sc23.first;
        // The wrist, as ValidityKernel::wrist but keeping the angles.
        const Column m2 = K::m_column(s, n[2], c23, s23);
        const B c5 = K::clamp_unit(B(-s.sigma4 * s.sigma5) * m2.z);
        const B sin5 = xsimd::sqrt(m2.x * m2.x + m2.y * m2.y);
        const Mask wrist_singular = sin5 < B(kWristSingularSine);
        const B t5 = K::atan2(sin5, c5);
        const B t5_singular = xsimd::select(c5 >= B(0.), B(0.), B(kPi));
        const B t4 = K::atan2(B(s.sigma5) * m2.y, B(s.sigma5) * m2.x);
        const Column m0 = K::m_column(s, n[0], c23, s23);
        const Column m1 = K::m_column(s, n[1], c23, s23);
        const B t6 = K::atan2(B(-s.sigma4) * m1.z, B(s.sigma4) * m0.z);
        const B t6_singular = xsimd::any(wrist_singular) ? K::singular_theta6(s, m0, c5) : B(0.);
        const B q2 = joint_angle(t2, joint[1].offset), q3 = joint_angle(t3, joint[2].offset);
        const Mask arm = reachable & K::within(t1, joint[0]) & K::within(t2, joint[1]) & K::within(t3, joint[2]);
        const B wrist_flag = xsimd::select(wrist_singular, B(1.), B(0.));
        for (int wrist = 0; wrist < 2; ++wrist) {
          const int b = 4 * shoulder + 2 * elbow + wrist;
          const B th4 = xsimd::select(wrist_singular, B(s.singular_theta4), wrist == 0 ? t4 : t4 + B(kPi));
          const B th5 = xsimd::select(wrist_singular, t5_singular, wrist == 0 ? t5 : -t5);
          const B th6 = xsimd::select(wrist_singular, t6_singular, wrist == 0 ? t6 : t6 + B(kPi));
          const B angles[6] = {q1, q2, q3, joint_angle(th4, joint[3].offset), joint_angle(th5, joint[4].offset),
                               joint_angle(th6, joint[5].offset)};
          for (int j = 0; j < 6; ++j) out.q[b][j] = xsimd::select(reachable, angles[j], nan);
          out.valid[b] = arm & K::within(th4, joint[3]) & K::within(th5, joint[4]) & K::within(th6, joint[5]);
          out.singular[b] = xsimd::select(reachable, shoulder_flag + elbow_flag + wrist_flag, B(0.));
        }
      }
    }
  }

  static std::size_t run(const ValiditySetup& s, const double* positions, std::size_t n, double* q, std::uint8_t* valid,
                         std::uint8_t* singular) {
    const std::size_t whole = n - n % kLanes;
    const B w0(s.wrist_offset[0]), w1(s.wrist_offset[1]), w2(s.wrist_offset[2]);
    alignas(64) double px[kLanes], py[kLanes], pz[kLanes], lane[kLanes];
    Out out;
    for (std::size_t i = 0; i < whole; i += kLanes) {
      const double* p = positions + 3 * i;
      for (std::size_t l = 0; l < kLanes; ++l) px[l] = p[3 * l], py[l] = p[3 * l + 1], pz[l] = p[3 * l + 2];
      solve(s, B::load_aligned(px) - w0, B::load_aligned(py) - w1, B::load_aligned(pz) - w2, out);
      for (int b = 0; b < 8; ++b) {
        for (int j = 0; j < 6; ++j) {
          out.q[b][j].store_aligned(lane);
          for (std::size_t l = 0; l < kLanes; ++l) q[((i + l) * 8 + b) * 6 + j] = lane[l];
        }
        xsimd::select(out.valid[b], B(1.), B(0.)).store_aligned(lane);
        for (std::size_t l = 0; l < kLanes; ++l) valid[(i + l) * 8 + b] = static_cast<std::uint8_t>(lane[l]);
        out.singular[b].store_aligned(lane);
        for (std::size_t l = 0; l < kLanes; ++l) singular[(i + l) * 8 + b] = static_cast<std::uint8_t>(lane[l]);
      }
    }
    return whole;
  }
};

}  // namespace
}  // namespace bezga::simd
