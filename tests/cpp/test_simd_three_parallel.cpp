// The three-parallel-axes family's SIMD kernel (simd/three_parallel_kernel.hpp) against its
// scalar closed form (solve_ik, ik_three_parallel.cpp), on every variant this build and CPU run:
// the UR e-Series presets and the UR5 URDF, random in-limit configurations and singular poses.
//
// What "equal" means: the same reachability, validity and singularity flags, and the same angles
// to kKernelAngleTolerance. Where the pose itself is ill-conditioned (near a singularity the angles of
// any closed form move by rounding / distance to it) both solutions may differ more while both
// meet the pose: there the kernel's branch must reach the pose as well as the scalar one does
// (to kKernelResidual more; the UR5 URDF's axes are parallel to its import tolerance only, so neither
// closed form meets its poses better than about 1e-9), and such branches must be rare among
// random configurations. At a singular configuration the singularity's own test (|sin theta3|
// below 1e-7 at the stretched elbow) is decided within rounding, and the elbow flag may differ.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "bezga/core/math.hpp"
#include "bezga/kinematics/fk.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/robot.hpp"
#include "forced_variant.hpp"
#include "test_support.hpp"

#ifndef BEZGA_SOURCE_DIR
#error "BEZGA_SOURCE_DIR must be defined (tests/cpp/CMakeLists.txt)"
#endif

namespace bezga {
namespace {

using testing_support::random_within_limits;

using testing_support::ForcedVariant;
using testing_support::runnable_variants;

constexpr double kKernelAngleTolerance = 1e-12;
constexpr double kKernelResidual = 1e-12;
constexpr double kIllConditionedAngle = 1e-9;  // the most an ill-conditioned branch may differ

using RowMajor4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

std::vector<Robot> universal_robots() {
  std::vector<Robot> robots;
  for (const char* name : {"ur3e", "ur5e", "ur10e", "ur16e"}) robots.push_back(Robot::preset(name));
  UrdfOptions options;
  options.missing_meshes = MissingMeshes::fall_back;  // the file's meshes are not shipped
  robots.push_back(
      Robot::from_urdf(std::string(BEZGA_SOURCE_DIR) + "/examples/robots/non-spherical/ur5.urdf", options));
  return robots;
}

std::vector<double> poses_of(const Robot& robot, const std::vector<Vector6d>& qs) {
  std::vector<double> poses(16 * qs.size());
  for (std::size_t i = 0; i < qs.size(); ++i) Eigen::Map<RowMajor4>(poses.data() + 16 * i) = robot.fk(qs[i]);
  return poses;
}

struct KernelAgreement {
  std::size_t branches = 0, reachable = 0, valid = 0, flag_differences = 0, angle_failures = 0, ill_conditioned = 0;
  double worst = 0;
};

// solve_ik_batch on `variant` against solve_ik, pose by pose.
KernelAgreement compare(const std::string& variant, const Robot& robot, const std::vector<double>& poses,
                        const Vector6d* reference) {
  const std::size_t n = poses.size() / 16;
  std::vector<double> q(48 * n, -7.0);
  std::vector<std::uint8_t> valid(8 * n, 7), reachable(8 * n, 7), singular(8 * n, 7);
  {
    ForcedVariant forced(variant);
    EXPECT_EQ(simd_variant(), variant);
    solve_ik_batch(robot, poses.data(), n, IkBatchOutput{q.data(), valid.data(), reachable.data(), singular.data()},
                   reference ? reference->data() : nullptr);
  }
  KernelAgreement a;
  for (std::size_t i = 0; i < n; ++i) {
    const Pose pose = Eigen::Map<const RowMajor4>(poses.data() + 16 * i);
    const IkSolution s = solve_ik(robot, pose, reference);
    for (int b = 0; b < kBranches; ++b) {
      const std::size_t k = 8 * i + b;
      ++a.branches;
      if (reachable[k] != s.reachable[b] || valid[k] != s.valid[b] || singular[k] != s.singular[b]) {
        if (++a.flag_differences <= 3)
          ADD_FAILURE() << variant << " " << robot.name() << " pose " << i << " branch " << kBranchNames[b]
                        << ": reachable " << int(reachable[k]) << " vs " << s.reachable[b] << ", valid "
                        << int(valid[k]) << " vs " << s.valid[b] << ", singular " << int(singular[k]) << " vs "
                        << int(s.singular[b]);
        continue;
      }
      if (!s.reachable[b]) {
        for (int j = 0; j < kJoints; ++j) EXPECT_TRUE(std::isnan(q[6 * k + j]));
        continue;
      }
      ++a.reachable;
      a.valid += s.valid[b];
      const Vector6d got = Eigen::Map<const Vector6d>(&q[6 * k]);
      double err = 0;
      for (int j = 0; j < kJoints; ++j) {
        double d = std::abs(got[j] - s.q[b][j]);
        // Without a reference both wrap into (-pi, pi]: an angle at the seam may land on either side.
        if (!reference) d = std::min(d, std::abs(wrap_angle(got[j] - s.q[b][j])));
        err = std::max(err, d);
      }
      a.worst = std::max(a.worst, err);
      if (err <= kKernelAngleTolerance) continue;
      const double residual = (robot.fk(got) - pose).cwiseAbs().maxCoeff();
      const double scalar_residual = (robot.fk(s.q[b]) - pose).cwiseAbs().maxCoeff();
      if (err <= kIllConditionedAngle && residual <= scalar_residual + kKernelResidual) {
        ++a.ill_conditioned;
      } else if (++a.angle_failures <= 3) {
        ADD_FAILURE() << variant << " " << robot.name() << " pose " << i << " branch " << kBranchNames[b]
                      << ": angles differ by " << err << ", FK residual " << residual << "\nkernel " << got.transpose()
                      << "\nsolve_ik " << s.q[b].transpose();
      }
    }
  }
  return a;
}

#if defined(__SANITIZE_ADDRESS__)
constexpr std::size_t kConfigurations = 10000;
#else
constexpr std::size_t kConfigurations = 100000;
#endif

TEST(SimdThreeParallel, EveryVariantEqualsTheScalarSolverOnRandomInLimitConfigurations) {
  std::mt19937_64 rng(2512);
  for (const Robot& robot : universal_robots()) {
    ASSERT_EQ(robot.ik_family(), IkFamily::kThreeParallelAxes) << robot.name();
    std::vector<Vector6d> qs(kConfigurations);
    for (Vector6d& q : qs) q = random_within_limits(robot, rng);
    const std::vector<double> poses = poses_of(robot, qs);
    const Vector6d reference = random_within_limits(robot, rng);
    for (const std::string& v : runnable_variants()) {
      for (const bool with_reference : {false, true}) {
        const KernelAgreement a = compare(v, robot, poses, with_reference ? &reference : nullptr);
        const std::string what = v + " " + robot.name() + (with_reference ? " with reference" : "");
        EXPECT_EQ(a.flag_differences, 0u) << what;
        EXPECT_EQ(a.angle_failures, 0u) << what;
        EXPECT_LE(a.ill_conditioned, a.branches / 1000) << what;
        EXPECT_GE(a.valid, kConfigurations) << what << ": every configuration's pose has a valid branch";
        if (v == runnable_variants().back())
          std::cout << what << ": " << a.reachable << " reachable, " << a.valid << " valid of " << a.branches
                    << " branches, worst angle difference " << a.worst << ", " << a.ill_conditioned
                    << " ill-conditioned\n";
      }
    }
  }
}

// Configurations at the family's singularities (ik_three_parallel.cpp): the wrist (D-H theta5 = 0
// or pi) and the stretched and folded elbow (theta3 = 0 or pi); joint j's angle for D-H angle
// theta is sign_j (theta - offset_j).
std::vector<Vector6d> singular_configurations(const Robot& robot, std::mt19937_64& rng, std::size_t per_family) {
  const auto joint_angle = [&](int j, double theta) { return robot.signs()[j] * (theta - robot.dh().offset[j]); };
  std::vector<Vector6d> qs;
  for (std::size_t i = 0; i < per_family; ++i) {
    Vector6d q = random_within_limits(robot, rng);
    q[4] = joint_angle(4, i % 2 == 0 ? 0.0 : kPi);
    qs.push_back(q);
    q = random_within_limits(robot, rng);
    q[2] = joint_angle(2, i % 2 == 0 ? 0.0 : kPi);
    qs.push_back(q);
  }
  return qs;
}

TEST(SimdThreeParallel, SingularPosesAreFlaggedTheSame) {
  std::mt19937_64 rng(77);
  for (const Robot& robot : universal_robots()) {
    const std::vector<Vector6d> qs = singular_configurations(robot, rng, 512);
    const std::vector<double> poses = poses_of(robot, qs);
    // Most poses here are singular in the scalar solver's own terms. (Not all: at the wrist
    // singularity theta6 is taken from the reference, and the planar arm may not reach the frame 4
    // that choice gives, so the branches of that shoulder are unreachable, and the other shoulder's
    // are regular.)
    std::size_t flagged = 0;
    for (std::size_t i = 0; i < qs.size(); ++i) {
      const IkSolution s = solve_ik(robot, Eigen::Map<const RowMajor4>(poses.data() + 16 * i));
      bool any = false;
      for (int b = 0; b < kBranches; ++b) any = any || (s.reachable[b] && s.singular[b] != 0);
      flagged += any;
    }
    // The UR5 URDF's right angles are 1.570796327 rad, 2e-10 off: its "singular" configurations
    // are 1e-10 away from the singularity, beyond the flags' thresholds, and only the agreement
    // below is asked of them.
    if (robot.name() != "ur5_robot") EXPECT_GT(flagged, qs.size() / 2) << robot.name();
    const Vector6d reference = random_within_limits(robot, rng);
    for (const std::string& v : runnable_variants()) {
      for (const bool with_reference : {false, true}) {
        const std::string what = v + " " + robot.name() + (with_reference ? " with reference" : "");
        const std::size_t n = qs.size();
        std::vector<double> q(48 * n);
        std::vector<std::uint8_t> valid(8 * n), reachable(8 * n), singular(8 * n);
        {
          ForcedVariant forced(v);
          solve_ik_batch(robot, poses.data(), n,
                         IkBatchOutput{q.data(), valid.data(), reachable.data(), singular.data()},
                         with_reference ? reference.data() : nullptr);
        }
        std::size_t differences = 0, elbow_differences = 0, misses = 0;
        for (std::size_t i = 0; i < n; ++i) {
          const Pose pose = Eigen::Map<const RowMajor4>(poses.data() + 16 * i);
          const IkSolution s = solve_ik(robot, pose, with_reference ? &reference : nullptr);
          for (int b = 0; b < kBranches; ++b) {
            const std::size_t k = 8 * i + b;
            if (reachable[k] == s.reachable[b] && valid[k] == s.valid[b] &&
                (singular[k] ^ s.singular[b]) == kElbowSingular) {
              ++elbow_differences;
            } else if (reachable[k] != s.reachable[b] || singular[k] != s.singular[b] || valid[k] != s.valid[b]) {
              if (++differences <= 3)
                ADD_FAILURE() << what << " q " << qs[i].transpose() << " branch " << kBranchNames[b] << ": reachable "
                              << int(reachable[k]) << " vs " << s.reachable[b] << ", valid " << int(valid[k]) << " vs "
                              << s.valid[b] << ", singular " << int(singular[k]) << " vs " << int(s.singular[b]);
            }
            if (reachable[k] && s.reachable[b]) {  // the angles only as good as the pose's conditioning
              const double residual = (robot.fk(Eigen::Map<const Vector6d>(&q[6 * k])) - pose).cwiseAbs().maxCoeff();
              misses += residual > (robot.fk(s.q[b]) - pose).cwiseAbs().maxCoeff() + 1e-9;
            }
          }
        }
        EXPECT_EQ(differences, 0u) << what;
        EXPECT_LE(elbow_differences, 8 * n / 500) << what;
        EXPECT_EQ(misses, 0u) << what;
      }
    }
  }
}

// branch_validity and branch_angles (one rotation, many positions: the planner's and the
// roadmap's entries) give the scalar solver's flags on every variant.
TEST(SimdThreeParallel, FixedRotationEntriesAgreeWithTheScalarSolver) {
  std::mt19937_64 rng(91);
  for (const Robot& robot : universal_robots()) {
    const Eigen::Matrix3d rotation = robot.fk(random_within_limits(robot, rng)).topLeftCorner<3, 3>();
    const std::size_t n = 4099;
    std::vector<double> positions(3 * n);
    for (std::size_t i = 0; i < n; ++i)
      Eigen::Map<Eigen::Vector3d>(positions.data() + 3 * i) =
          robot.fk(random_within_limits(robot, rng)).topRightCorner<3, 1>();
    for (const std::string& v : runnable_variants()) {
      std::vector<std::uint8_t> valid_only(8 * n), valid(8 * n), singular(8 * n);
      std::vector<double> q(48 * n);
      {
        ForcedVariant forced(v);
        branch_validity(robot, rotation, positions.data(), n, valid_only.data());
        branch_angles(robot, rotation, positions.data(), n, q.data(), valid.data(), singular.data());
      }
      std::size_t differences = 0, any_valid = 0;
      double worst = 0;
      for (std::size_t i = 0; i < n; ++i) {
        Pose pose = Pose::Identity();
        pose.topLeftCorner<3, 3>() = rotation;
        pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(positions.data() + 3 * i);
        const IkSolution s = solve_ik(robot, pose);
        for (int b = 0; b < kBranches; ++b) {
          const std::size_t k = 8 * i + b;
          differences += valid_only[k] != s.valid[b] || valid[k] != s.valid[b] || singular[k] != s.singular[b];
          any_valid += s.valid[b];
          if (s.valid[b])  // as near the pose as the scalar solver's branch
            worst = std::max(worst, (robot.fk(Eigen::Map<const Vector6d>(&q[6 * k])) - pose).cwiseAbs().maxCoeff() -
                                        (robot.fk(s.q[b]) - pose).cwiseAbs().maxCoeff());
        }
      }
      EXPECT_EQ(differences, 0u) << v << " " << robot.name();
      EXPECT_GT(any_valid, n / 10) << robot.name();
      EXPECT_LT(worst, 1e-12) << v << " " << robot.name();
    }
  }
}

}  // namespace
}  // namespace bezga
