#pragma once
// Private helper: the elementary rotations of a D-H link, Rz(theta) and Rx(alpha), for the
// reference IK (ik.cpp) and the SIMD kernels' setup (simd/setup.cpp), which must build the
// very same matrices. Never included by a kernel's own file (ik_<arch>.cpp).
#include <Eigen/Core>
#include <cmath>

namespace bezga::detail {

inline Eigen::Matrix3d rot_z(double t) {
  Eigen::Matrix3d r;
  const double c = std::cos(t), s = std::sin(t);
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

inline Eigen::Matrix3d rot_x(double t) {
  Eigen::Matrix3d r;
  const double c = std::cos(t), s = std::sin(t);
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}

}  // namespace bezga::detail
