// The constants the batch kernels are given, built once per call from the robot (and the
// rotation and reference, where there is one for all points).
#include "setup.hpp"

#include <cmath>
#include <limits>

#include "bezga/core/math.hpp"
#include "detail/rotations.hpp"

namespace bezga::simd {

using detail::rot_x;
using detail::rot_z;

ValiditySetup make_setup(const Robot& robot, const Eigen::Matrix3d& rotation, const double* reference) {
  const Robot::Geometry& g = robot.geometry();
  const DHTable& dh = robot.dh();
  const JointLimits& limits = robot.canonical_limits();  // the kernels solve the canonical arm
  ValiditySetup s{};
  // Reference angles in D-H terms, wrapped first as solve_ik does.
  double ref_theta[kJoints];
  for (int j = 0; j < kJoints; ++j) ref_theta[j] = wrap_angle(reference ? reference[j] : 0.0) + dh.offset[j];
  s.has_reference = reference != nullptr;
  for (int j = 0; j < kJoints; ++j) s.reference[j] = reference ? reference[j] : 0.0;
  for (int i = 0; i < 3; ++i) s.tool_in_wrist[i] = g.tool_in_wrist[i];
  s.cos_alpha4 = std::cos(dh.alpha[3]), s.sin_alpha4 = std::sin(dh.alpha[3]);
  s.cos_alpha5 = std::cos(dh.alpha[4]), s.sin_alpha5 = std::sin(dh.alpha[4]);
  s.cos_alpha6 = std::cos(dh.alpha[5]), s.sin_alpha6 = std::sin(dh.alpha[5]);
  s.singular_theta2 = ref_theta[1];
  const Eigen::Vector3d wrist_offset = rotation * g.tool_in_wrist;
  for (int i = 0; i < 3; ++i) s.wrist_offset[i] = wrist_offset[i];
  s.reach_bound = g.reach_bound;
  s.sigma1 = g.sigma1;
  s.lateral = g.sigma1 * g.lateral;
  s.a1 = g.a1;
  s.d1 = g.d1;
  s.a2 = g.a2;
  s.forearm = g.forearm;
  s.forearm_angle = g.forearm_angle;
  s.cos_forearm_angle = std::cos(g.forearm_angle), s.sin_forearm_angle = std::sin(g.forearm_angle);
  s.cos_singular_t23 = std::cos(s.singular_theta2 - g.forearm_angle);
  s.sin_singular_t23 = std::sin(s.singular_theta2 - g.forearm_angle);
  s.a2_squared = g.a2 * g.a2;
  s.forearm_squared = g.forearm * g.forearm;
  s.cos_gamma_denominator = 2 * g.a2 * g.forearm;
  s.singular_theta1[0] = ref_theta[0];
  s.singular_theta1[1] = ref_theta[0] + kPi;
  for (int i = 0; i < 2; ++i) {
    s.singular_cos1[i] = std::cos(s.singular_theta1[i]);
    s.singular_sin1[i] = std::sin(s.singular_theta1[i]);
  }

  const Eigen::Matrix3d r_prime = rotation * rot_x(dh.alpha[5]).transpose();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s.r_prime[r][c] = r_prime(r, c);
  s.cos_alpha1 = std::cos(dh.alpha[0]);
  s.sin_alpha1 = std::sin(dh.alpha[0]);
  s.cos_alpha3 = std::cos(dh.alpha[2]);
  s.sin_alpha3 = std::sin(dh.alpha[2]);
  s.sigma4 = g.sigma4;
  s.sigma5 = g.sigma5;

  s.singular_theta4 = ref_theta[3];
  for (int c5_sign = 0; c5_sign < 2; ++c5_sign) {
    const double t5 = c5_sign == 0 ? 0.0 : kPi;
    const Eigen::Matrix3d n0 = rot_x(dh.alpha[3]) * rot_z(t5) * rot_x(dh.alpha[4]);
    const Eigen::Matrix3d rows = n0.transpose() * rot_z(-ref_theta[3]);
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 3; ++c) s.singular_t6_rows[c5_sign][r][c] = rows(r, c);
  }

  s.short_forms = true;  // until a joint says otherwise
  for (int j = 0; j < kJoints; ++j) {
    JointRange& range = s.joint[j];
    range.offset = dh.offset[j];
    range.sign = robot.signs()[j];  // the pose kernel writes the user's angles
    range.lower = limits.lower[j] - kLimitTolerance;
    range.upper = limits.upper[j] + kLimitTolerance;
    // Robot::joint_within_limits then accepts every finite angle: its smallest alternative
    // at or above the lower edge is less than a turn (plus a few ulps) above it. The margin
    // kLimitTolerance dwarfs those ulps for limits of sane size.
    range.full_turn = range.upper - range.lower >= kTwoPi + kLimitTolerance && std::abs(range.lower) < 1e3 &&
                      std::abs(range.upper) < 1e3;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    range.short_lower = range.full_turn ? -kInf : range.lower;
    range.short_upper = range.full_turn ? kInf : range.upper;
    // The short forms: the one-turn wrap needs |offset| <= pi (joints 2-6); the two-compare limit
    // test needs that an angle q in (-pi, pi + ulps] below the range has no alternative q + 2 pi
    // inside it (possible only when the lower limit is above -pi and the upper above pi) and one
    // above it none at q - 2 pi (upper below pi, lower below -pi). The margins (1e-12, far above
    // those ulps) only make the short forms apply less often. Most presets qualify (the KR 6's
    // joint 2, -190..45 degrees, does not).
    const bool turn_up = range.lower > -kPi - 1e-12 && range.upper > kPi - 1e-12;
    const bool turn_down = range.upper < kPi + 1e-12 && range.lower < -kPi + 1e-12;
    range.lifts = !(range.lower <= -kPi && range.upper >= kPi) && (range.full_turn || turn_up || turn_down);
    if ((j > 0 && !(std::abs(range.offset) <= kPi)) || (!range.full_turn && (turn_up || turn_down)))
      s.short_forms = false;
  }
  s.wrist_needed = !(s.joint[3].full_turn && s.joint[4].full_turn && s.joint[5].full_turn);

  ThreeParallelSetup& t = s.three_parallel;
  t.a2 = dh.a[1], t.a3 = dh.a[2], t.a4 = dh.a[3], t.a5 = dh.a[4], t.d5 = dh.d[4];
  t.a2_squared = t.a2 * t.a2, t.a3_squared = t.a3 * t.a3, t.cos3_denominator = 2 * t.a2 * t.a3;
  t.singular_theta6 = ref_theta[5];
  t.cos_singular_theta6 = std::cos(ref_theta[5]), t.sin_singular_theta6 = std::sin(ref_theta[5]);
  return s;
}

FkSetup make_fk_setup(const Robot& robot) {
  const DHTable& dh = robot.dh();
  FkSetup setup{};
  for (int j = 0; j < kJoints; ++j) {
    setup.sign[j] = robot.signs()[j];
    setup.offset[j] = dh.offset[j], setup.d[j] = dh.d[j], setup.a[j] = dh.a[j];
    setup.cos_alpha[j] = std::cos(dh.alpha[j]), setup.sin_alpha[j] = std::sin(dh.alpha[j]);
  }
  return setup;
}

}  // namespace bezga::simd
