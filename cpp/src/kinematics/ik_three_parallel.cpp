// The closed-form IK of an arm whose joints 2, 3 and 4 are parallel and whose axes 5 and 6 meet
// (the Universal Robots arms; robot.hpp, IkFamily::kThreeParallelAxes), all eight branches.
//
// The geometric decomposition of the UR closed form (as in K. P. Hawkins, "Analytic Inverse
// Kinematics for the Universal Robots UR-5/UR-10 Arms", Georgia Tech, 2013, and in the
// subproblems of Elias & Wen's IK-Geo), written for the canonical D-H arm of robot.hpp with its
// signs sigma_i = sign(sin alpha_i):
//  1. c, the origin of frame 5, is p - R tool_in_wrist. Every link from frame 1 to frame 5
//     moves in planes normal to the parallel axes z1 = sigma1 (sin t1, -cos t1, 0), at the
//     height d2 + d3 + d4 along them: c_x sin t1 - c_y cos t1 = sigma1 (d2 + d3 + d4), two
//     solutions t1 (shoulder).
//  2. z5 (axis 6, R (0, sin alpha6, cos alpha6)) makes the angle t5 with z1:
//     z5 . z1 = -sigma4 sigma5 cos t5, and |sin t5| = |z5 x z1|; two signs (wrist).
//  3. z1 seen in frame 6 fixes t6: Rz(t6) Rx(alpha6) R^T z1 = sigma4 (sin t5, 0, -sigma5 cos t5).
//  4. With t5 and t6 the pose gives frame 4 in frame 1: a planar 3R arm, t2 + t3 + t4 from its
//     rotation and t2, t3 from the law of cosines on its position less a4; two signs of
//     sin t3 (elbow).
//
// Branch index b = 4*shoulder + 2*elbow + wrist (ik.hpp): shoulder 0 takes the root
// t1 = atan2(c_y, c_x) + asin(k / rho), 1 the other; elbow 0 has sin t3 >= 0, 1 sin t3 <= 0;
// wrist 0 has sin t5 >= 0, 1 sin t5 <= 0. Singularities (flags as ik.hpp): wrist when sin t5 = 0
// (axis 6 parallel to axes 2-4: t6 comes from the reference), shoulder when c lies in the plane
// of axes 1 and 2 (the two t1 meet; t1 from the reference only if c is on axis 1 too), elbow
// when sin t3 = 0 (stretched or folded; t2 from the reference when the arm folds onto the
// shoulder, |a2| = |a3|). Without a reference each angle is its in-limit 2 pi equivalent where it
// has one (ik_shared.hpp), as for the spherical wrist. The batch SIMD kernel
// (simd/three_parallel_kernel.hpp) is this closed form over lanes and must agree with it; tests
// check that.
#include "kinematics/ik_three_parallel.hpp"

#include <cmath>
#include <limits>

#include "bezga/core/math.hpp"
#include "detail/rotations.hpp"
#include "kinematics/ik_shared.hpp"
#include "kinematics/ik_thresholds.hpp"

namespace bezga {
namespace {

using detail::rot_x;

// A = Rz(theta) Tz(d) Tx(a) Rx(alpha) and its inverse.
Pose dh_link(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  Pose t;
  t << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,   //
      0, sa, ca, d,                    //
      0, 0, 0, 1;
  return t;
}

Pose dh_link_inverse(const DHTable& dh, int j, double theta) {
  return rigid_inverse(dh_link(theta, dh.d[j], dh.a[j], dh.alpha[j]));
}

double clamp_unit(double x) { return std::max(-1.0, std::min(1.0, x)); }

}  // namespace

IkSolution solve_three_parallel_ik(const Robot& robot, const Pose& pose, const Vector6d* reference) {
  const Robot::Geometry& g = robot.geometry();
  const DHTable& dh = robot.dh();
  const Joints& sign = robot.signs();
  const Vector6d ref = reference ? *reference : Vector6d::Zero();
  Vector6d ref_theta;  // as in ik.cpp: wrapped, then the offset
  for (int j = 0; j < kJoints; ++j) ref_theta[j] = wrap_angle(sign[j] * ref[j]) + dh.offset[j];

  IkSolution out;
  for (auto& q : out.q) q.setConstant(std::numeric_limits<double>::quiet_NaN());

  const Pose flange = robot.canonical_pose(pose);
  const Eigen::Matrix3d rotation = flange.topLeftCorner<3, 3>();
  const Eigen::Vector3d c = flange.topRightCorner<3, 1>() - rotation * g.tool_in_wrist;
  if (!(c.cwiseAbs().maxCoeff() <= g.reach_bound)) return out;
  const Eigen::Vector3d z5 = rotation * Eigen::Vector3d(0, std::sin(dh.alpha[5]), std::cos(dh.alpha[5]));
  const Eigen::Matrix3d rx6 = rot_x(dh.alpha[5]);

  // 1. Joint 1, as the spherical wrist's (ik.cpp); the two theta1 also meet when c lies in the
  // plane of axes 1 and 2.
  const JointOneSolution joint1 = solve_joint1(g, c, ref_theta[0]);
  if (!joint1.reachable) return out;
  const double* theta1 = joint1.theta;
  const bool in_axis_plane =
      std::sqrt(std::max(0.0, joint1.rho2 - joint1.k * joint1.k)) < kOffsetShoulderSingularDistance;
  const std::uint8_t shoulder_flag = joint1.on_axis || in_axis_plane ? kShoulderSingular : 0;

  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double t1 = theta1[shoulder];
    const Eigen::Vector3d z1 = g.sigma1 * Eigen::Vector3d(std::sin(t1), -std::cos(t1), 0);
    // 2. Joint 5.
    const double cos5 = clamp_unit(-g.sigma4 * g.sigma5 * z5.dot(z1));
    const double sin5 = z5.cross(z1).norm();
    const bool wrist_singular = sin5 < kWristSingularSine;
    // 3. Joint 6: w = Rx(alpha6) R^T z1, Rz(t6) w = sigma4 (sin t5, 0, .).
    const Eigen::Vector3d w = rx6 * (rotation.transpose() * z1);
    const Pose frame1_from_0 = dh_link_inverse(dh, 0, t1);
    for (int wrist = 0; wrist < 2; ++wrist) {
      double t5, t6;
      if (wrist_singular) {
        t5 = cos5 >= 0 ? 0.0 : kPi;
        t6 = ref_theta[5];
      } else {
        const double s5 = wrist == 0 ? sin5 : -sin5;
        t5 = std::atan2(s5, cos5);
        t6 = std::atan2(-g.sigma4 * s5 * w.y(), g.sigma4 * s5 * w.x());
      }
      // 4. Joints 2, 3, 4: frame 4 in frame 1.
      const Pose t14 = frame1_from_0 * flange * dh_link_inverse(dh, 5, t6) * dh_link_inverse(dh, 4, t5);
      const Eigen::Matrix3d planar = t14.topLeftCorner<3, 3>() * rot_x(dh.alpha[3]).transpose();  // Rz(t2 + t3 + t4)
      const double phi = std::atan2(planar(1, 0), planar(0, 0));
      const double px = t14(0, 3) - dh.a[3] * std::cos(phi), py = t14(1, 3) - dh.a[3] * std::sin(phi);
      const double a2 = dh.a[1], a3 = dh.a[2];
      const double cos3 = (px * px + py * py - a2 * a2 - a3 * a3) / (2 * a2 * a3);
      if (std::abs(cos3) > 1.0 + kReachTolerance) continue;
      const double c3 = clamp_unit(cos3);
      const double sin3 = std::sqrt(std::max(0.0, 1.0 - c3 * c3));
      const std::uint8_t elbow_flag = sin3 < kElbowSingularSine ? kElbowSingular : 0;
      const bool on_shoulder = std::hypot(px, py) < kShoulderSingularRadius;
      for (int elbow = 0; elbow < 2; ++elbow) {
        const double s3 = elbow == 0 ? sin3 : -sin3;
        const double t3 = std::atan2(s3, c3);
        const double t2 = on_shoulder ? ref_theta[1] : std::atan2(py, px) - std::atan2(a3 * s3, a2 + a3 * c3);
        const double t4 = phi - t2 - t3;
        const int b = 4 * shoulder + 2 * elbow + wrist;
        const double theta[kJoints] = {t1, t2, t3, t4, t5, t6};
        Vector6d q;
        for (int j = 0; j < kJoints; ++j) q[j] = wrap_angle(sign[j] * (theta[j] - dh.offset[j]));
        if (reference) q = robot.nearest_alternative(q, ref);
        out.valid[b] = robot.within_limits(q);
        if (!reference) q = in_limit_equivalent(robot, q);
        out.q[b] = q;
        out.reachable[b] = true;
        out.singular[b] =
            shoulder_flag | elbow_flag | (wrist_singular ? kWristSingular : 0) | (on_shoulder ? kElbowSingular : 0);
      }
    }
  }
  return out;
}

}  // namespace bezga
