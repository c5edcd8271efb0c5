// The seven-joint batch IK on the SIMD kernels (redundant_ik_batch: simd/redundant_batch.cpp, the
// arm angle's kernel simd/arm_angle_psi_kernel.hpp, the Panda's sub-arm kernel at each q7) against
// RedundantArm::ik pose by pose, on every variant this build and CPU run: the iiwa presets and the
// Panda URDF (each once more with a tool and a base frame), random in-limit configurations, at a
// given redundancy value per pose and from a reference per pose.
//
// What "equal" means, as test_simd_held_joint.cpp: branch for branch the same reachability,
// validity and singularity flags and the same branch index, and the same angles to 1e-12. A flag
// may differ only where the pose sits within rounding of a decision's threshold (a joint within
// 1e-12 of a limit edge, a singularity test at its threshold): counted, and must be rare. Angles
// may differ by more than 1e-12 only where the pose fixes them no better: near a singular
// configuration the six angles at a held redundancy value are fixed only to about
// 1e-15 / sigma^2 (sigma the smallest singular value of the 6 x 6 Jacobian of those six angles),
// and the closed forms' Euler angles about the shoulder, the elbow and the wrist to about
// 1e-15 / |sin|. There the kernel's branch must still reach the pose (1e-10) and differ by no more
// than that; such branches are counted and must be rare.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "bezga/core/math.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/redundant_arm.hpp"
#include "forced_variant.hpp"
#include "test_support.hpp"

namespace bezga {
namespace {

using testing_support::ForcedVariant;
using testing_support::pose_error;
using testing_support::runnable_variants;

constexpr double kSevenBatchTolerance = 1e-12;
constexpr double kSevenBatchReach = 1e-10;  // an ill-conditioned branch still meets the pose to this
using SevenBatchRowMajor4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

const std::string kSevenBatchPandaUrdf = std::string(BEZGA_SOURCE_DIR) + "/examples/robots/non-spherical/panda.urdf";

std::vector<RedundantArm> seven_batch_arms() {
  Pose tool = Pose::Identity();
  tool(2, 3) = 0.12;
  tool.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Pose base = Pose::Identity();
  base.topRightCorner<3, 1>() = Eigen::Vector3d(0.3, -0.2, 0.75);
  base.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const RedundantArm panda = RedundantArm::from_urdf(kSevenBatchPandaUrdf);
  // A tool off joint 7's axis too: the arm angle's kernel takes any tool.
  Pose off_axis = tool;
  off_axis.topRightCorner<3, 1>() = Eigen::Vector3d(0.03, -0.02, 0.1);
  return {RedundantArm::preset("iiwa14"), RedundantArm::preset("iiwa7"),
          RedundantArm::preset("iiwa14").with_tool(off_axis).with_base(base), panda,
          panda.with_tool(tool).with_base(base)};
}

Vector7d seven_batch_random_q(const RedundantArm& arm, std::mt19937_64& rng) {
  Vector7d q;
  for (int j = 0; j < kRedundantJoints; ++j)
    q[j] = std::uniform_real_distribution<double>(arm.limits().lower[j], arm.limits().upper[j])(rng);
  return q;
}

// The smallest singular value of the 6 x 6 Jacobian of the tool pose in the six angles a held
// redundancy value leaves (the Panda's joints 1-6; the iiwa's seven joints along the directions
// that keep the arm angle), by central differences.
double seven_batch_sigma(const RedundantArm& arm, const Vector7d& q) {
  const double h = 1e-6;
  Eigen::Matrix<double, 6, 7> jacobian;
  const Eigen::Matrix3d at = arm.fk(q).topLeftCorner<3, 3>();
  Eigen::Matrix<double, 1, 7> value_gradient;
  for (int j = 0; j < kRedundantJoints; ++j) {
    const Vector7d step = h * Vector7d::Unit(j);
    const Pose ahead = arm.fk(q + step), behind = arm.fk(q - step);
    jacobian.block<3, 1>(0, j) = (ahead.topRightCorner<3, 1>() - behind.topRightCorner<3, 1>()) / (2 * h);
    const Eigen::Matrix3d turn =
        (ahead.topLeftCorner<3, 3>() - behind.topLeftCorner<3, 3>()) / (2 * h) * at.transpose();
    jacobian.block<3, 1>(3, j) = Eigen::Vector3d(turn(2, 1), turn(0, 2), turn(1, 0));
    value_gradient[j] = wrap_angle(arm.redundancy_of(q + step) - arm.redundancy_of(q - step)) / (2 * h);
  }
  // The directions that keep the redundancy value: the null space of its gradient.
  Eigen::JacobiSVD<Eigen::Matrix<double, 1, 7>> g(value_gradient, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 7, 6> keep = g.matrixV().rightCols<6>();
  return Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>>(jacobian * keep).singularValues()[5];
}

struct SevenBatchAgreement {
  std::size_t branches = 0, reachable = 0, valid = 0, flag_differences = 0, angle_failures = 0, ill_conditioned = 0;
  double worst = 0;
};

struct SevenBatchAnswer {
  std::vector<double> q;
  std::vector<std::uint8_t> valid, reachable, singular, branch;
};

SevenBatchAnswer seven_batch_solve(const RedundantArm& arm, const std::vector<double>& poses,
                                   const std::vector<double>* values, const std::vector<double>* references) {
  const std::size_t n = poses.size() / 16;
  SevenBatchAnswer a;
  a.q.assign(56 * n, -7.0);
  a.valid.assign(8 * n, 7), a.reachable.assign(8 * n, 7), a.singular.assign(8 * n, 7), a.branch.assign(8 * n, 9);
  redundant_ik_batch(
      arm, poses.data(), n, values ? values->data() : nullptr, references ? references->data() : nullptr,
      RedundantIkBatchOutput{a.q.data(), a.valid.data(), a.reachable.data(), a.singular.data(), a.branch.data()});
  return a;
}

// The batch's row b of pose i against the scalar solution's.
void seven_batch_compare(SevenBatchAgreement& a, const RedundantArm& arm, const Pose& pose,
                         const RedundantIkSolution& s, const SevenBatchAnswer& got, std::size_t i, int b,
                         const std::string& what) {
  ++a.branches;
  const std::size_t k = 8 * i + b;
  if (got.reachable[k] != s.reachable[b] || got.valid[k] != s.valid[b] || got.singular[k] != s.singular[b] ||
      got.branch[k] != s.branch[b]) {
    if (++a.flag_differences <= 3)
      std::cout << what << " row " << b << ": reachable " << int(got.reachable[k]) << " vs " << s.reachable[b]
                << ", valid " << int(got.valid[k]) << " vs " << s.valid[b] << ", singular " << int(got.singular[k])
                << " vs " << int(s.singular[b]) << ", branch " << int(got.branch[k]) << " vs " << int(s.branch[b])
                << "\n";
    return;
  }
  const Vector7d q = Eigen::Map<const Vector7d>(&got.q[7 * k]);
  if (!s.reachable[b]) {
    EXPECT_TRUE(q.array().isNaN().all()) << what;
    return;
  }
  ++a.reachable;
  a.valid += s.valid[b];
  const double err = (q - s.q[b]).cwiseAbs().maxCoeff();
  a.worst = std::max(a.worst, err);
  if (err <= kSevenBatchTolerance) return;
  const double residual = pose_error(arm.fk(q), pose);
  const double sigma = seven_batch_sigma(arm, s.q[b]);
  const Vector7d theta = arm.to_canonical(s.q[b]);
  double sine = 1;
  for (int j : {1, 3, 5}) sine = std::min(sine, std::abs(std::sin(theta[j])));
  const double fixed = std::max(1e-15 / (sigma * sigma), 1e-15 / sine);
  if (err <= fixed && residual <= kSevenBatchReach) {
    ++a.ill_conditioned;
  } else if (++a.angle_failures <= 3) {
    ADD_FAILURE() << what << " row " << b << ": angles differ by " << err << ", FK residual " << residual << ", sigma "
                  << sigma << "\nbatch  " << q.transpose() << "\nscalar " << s.q[b].transpose();
  }
}

std::vector<double> seven_batch_poses(const RedundantArm& arm, const std::vector<Vector7d>& qs) {
  std::vector<double> poses(16 * qs.size());
  for (std::size_t i = 0; i < qs.size(); ++i) Eigen::Map<SevenBatchRowMajor4>(poses.data() + 16 * i) = arm.fk(qs[i]);
  return poses;
}

TEST(SimdRedundantBatch, EveryVariantEqualsTheScalarSolverAtValuesAndFromReferences) {
  std::mt19937_64 rng(2526);
  const std::size_t n = testing_support::kRoundTripSamples + 3;  // a tail after the lanes
  for (const RedundantArm& arm : seven_batch_arms()) {
    std::vector<Vector7d> qs(n);
    for (Vector7d& q : qs) q = seven_batch_random_q(arm, rng);
    const std::vector<double> poses = seven_batch_poses(arm, qs);
    // Values: the arm angle over a full turn, joint 7 over its limits and a little beyond (some
    // poses then have no valid branch); references: other in-limit configurations.
    std::vector<double> values(n), references(7 * n);
    const bool arm_angle = arm.redundancy_kind() == RedundancyKind::kArmAngle;
    std::uniform_real_distribution<double> value(arm_angle ? -kPi : arm.limits().lower[6] - 0.2,
                                                 arm_angle ? kPi : arm.limits().upper[6] + 0.2);
    for (std::size_t i = 0; i < n; ++i) {
      values[i] = value(rng);
      Eigen::Map<Vector7d>(references.data() + 7 * i) = seven_batch_random_q(arm, rng);
    }
    for (const std::string& v : runnable_variants()) {
      for (const bool with_reference : {false, true}) {
        SevenBatchAnswer got;
        {
          ForcedVariant forced(v);
          got =
              seven_batch_solve(arm, poses, with_reference ? nullptr : &values, with_reference ? &references : nullptr);
        }
        SevenBatchAgreement a;
        for (std::size_t i = 0; i < n; ++i) {
          const Pose pose = Eigen::Map<const SevenBatchRowMajor4>(poses.data() + 16 * i);
          const RedundantIkSolution s = with_reference
                                            ? arm.ik(pose, Vector7d(Eigen::Map<const Vector7d>(&references[7 * i])))
                                            : arm.ik(pose, values[i]);
          for (int b = 0; b < kBranches; ++b)
            seven_batch_compare(a, arm, pose, s, got, i, b, v + " " + arm.name() + " pose " + std::to_string(i));
        }
        const std::string what = v + " " + arm.name() + (with_reference ? " from references" : " at values");
        EXPECT_LE(a.flag_differences, a.branches / 100000) << what;
        EXPECT_EQ(a.angle_failures, 0u) << what;
        EXPECT_LE(a.ill_conditioned, a.branches / 50) << what;  // near singular poses only
        EXPECT_GT(a.valid, n / 10) << what;
        std::cout << what << ": " << a.reachable << " reachable, " << a.valid << " valid of " << a.branches
                  << " rows, worst angle difference " << a.worst << ", " << a.ill_conditioned << " ill-conditioned, "
                  << a.flag_differences << " flags differ\n";
      }
    }
  }
}

// From in-limit q, through the batch at redundancy = the value of q: q is among the valid branches
// (to 1e-9, or near a singularity a valid branch reaches the pose within what the pose fixes,
// 1e-15 / sigma^2); from reference = q: the first row is q (the same bound). 0 misses.
TEST(SimdRedundantBatch, RoundTripFromInLimitConfigurationsHasNoMiss) {
  std::mt19937_64 rng(78);
  const std::size_t n = testing_support::kRoundTripSamples;
  for (const RedundantArm& arm : seven_batch_arms()) {
    std::vector<Vector7d> qs(n);
    for (Vector7d& q : qs) q = seven_batch_random_q(arm, rng);
    const std::vector<double> poses = seven_batch_poses(arm, qs);
    std::vector<double> values(n), references(7 * n);
    for (std::size_t i = 0; i < n; ++i) {
      values[i] = arm.redundancy_of(qs[i]);
      Eigen::Map<Vector7d>(references.data() + 7 * i) = qs[i];
    }
    for (const std::string& v : runnable_variants()) {
      if (v == "scalar") continue;
      SevenBatchAnswer at_value, from_reference;
      {
        ForcedVariant forced(v);
        at_value = seven_batch_solve(arm, poses, &values, nullptr);
        from_reference = seven_batch_solve(arm, poses, nullptr, &references);
      }
      std::size_t misses = 0, first_misses = 0, near_singular = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const Pose pose = Eigen::Map<const SevenBatchRowMajor4>(poses.data() + 16 * i);
        double nearest = kPi;
        for (int b = 0; b < kBranches; ++b) {
          if (!at_value.valid[8 * i + b]) continue;
          const Vector7d got = Eigen::Map<const Vector7d>(&at_value.q[7 * (8 * i + b)]);
          if (pose_error(arm.fk(got), pose) <= 1e-9) nearest = std::min(nearest, (got - qs[i]).cwiseAbs().maxCoeff());
        }
        const Vector7d first = Eigen::Map<const Vector7d>(&from_reference.q[7 * 8 * i]);
        const double first_error = from_reference.valid[8 * i] && pose_error(arm.fk(first), pose) <= 1e-9
                                       ? (first - qs[i]).cwiseAbs().maxCoeff()
                                       : kPi;
        if (nearest <= 1e-9 && first_error <= 1e-9) continue;
        ++near_singular;
        const double sigma = seven_batch_sigma(arm, qs[i]);
        misses += !(nearest <= 1e-15 / (sigma * sigma));
        first_misses += !(first_error <= 1e-15 / (sigma * sigma));
      }
      EXPECT_EQ(misses, 0u) << v << " " << arm.name() << " at the value of q";
      EXPECT_EQ(first_misses, 0u) << v << " " << arm.name() << " from reference q";
      EXPECT_LT(near_singular, n / 100) << v << " " << arm.name();  // near singular poses only
    }
  }
}

// The kernels' batch on one thread and on two gives the same bytes; a batch below
// kMinRedundantKernelPoses is RedundantArm::ik's own answer, bit for bit.
TEST(SimdRedundantBatch, SameAnswerWhateverTheThreadCountAndSmallBatchesAreTheScalarSolver) {
  std::mt19937_64 rng(5);
  for (const RedundantArm& arm : seven_batch_arms()) {
    const std::size_t n = 20000;  // more than two of the OpenMP team's chunks
    std::vector<Vector7d> qs(n);
    for (Vector7d& q : qs) q = seven_batch_random_q(arm, rng);
    const std::vector<double> poses = seven_batch_poses(arm, qs);
    std::vector<double> values(n);
    for (std::size_t i = 0; i < n; ++i) values[i] = arm.redundancy_of(qs[i]) + 0.1;
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    const SevenBatchAnswer one = seven_batch_solve(arm, poses, &values, nullptr);
    omp_set_num_threads(2);
    const SevenBatchAnswer two = seven_batch_solve(arm, poses, &values, nullptr);
    omp_set_num_threads(threads);
    EXPECT_EQ(std::memcmp(one.q.data(), two.q.data(), sizeof(double) * one.q.size()), 0) << arm.name();
    EXPECT_EQ(one.valid, two.valid) << arm.name();
    EXPECT_EQ(one.singular, two.singular) << arm.name();

    const std::size_t small = kMinRedundantKernelPoses - 1;
    const std::vector<double> few_poses(poses.begin(), poses.begin() + 16 * small);
    const std::vector<double> few_values(values.begin(), values.begin() + small);
    const SevenBatchAnswer few = seven_batch_solve(arm, few_poses, &few_values, nullptr);
    for (std::size_t i = 0; i < small; ++i) {
      const RedundantIkSolution s =
          arm.ik(Pose(Eigen::Map<const SevenBatchRowMajor4>(few_poses.data() + 16 * i)), few_values[i]);
      for (int b = 0; b < kBranches; ++b) {
        const std::size_t k = 8 * i + b;
        EXPECT_EQ(few.valid[k], s.valid[b]);
        for (int j = 0; j < kRedundantJoints; ++j) {
          const double x = few.q[7 * k + j], y = s.q[b][j];
          EXPECT_TRUE(std::memcmp(&x, &y, sizeof x) == 0) << arm.name() << " pose " << i << " row " << b;
        }
      }
    }
  }
}

}  // namespace
}  // namespace bezga
