// Picks the batch kernel for this CPU. Until SIMD variants are compiled in (BEZGA_SIMD),
// the scalar reference IK serves.
#include "bezga/ik.hpp"

namespace bezga {

void branch_validity(const Robot& robot, const Eigen::Matrix3d& rotation, const double* positions, std::size_t n,
                     std::uint8_t* valid) {
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = rotation;
  for (std::size_t i = 0; i < n; ++i) {
    pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(positions + 3 * i);
    const IkSolution s = solve_ik(robot, pose);
    for (int b = 0; b < kBranches; ++b) valid[i * kBranches + b] = s.valid[b];
  }
}

const char* simd_variant() { return "scalar"; }

}  // namespace bezga
