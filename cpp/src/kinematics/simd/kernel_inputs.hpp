#pragma once
// What the batch kernels are given and where they write: the robot's constants, built once per
// call by setup.cpp, and the output pointers. Plain data, free of Eigen and xsimd, so that the
// kernels' own files (compiled with their instruction-set flags) and the batch entry points
// share it.
#include <cstddef>
#include <cstdint>

namespace bezga::simd {

// A joint's limit test in D-H terms: the joint angle is q = theta - offset, and it is
// within limits when some q + 2*pi*k lies in [lower, upper] (already widened by kLimitTolerance).
struct JointRange {
  double offset = 0, lower = 0, upper = 0;
  // [lower, upper] spans a full turn: every finite angle has an alternative inside, so the
  // angle need not even be computed.
  bool full_turn = false;
  // The joint's sign (Robot::signs): the general-pose kernel hands out sign * q, the user's
  // angle (pose_kernel.hpp, user_angle). Limits, reference and tests stay canonical.
  double sign = 1;
  // The general-pose kernel's short limit test (pose_kernel.hpp within_limits, when the setup's
  // short_forms): an angle in (-pi, pi] is within limits when it is in [short_lower, short_upper]
  // (a full turn's are -inf and inf: every finite angle).
  double short_lower = 0, short_upper = 0;
  // Some angle in (-pi, pi] outside [lower, upper] has a 2 pi equivalent inside: without a
  // reference the general-pose kernel then hands out that equivalent (pose_kernel.hpp,
  // in_limit_equivalent), as solve_ik does.
  bool lifts = false;
};

// The three-parallel-axes family's constants (three_parallel_kernel.hpp): the D-H lengths of the
// planar arm and the wrist, signed as in the table, and the free theta6 at a wrist singularity.
struct ThreeParallelSetup {
  double a2, a3, a4, a5, d5;
  double a2_squared, a3_squared, cos3_denominator;  // 2 a2 a3
  double singular_theta6, cos_singular_theta6, sin_singular_theta6;
};

// The constants of an S-R-S arm's sub-arm with joint 7 held (arm_angle_kernel.hpp; ik_arm_angle.cpp
// solve_arm_angle_at_joint7), from the seven-joint canonical D-H table. The kernel's wrist centre
// (ValiditySetup::tool_in_wrist) is the seven-joint arm's wrist W = p_7 - d_7 z_7.
struct ArmAngleSetup {
  bool present = false;  // the robot is such a sub-arm
  double d1, d3, d5;     // the shoulder's height and the upper arm's and forearm's lengths (d_1, d_3, d_5)
  double cos_alpha[7], sin_alpha[7];
  double shoulder_sign, wrist_sign;  // sign(sin alpha_1) sign(sin alpha_2), of alpha_5 and alpha_6
  double sign_alpha[7];              // sign(sin alpha_j) (+1 at 0)
  // |x_sw|^2 = cos4_numerator - cos4_denominator cos theta4, solved for cos theta4.
  double cos4_numerator, cos4_denominator;
  double cos_theta3, sin_theta3;  // of joint 3's angle in the reference configuration
  // Rx(alpha_2) Rz(theta3_ref) Rx(alpha_3): the constant factor of the reference R_03.
  double middle[3][3];
  // Rx(alpha_6) Rz(theta_7) (0-based alphas: the sub-arm's last and the held link's): R_07 Rx(alpha_7)^T =
  // R' times this, R' = R_06 Rx(alpha_6)^T the kernels' rotation.
  double held[3][3];
  double theta7;  // the held canonical angle
};

// The constants of the Panda's sub-arm (panda_kernel.hpp; ik_panda.cpp solve_panda_at_q7 at q7 = 0
// on the flange mount * (frame 6 in frame 0) * flange, sub_arm.cpp). The kernel's wrist centre
// (ValiditySetup::tool_in_wrist) is the Panda's wrist point W in the sub-arm's frame 0.
struct PandaSetup {
  bool present = false;  // the robot is the Panda's sub-arm
  double shoulder[3];    // the shoulder point S in the sub-arm's frame 0: mount^T (S - mount's origin)
  double mount[3][3];    // the mount's rotation
  double right[3][3];    // Rx(alpha_6) flange Rx(alpha_7 of Franka)^T: R_6 = mount R' right
  double rx4[3][3];      // Rx(alpha_4 of Franka)
  double a4, a5, d3, d5;
  // |p|^2 - length2 = P c4 + Q s4 (ik_panda.cpp step 2): P and Q by their length and angle.
  double length2, elbow_radius, cos_elbow_phi, sin_elbow_phi, elbow_phi;
};

// The seven-joint IK of an S-R-S arm at a given arm angle per pose (arm_angle_psi_kernel.hpp;
// ik_arm_angle.cpp solve_arm_angle), from the seven-joint canonical D-H table: the arm-angle
// constants (ArmAngleSetup; its held and theta7 unused), the wrist's offset along link 7 and each
// joint's D-H offset and sign (the user's angle is sign (theta - offset), wrapped).
struct ArmAnglePsiSetup {
  ArmAngleSetup arm_angle;
  double tool_along7[3];  // d_7 (0, sin alpha_7, cos alpha_7): W = p_7 - R_07 tool_along7
  double offset[7], sign[7];
};

// One block of the arm-angle-at-psi kernel's inputs, a row per pose: the canonical flange pose
// (frame 7 in frame 0) as rotation (9, row-major) and position (3), the arm angle, and the
// canonical free angles at singular poses (theta_1 and theta_5; ik_arm_angle.cpp's ref_theta[0]
// and [4]), or null: 0.
struct ArmAnglePsiInput {
  const double* flanges;  // n x 12
  const double* psi;      // n
  const double* free;     // n x 2, or null
};

// The seven-joint kernels' outputs per pose i: the user's angles q[(8 i + b) * 7 + j], wrapped into
// (-pi, pi] (NaN where branch b is out of reach), and bytes reachable/singular[8 i + b]. The limit
// tests are the caller's (redundant_batch.cpp).
struct SevenJointOutput {
  double* q;
  std::uint8_t* reachable;
  std::uint8_t* singular;
};

struct ValiditySetup {
  double wrist_offset[3];  // R * tool_in_wrist: wrist centre = p - wrist_offset
  double reach_bound;      // Robot::Geometry::reach_bound: farther wrist centres are unreachable
  double sigma1, lateral;  // lateral = sigma1 * (d2 + d3), the "k" of ik.cpp
  double a1, d1, a2_squared, forearm_squared, cos_gamma_denominator;  // 2 a2 L3
  double a2, forearm, forearm_angle;
  // The shoulder-singular theta1 (from the zero reference) for front and back, and its cos, sin.
  double singular_theta1[2], singular_cos1[2], singular_sin1[2];
  // M = Rx(alpha3)^T Rz(t23)^T Rx(alpha1)^T Rz(t1)^T R', R' = R Rx(alpha6)^T: only t1 and
  // t23 = theta2 + theta3 vary per point; R' and the alpha cosines/sines are fixed.
  double r_prime[3][3];
  double cos_alpha1, sin_alpha1, cos_alpha3, sin_alpha3;
  double sigma4, sigma5;
  // Wrist singular (sin theta5 ~ 0): theta4 = offset4 (zero reference), theta5 = 0 or pi and
  // theta6 = atan2(row1 . M(:,0), row0 . M(:,0)), rows of N0^T Rz(-theta4) for cos theta5 >= 0
  // ([0]) and < 0 ([1]).
  double singular_theta4;
  double singular_t6_rows[2][2][3];
  JointRange joint[6];
  bool wrist_needed;  // some of joints 4-6 has a limit short of a full turn
  // The general-pose kernel's short forms apply (pose_kernel.hpp joint_angle, within_limits): joints
  // 2-6 have |offset| <= pi, and every joint is a full turn or no angle in (-pi, pi] outside its
  // range has an alternative a turn up or down inside it.
  bool short_forms;

  // Used by the general-pose kernel (pose_kernel.hpp) only.
  double tool_in_wrist[3];  // wrist centre = p - R * tool_in_wrist
  double cos_alpha4, sin_alpha4, cos_alpha5, sin_alpha5, cos_alpha6, sin_alpha6;
  double singular_theta2;  // theta2 when the wrist centre sits on joint 2's axis
  double cos_forearm_angle, sin_forearm_angle;
  double cos_singular_t23, sin_singular_t23;  // of singular_theta2 - forearm_angle
  bool has_reference;                         // q is moved to the 2*pi alternative nearest reference
  double reference[6];                        // the reference in joint terms (as given)

  // Used by the three-parallel-axes kernel only (its other constants are the ones above).
  ThreeParallelSetup three_parallel;

  // Used by the arm-angle sub-arm's kernel only.
  ArmAngleSetup arm_angle;
  // Used by the Panda sub-arm's kernel only.
  PandaSetup panda;
};

// Output per pose i: q[(8 i + b) * 6 + j] (NaN where branch b is out of reach), and bytes
// valid/reachable/singular[8 i + b]. Any output pointer but valid may be null: not written.
// stream: the angles go out by non-temporal stores (an output far larger than the caches).
struct PoseOutput {
  double* q;
  std::uint8_t* valid;
  std::uint8_t* reachable;
  std::uint8_t* singular;
  bool stream = false;
};

// theta_j = sign_j q_j + offset_j (Robot::frames: a reversed joint's sign; x * +-1 is exact).
struct FkSetup {
  double sign[6], offset[6], d[6], a[6], cos_alpha[6], sin_alpha[6];
};

}  // namespace bezga::simd
