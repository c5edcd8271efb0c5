#pragma once
// A seven-revolute serial arm (KUKA LBR iiwa, Franka Panda): one degree of redundancy, solved by
// fixing one redundancy parameter and solving the remaining six joints in closed form. Kinematics
// only: the planner, the roadmap and the batch kernels take six-joint Robots (robot.hpp); they plan
// this arm as its sub_arm() with joint 7 as a free turn about the tool axis (planning/
// redundant_plan.hpp, plan_redundant; Python's RedundantRobot.plan; docs/redundant-arms.md).
//
// Canonical arm: seven standard (Spong) D-H rows, A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),
// theta_i = s_i q_i + offset_i (joint signs s_i = +-1, limits given for the user's q), and the
// frames of Robot: world pose of the tool = base * mount * A_1...A_7 * flange * tool.
//
// The redundancy (RedundancyKind), decided from the table:
//  * arm angle (S-R-S arms, the iiwa): a_1..a_7 = 0, d_2 = d_4 = d_6 = 0, d_3 and d_5 not 0 and
//    every alpha_1..alpha_6 = +-pi/2. Axes 1, 2, 3 then meet at the shoulder S (frame 1's
//    origin), axes 5, 6, 7 at the wrist W (frame 5's origin), axis 4 is the elbow E (frame 3's
//    origin); |SE| = |d_3|, |EW| = |d_5|.
//    The arm angle psi (Shimizu, Kim, Kim, Kim, "Analytical inverse kinematic computation for
//    7-DOF redundant manipulators with joint limits and its application to redundancy
//    resolution", IEEE T-RO 24(5), 2008) is the angle of the arm plane (S, E, W) about the
//    shoulder-wrist line from a reference plane: the arm plane of the configuration with the
//    same theta_4 and joint 3 at its reference angle (user q3 = 0, that is canonical theta_3 =
//    offset_3, taken as 0 or pi, whichever is nearer), in which the arm lies in the vertical plane
//    of axis 1 and the shoulder-wrist line, with theta_1 = atan2(W_y - S_y, W_x - S_x) in
//    canonical frame 0. psi > 0 turns the elbow right-handed about the unit vector from S to W;
//    psi is in (-pi, pi]. R_03 = R(u, psi) R_03^ref (Shimizu's eq. 12), so each psi gives up to
//    eight branches.
//  * joint (the Panda): joint held_joint() (index 6, joint 7) fixed at the given user angle and
//    joints 1-6 solved by a solver for that arm (HeldJointSolver; built in: the Franka Panda's,
//    which needs the arm's base frame at panda_link0 and its tip at the flange panda_link8, else
//    ik refuses, saying so). The table must have the
//    Panda's pattern: a_1 = a_2 = a_5 = a_7 = 0, a_3, a_4, a_6 not 0, d_2 = d_4 = d_6 = 0, every
//    alpha_1..alpha_6 = +-pi/2.
// Any other seven-joint table is refused in words, naming what breaks each pattern.
//
// Branches (at most kBranches = 8 per redundancy value), index b = 4*shoulder + 2*elbow + wrist in
// canonical angles: for the arm angle, shoulder 0 has sin theta_2 >= 0, elbow 0 has
// sin theta_4 >= 0, wrist 0 has sin theta_6 >= 0 (the other: theta_1 + pi, -theta_2,
// theta_3 + pi, and likewise theta_5..7).
// Singular cases are flagged per branch with ik.hpp's Singularity bits, never NaN:
//  * kShoulderSingular: the shoulder-wrist line on axis 1 (|W - S| off axis 1 by less than
//    kShoulderSingularRadius: the reference plane is undefined, theta_1^ref is then the
//    reference's theta_1, else 0), or sin theta_2 = 0 (axes 1 and 3 in line: theta_1 from the
//    reference);
//  * kElbowSingular: sin theta_4 = 0 (the elbow stretched or folded: elbow 0 and 1 coincide);
//  * kWristSingular: sin theta_6 = 0 (axes 5 and 7 in line: theta_5 from the reference).
// Metres and radians.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/robot.hpp"

namespace bezga {

constexpr int kRedundantJoints = 7;
using Joints7 = std::array<double, kRedundantJoints>;
using Vector7d = Eigen::Matrix<double, kRedundantJoints, 1>;

struct DHTable7 {
  Joints7 alpha{}, a{}, d{}, offset{};
};

struct JointLimits7 {
  Joints7 lower{}, upper{};
};

// What the redundancy parameter is (the top of this file).
enum class RedundancyKind : std::uint8_t {
  kArmAngle,  // S-R-S: the arm angle psi (rad)
  kJoint,     // one joint held at the given user angle (rad)
};
// "arm_angle" or "joint": what redundancy_kind says in Python.
const char* redundancy_kind_name(RedundancyKind kind);

// The solver of a joint-kind arm: every branch (at most 8) of the other six joints, given the
// tip link's pose in the arm's own base frame (base^-1 * T * tool^-1: mount * A_1...A_7 *
// flange) and the held joint at `held` (user angle). Writes full user joint vectors (each with the
// held joint's entry = held) and returns how many. The Panda's: detail::solve_panda_at_q7.
using HeldJointSolver = int (*)(const Pose& tip_in_arm_base, double held,
                                std::array<std::array<double, kRedundantJoints>, kBranches>& out);

// Every branch of one pose at one redundancy value.
struct RedundantIkSolution {
  std::array<Vector7d, kBranches> q;               // user angles; NaN where !reachable
  std::array<bool, kBranches> reachable{};         // the branch exists
  std::array<bool, kBranches> valid{};             // reachable and every joint within limits
  std::array<std::uint8_t, kBranches> singular{};  // Singularity bits (ik.hpp)
  // Which branch (b above) each row holds: b itself in a solve at a value, and in a solve from a
  // reference the rows sorted nearest the reference first (unreachable rows last).
  std::array<std::uint8_t, kBranches> branch{};
  double redundancy = 0;  // the value solved at
};

class RedundantArm {
 public:
  // Throws InvalidArgument naming the parameter when the table is not finite, a length exceeds
  // kMaxLinkLength, the limits are inverted, a sign is not +-1, or the table is in no redundancy
  // kind (or a joint kind with no solver: the Panda's lengths are the one built in).
  RedundantArm(const DHTable7& dh, const JointLimits7& limits, const Joints7& signs, std::string name = "custom");

  // "iiwa14" (LBR iiwa 14 R820), "iiwa7" (LBR iiwa 7 R800): sources in docs/robots.md.
  static RedundantArm preset(const std::string& name);
  static std::vector<std::string> preset_names();

  // A seven-revolute chain of a URDF (urdf_redundant.cpp): the chain base_link -> tip_link (picked
  // when not given: the tree's one chain of seven moving joints, its frame link when several
  // links hang off joint 7), with its joint limits and speeds; the D-H table derived from the
  // joint axes as Robot::from_urdf derives it. Link geometry is not read. options.srdf and the
  // mesh options are ignored.
  static RedundantArm from_urdf(const std::string& path, const UrdfOptions& options = {});
  static RedundantArm from_urdf_string(const std::string& text, const std::string& base_dir = "",
                                       const UrdfOptions& options = {});

  const DHTable7& dh() const { return dh_; }
  const JointLimits7& limits() const { return limits_; }
  const Joints7& signs() const { return signs_; }
  const std::string& name() const { return name_; }
  RedundancyKind redundancy_kind() const { return kind_; }
  // The held joint's index for the joint kind (6: joint 7), -1 for the arm angle.
  int held_joint() const { return kind_ == RedundancyKind::kJoint ? kRedundantJoints - 1 : -1; }
  // What robot.ik_method says: "closed form: arm angle (S-R-S)" or "closed form: joint 7 held".
  const char* ik_method() const;

  const Pose& base() const { return base_; }
  const Pose& tool() const { return tool_; }
  const Pose& mount() const { return mount_; }
  const Pose& flange() const { return flange_; }
  RedundantArm with_base(const Pose& base) const;
  RedundantArm with_tool(const Pose& tool) const;
  RedundantArm with_mount_and_flange(const Pose& mount, const Pose& flange) const;

  const Joints7& max_velocity() const { return max_velocity_; }
  const Joints7& max_acceleration() const { return max_acceleration_; }
  // InvalidArgument naming robot.max_velocity[j] / robot.max_acceleration[j] unless finite and in
  // [kMinSpeedLimit, kMaxSpeedLimit].
  RedundantArm with_joint_speed_limits(const Joints7& velocity, const Joints7& acceleration) const;

  // The world pose of the tool, and the canonical frames 0..7 in the world (fk = frames[7] *
  // flange * tool).
  Pose fk(const Vector7d& q) const;
  std::array<Pose, kRedundantJoints + 1> frames(const Vector7d& q) const;

  // The redundancy value of q: its arm angle (rad, (-pi, pi]), or q[held_joint()].
  double redundancy_of(const Vector7d& q) const;

  // Every branch of world tool pose `pose` at this redundancy value: each joint wrapped into
  // (-pi, pi], or its 2 pi equivalent within the limits when that one is not (as Robot's IK), and
  // free angles at singular poses 0. InvalidArgument unless the pose is rigid (check_pose) and
  // the value finite.
  RedundantIkSolution ik(const Pose& pose, double redundancy) const;
  // The same at redundancy_of(reference), each joint the 2 pi alternative within limits nearest
  // the reference, free angles from it, and the rows sorted nearest the reference first (by the
  // Euclidean joint distance), so that ik(fk(q), q).q[0] is q for an in-limit q.
  RedundantIkSolution ik(const Pose& pose, const Vector7d& reference) const;

  // The six-joint sub-arm with joint 7 held at 0 (robot.hpp, IkFamily::kHeldJoint7): joints 1-6's
  // table, limits, signs and speeds, this arm's base, mount and tool, and as flange link 7 at
  // q7 = 0 with this arm's flange (A_7(0) * flange). Its IK is this arm's closed form at q7 = 0.
  // Link radii: paper_link_radii_for(|d_3| + |d_5|) (robot.hpp; no link geometry is read for
  // seven-joint arms), link 7 counted with the tool. Planning turns the tool about joint 7's axis
  // (sub_arm_turn), so InvalidArgument unless the tool point is on that axis and the tool's z axis
  // along it (to 1e-9). The joint kind's IK is its held-joint solver (the Panda's) at q7 = 0; the
  // arm angle kind's solves for the arm angles at which joint 7 is 0 (ik_arm_angle.hpp,
  // solve_arm_angle_at_joint7). Both: "closed form: joint 7 held (sub-arm of a seven-joint arm)".
  Robot sub_arm() const;
  // +1 or -1: fk(q1..q6, q7 = v) = sub_arm().fk(q1..q6) * Rz(sub_arm_turn() * v) (the tool's z axis
  // along joint 7's axis or against it, and joint 7's sign).
  double sub_arm_turn() const;

  // The canonical flange pose (frame 7 in canonical frame 0, as the closed forms solve it) of the
  // world tool pose `world`: (base * mount)^-1 * world * (flange * tool)^-1.
  Pose canonical_flange_pose(const Pose& world) const;

  bool within_limits(const Vector7d& q) const;
  // Each joint moved by 2 pi k to the alternative within its limits nearest reference(j), as
  // Robot::nearest_alternative.
  Vector7d nearest_alternative(const Vector7d& q, const Vector7d& reference) const;
  Vector7d to_canonical(const Vector7d& q) const;
  Vector7d from_canonical(const Vector7d& theta) const;

 private:
  RedundantIkSolution solve(const Pose& pose, double redundancy, const Vector7d* reference) const;
  void update_frames();

  DHTable7 dh_;
  JointLimits7 limits_;
  Joints7 signs_{1, 1, 1, 1, 1, 1, 1};
  std::string name_;
  RedundancyKind kind_ = RedundancyKind::kArmAngle;
  HeldJointSolver held_solver_ = nullptr;
  bool held_frames_fit_ = false;  // the joint kind's tip and base frames are its solver's
  Joints7 max_velocity_{}, max_acceleration_{};
  Pose base_ = Pose::Identity(), tool_ = Pose::Identity(), mount_ = Pose::Identity(), flange_ = Pose::Identity();
  Pose world_from_frame0_ = Pose::Identity(), frame7_to_tool_ = Pose::Identity();
  Pose frame0_from_world_ = Pose::Identity(), tool_to_frame7_ = Pose::Identity();
};

// Where redundant_ik_batch writes, as IkBatchOutput (ik.hpp) with 7 joints: q (n x 8 x 7),
// valid, reachable, singular, branch (n x 8 bytes). A null array is not written.
struct RedundantIkBatchOutput {
  double* q = nullptr;
  std::uint8_t* valid = nullptr;
  std::uint8_t* reachable = nullptr;
  std::uint8_t* singular = nullptr;
  std::uint8_t* branch = nullptr;
};

// RedundantArm::ik for n poses (n x 16, row-major 4x4): at redundancy[i] when references is null,
// else from references (n x 7, each pose's value taken from its reference). Each pose is checked
// (check_pose) naming "T[i]" (or "T" for n = 1), each value or reference finite. From
// kMinRedundantKernelPoses poses on, the closed form runs on the SIMD kernels (simd/
// redundant_batch.cpp: the arm angle's own kernel, the Panda's sub-arm kernel at each q7) and the
// limit tests, 2 pi equivalents and the order nearest a reference are RedundantArm::ik's own code;
// the answers are RedundantArm::ik's, flags branch for branch, angles to rounding (docs/batch.md).
// Runs on the OpenMP team for large n; the same result whatever the thread count.
constexpr std::size_t kMinRedundantKernelPoses = 16;
void redundant_ik_batch(const RedundantArm& arm, const double* poses, std::size_t n, const double* redundancy,
                        const double* references, const RedundantIkBatchOutput& out);

}  // namespace bezga
