#pragma once
// A 6-joint serial arm described by a standard (Spong) D-H table:
//   A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),  theta_i = q_i + offset_i.
// Metres and radians. Only arms that the closed-form IK in ik.hpp solves are accepted:
// a spherical wrist (a4 = a5 = d5 = 0) and the alpha pattern (+-pi/2, 0, +-pi/2, +-pi/2, +-pi/2, any).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace bezga {

constexpr int kJoints = 6;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Pose = Eigen::Matrix4d;
using Joints = std::array<double, kJoints>;

struct DHTable {
  Joints alpha{}, a{}, d{}, offset{};
};

struct JointLimits {
  Joints lower{}, upper{};
};

// Joint limits are inclusive; this much rounding beyond an edge still counts as inside
// (with R = I the paper's arm sits at exactly theta4 = +-pi, and a strict test would
// drop whole stretches of path on the last bit).
constexpr double kLimitTolerance = 1e-12;

// Longest |a_i| or |d_i| accepted, in metres: far beyond any arm, and small enough that
// squared distances in the IK stay far from overflow and lengths keep sub-micron precision.
constexpr double kMaxLinkLength = 1e4;

class IkSolution;  // ik.hpp

class Robot {
 public:
  // Throws InvalidArgument naming the offending parameter when the table is not finite,
  // a length exceeds kMaxLinkLength, the limits are inverted, or the closed form cannot
  // solve this arm.
  Robot(const DHTable& dh, const JointLimits& limits, std::string name = "custom");

  // "paper": the seed's Table 2 with limits [-pi, pi]; "paper-limited": the same table with
  // KUKA KR 15-class limits (PAPER-NOTES note 4).
  static Robot preset(const std::string& name);
  static std::vector<std::string> preset_names();

  const DHTable& dh() const { return dh_; }
  const JointLimits& limits() const { return limits_; }
  const std::string& name() const { return name_; }

  // Radius r_i (m) of the capsules that stand for link i in whole-arm clearance checks
  // (capsules.hpp); 0 = a line or point check. Robot() sets all six to 0; the presets set
  // sizes for a KR 15-class arm (robot.cpp).
  const Joints& link_radii() const { return link_radii_; }
  // A copy of this robot with these link radii. Throws InvalidArgument naming
  // robot.link_radii[j] unless every radius is finite and >= 0.
  Robot with_link_radii(const Joints& radii) const;

  // Forward kinematics of one joint vector, and of n joint vectors stored row by row
  // (q: n x 6, poses: n x 16, each pose a row-major 4x4).
  Pose fk(const Vector6d& q) const;
  void fk_batch(const double* q, std::size_t n, double* poses) const;
  // The frames 0..6 (base, then after each joint): what link geometry needs.
  std::array<Pose, kJoints + 1> frames(const Vector6d& q) const;

  // Is this angle (or any angle + 2*pi*k) within joint j's limits?
  bool joint_within_limits(int j, double angle) const;
  bool within_limits(const Vector6d& q) const;
  // Each joint moved by a multiple of 2*pi to the alternative within its limits nearest
  // reference(j); joints with no alternative within limits are left as they are.
  Vector6d nearest_alternative(const Vector6d& q, const Vector6d& reference) const;

  // Where the wrist centre of a tool pose lies (the point that fixes theta1..theta3).
  Eigen::Vector3d wrist_center(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& position) const;
  // How far a tool pose's wrist centre lies outside the arm's reach (0 when some arm
  // configuration reaches it): what an error message quotes.
  double reach_excess(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& position) const;

  // Closed-form geometry derived from the table, used by the IK kernels.
  struct Geometry {
    double sigma1, sigma3, sigma4, sigma5;  // signs of sin(alpha_1), sin(alpha_3), ...
    double d1, a1, a2, lateral;             // lateral = d2 + d3
    double forearm, forearm_angle;          // L3 = |(a3, -sigma3 d4)| and its angle phi3
    Eigen::Vector3d tool_in_wrist;          // wrist centre = p - R * tool_in_wrist
    // No reachable wrist centre has a coordinate beyond this (twice the sum of the lengths):
    // farther points are refused before anything is squared, so nothing overflows.
    double reach_bound;
  };
  const Geometry& geometry() const { return geometry_; }

 private:
  DHTable dh_;
  JointLimits limits_;
  std::string name_;
  Geometry geometry_{};
  Joints link_radii_{};
};

// Wrap an angle into (-pi, pi].
double wrap_angle(double angle);

// R = Rz(yaw) Ry(pitch) Rx(roll), the seed's equation (3) with (phi, theta, psi) = (yaw, pitch, roll).
Eigen::Matrix3d rpy_to_rotation(double roll, double pitch, double yaw);

// Throws InvalidArgument unless the 4x4 is finite, has a rotation part that is orthonormal
// with determinant +1 (within kRotationTolerance) and a last row (0 0 0 1). `what` names it.
constexpr double kRotationTolerance = 1e-6;
void check_pose(const Pose& pose, const std::string& what);

}  // namespace bezga
