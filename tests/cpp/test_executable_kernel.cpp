// branch_angles() (the executable objective's batch IK) on every SIMD variant this build and
// CPU can run, against the scalar reference solve_ik() without a reference. As for
// branch_validity (test_simd_ik.cpp), decisions may differ only where an ulp of xsimd's
// trigonometry moves an angle across a limit edge or a pose across a singularity threshold.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "bezga/kinematics/ik.hpp"

namespace bezga {
namespace {

// Sets BEZGA_SIMD for its lifetime and restores what was there.
class Variant {
 public:
  explicit Variant(const std::string& name) {
    if (const char* old = std::getenv("BEZGA_SIMD")) had_ = true, old_ = old;
    setenv("BEZGA_SIMD", name.c_str(), 1);
  }
  ~Variant() { had_ ? setenv("BEZGA_SIMD", old_.c_str(), 1) : unsetenv("BEZGA_SIMD"); }

 private:
  bool had_ = false;
  std::string old_;
};

// A joint angle within 1e-9 of a limit edge (mod 2 pi): there the decision may flip.
bool at_edge(const Robot& robot, const Vector6d& q) {
  for (int j = 0; j < kJoints; ++j)
    if (robot.joint_within_limits(j, q[j] - 1e-9) != robot.joint_within_limits(j, q[j] + 1e-9)) return true;
  return false;
}

TEST(BranchAngles, EveryVariantAgreesWithSolveIk) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-0.75, 0.75), angle(-3.1, 3.1);
  for (const std::string robot_name : {"paper", "paper-limited"}) {
    const Robot robot = Robot::preset(robot_name);
    for (const bool identity : {true, false}) {
      const Eigen::Matrix3d rotation =
          identity ? Eigen::Matrix3d::Identity() : rpy_to_rotation(angle(rng), angle(rng) / 2, angle(rng));
      const std::size_t n = 203;  // not a multiple of any lane count: the scalar tail runs too
      std::vector<double> positions(3 * n);
      for (double& p : positions) p = u(rng);
      for (const std::string v : {"scalar", "sse2", "avx2", "avx512"}) {
        const Variant forced(v);
        std::vector<double> q(n * kBranches * kJoints);
        std::vector<std::uint8_t> valid(n * kBranches), singular(n * kBranches);
        branch_angles(robot, rotation, positions.data(), n, q.data(), valid.data(), singular.data());
        int edges = 0, reachable = 0;
        Pose pose = Pose::Identity();
        pose.topLeftCorner<3, 3>() = rotation;
        for (std::size_t i = 0; i < n; ++i) {
          pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(positions.data() + 3 * i);
          const IkSolution s = solve_ik(robot, pose);
          for (int b = 0; b < kBranches; ++b) {
            const std::size_t k = i * kBranches + b;
            const Eigen::Map<const Vector6d> got(q.data() + k * kJoints);
            ASSERT_EQ(std::isnan(got[0]), !s.reachable[b]) << v << " point " << i << " branch " << b;
            if (!s.reachable[b]) continue;
            ++reachable;
            for (int j = 0; j < kJoints; ++j)
              ASSERT_NEAR(wrap_angle(got[j] - s.q[b][j]), 0.0, 1e-9)
                  << v << " point " << i << " branch " << b << " joint " << j;
            ASSERT_EQ(singular[k], s.singular[b]) << v << " point " << i << " branch " << b;
            if (valid[k] != s.valid[b]) {
              ASSERT_TRUE(at_edge(robot, s.q[b])) << v << " point " << i << " branch " << b;
              ++edges;
            }
          }
        }
        EXPECT_LE(edges, 2) << v;
        EXPECT_GT(reachable, 200) << v;  // the sample reaches the workspace
      }
    }
  }
}

}  // namespace
}  // namespace bezga
