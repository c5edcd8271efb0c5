// The constants the batch kernels are given, built once per call from the robot (and the
// rotation and reference, where there is one for all points).
#include "setup.hpp"

#include <cmath>
#include <limits>

#include "bezga/core/math.hpp"
#include "detail/rotations.hpp"
#include "kinematics/ik_panda.hpp"
#include "kinematics/sub_arm_ik.hpp"

namespace bezga::simd {

using detail::rot_x;
using detail::rot_z;

namespace {

double sign_of_sine(double alpha) { return std::sin(alpha) >= 0 ? 1.0 : -1.0; }

// The arm-angle constants of a seven-joint canonical D-H table, joint 7 held at theta7 (the
// arm-angle-at-psi kernel ignores held and theta7).
void fill_arm_angle(const DHTable7& dh, double theta7, ArmAngleSetup& a) {
  a.present = true;
  a.d1 = dh.d[0], a.d3 = dh.d[2], a.d5 = dh.d[4];
  for (int j = 0; j < kRedundantJoints; ++j) {
    a.cos_alpha[j] = std::cos(dh.alpha[j]), a.sin_alpha[j] = std::sin(dh.alpha[j]);
    a.sign_alpha[j] = sign_of_sine(dh.alpha[j]);
  }
  a.shoulder_sign = a.sign_alpha[0] * a.sign_alpha[1];
  a.wrist_sign = a.sign_alpha[4] * a.sign_alpha[5];
  const double sin34 = std::sin(dh.alpha[2]) * std::sin(dh.alpha[3]);
  const double cos34 = std::cos(dh.alpha[2]) * std::cos(dh.alpha[3]);
  a.cos4_numerator = a.d3 * a.d3 + a.d5 * a.d5 + 2 * a.d3 * a.d5 * cos34;
  a.cos4_denominator = 2 * a.d3 * a.d5 * sin34;
  const double theta3 = std::cos(dh.offset[2]) >= 0 ? 0.0 : kPi;  // ik_arm_angle.cpp reference_theta3
  a.cos_theta3 = std::cos(theta3), a.sin_theta3 = std::sin(theta3);
  const Eigen::Matrix3d middle = rot_x(dh.alpha[1]) * rot_z(theta3) * rot_x(dh.alpha[2]);
  a.theta7 = theta7;
  const Eigen::Matrix3d held = rot_x(dh.alpha[5]) * rot_z(a.theta7);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.middle[r][c] = middle(r, c), a.held[r][c] = held(r, c);
}

// The arm-angle sub-arm's constants (ArmAngleSetup), and its wrist centre as the kernels' tool
// offset: W = p_7 - d_7 R_07 (0, sin alpha_7, cos alpha_7) = p_6 - R_06 tool_in_wrist.
void set_arm_angle(const ArmAngleSubArmIk& ik, ValiditySetup& s) {
  const DHTable7& dh = ik.dh();
  fill_arm_angle(dh, dh.offset[6], s.arm_angle);
  const Pose& link7 = ik.link7();
  const Eigen::Vector3d along7(0, std::sin(dh.alpha[6]), std::cos(dh.alpha[6]));
  const Eigen::Vector3d to_wrist = link7.topRightCorner<3, 1>() - dh.d[6] * (link7.topLeftCorner<3, 3>() * along7);
  for (int i = 0; i < 3; ++i) s.tool_in_wrist[i] = -to_wrist[i];
}

// The Panda sub-arm's constants (PandaSetup), and its wrist point as the kernels' tool offset:
// with F = mount C flange (C the canonical frame-6 pose), W = F's origin - d_f z_F - a_7 x_F
// (ik_panda.cpp step 1 at q7 = 0) = mount (p_C - R_C tool_in_wrist) + mount's origin.
void set_panda(const Robot& robot, const PandaSubArmIk& ik, ValiditySetup& s) {
  using namespace detail;
  PandaSetup& t = s.panda;
  t.present = true;
  const Eigen::Matrix3d mount = ik.mount().topLeftCorner<3, 3>();
  const Eigen::Vector3d origin = ik.mount().topRightCorner<3, 1>();
  const Eigen::Matrix3d flange = ik.flange().topLeftCorner<3, 3>();
  const Eigen::Vector3d shoulder = mount.transpose() * (Eigen::Vector3d(0, 0, kPandaD[0]) - origin);
  const Eigen::Matrix3d right = rot_x(robot.dh().alpha[5]) * flange * rot_x(kPandaAlpha[6]).transpose();
  const Eigen::Matrix3d rx4 = rot_x(kPandaAlpha[3]);
  for (int r = 0; r < 3; ++r) {
    t.shoulder[r] = shoulder[r];
    for (int c = 0; c < 3; ++c) t.mount[r][c] = mount(r, c), t.right[r][c] = right(r, c), t.rx4[r][c] = rx4(r, c);
  }
  t.a4 = kPandaA[3], t.a5 = kPandaA[4], t.d3 = kPandaD[2], t.d5 = kPandaD[4];
  t.length2 = t.a4 * t.a4 + t.d3 * t.d3 + t.a5 * t.a5 + t.d5 * t.d5;
  const double p = 2 * (t.a5 * t.a4 + t.d5 * t.d3), q = 2 * (t.a5 * t.d3 - t.d5 * t.a4);
  t.elbow_radius = std::sqrt(p * p + q * q);
  t.elbow_phi = std::atan2(q, p);
  t.cos_elbow_phi = p / t.elbow_radius, t.sin_elbow_phi = q / t.elbow_radius;
  const Eigen::Vector3d to_wrist = ik.flange().topRightCorner<3, 1>() - kPandaFlangeD * flange.col(2) -
                                   kPandaA[6] * (flange * rot_x(kPandaAlpha[6]).transpose()).col(0);
  for (int i = 0; i < 3; ++i) s.tool_in_wrist[i] = -to_wrist[i];
}

}  // namespace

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

  const SubArmIk* sub_arm = robot.sub_arm_ik();
  const auto* arm_angle = dynamic_cast<const ArmAngleSubArmIk*>(sub_arm);
  const auto* panda = dynamic_cast<const PandaSubArmIk*>(sub_arm);
  if (arm_angle) set_arm_angle(*arm_angle, s);
  if (panda) set_panda(robot, *panda, s);
  if (arm_angle || panda) {
    const Eigen::Vector3d offset =
        rotation * Eigen::Vector3d(s.tool_in_wrist[0], s.tool_in_wrist[1], s.tool_in_wrist[2]);
    for (int i = 0; i < 3; ++i) s.wrist_offset[i] = offset[i];
  }
  return s;
}

ArmAnglePsiSetup make_arm_angle_psi_setup(const RedundantArm& arm) {
  const DHTable7& dh = arm.dh();
  ArmAnglePsiSetup s{};
  fill_arm_angle(dh, dh.offset[6], s.arm_angle);
  s.tool_along7[0] = 0, s.tool_along7[1] = dh.d[6] * std::sin(dh.alpha[6]);
  s.tool_along7[2] = dh.d[6] * std::cos(dh.alpha[6]);
  for (int j = 0; j < kRedundantJoints; ++j) s.offset[j] = dh.offset[j], s.sign[j] = arm.signs()[j];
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
