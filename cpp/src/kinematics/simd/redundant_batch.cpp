// redundant_ik_batch (redundant_arm.hpp): RedundantArm::ik for a batch of poses, at a given
// redundancy value per pose or from a reference per pose, on the SIMD kernels:
//  * the arm angle (S-R-S arms, the iiwa): arm_angle_psi_kernel.hpp, solve_arm_angle at each
//    pose's psi, on the canonical flange pose (RedundantArm::canonical_flange_pose, the very
//    products the scalar solve applies);
//  * the joint kind (the Panda): the sub-arm's kernel (panda_kernel.hpp, joint 7 held at 0) on
//    each pose turned back to q7 = 0: frame 6 = frame 7 A_7(0)^-1 Rz(-s_7 q7), exact in the
//    mathematics (A_7(q7) = Rz(s_7 q7) A_7(0)), the sub-arm's branches put back in the order
//    the Panda's solver writes them (redundant_arm.hpp: the rows a pose-by-pose call has).
// After the kernel, per pose, RedundantArm::ik's own last steps (redundant_rows.hpp): the limit
// test, the in-limit equivalent or the alternative nearest the reference, and with a reference
// the order nearest it. The values from a reference (RedundantArm::redundancy_of) and the free
// angles it gives at singular poses are computed as the scalar solve computes them.
//
// Poses go in blocks of kMappedBlock; a block's last n % lanes poses, a batch below
// kMinRedundantKernelPoses, a BEZGA_SIMD=scalar run and an arm without a kernel (a tool off joint
// 7's axis for the Panda's turn) take RedundantArm::ik itself. Blocks start at fixed indices, so
// the same poses fall to the scalar path whatever the thread count.
#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "batch_common.hpp"
#include "bezga/core/error.hpp"
#include "bezga/kinematics/redundant_arm.hpp"
#include "detail/number_format.hpp"
#include "detail/rotations.hpp"
#include "kernel_table.hpp"
#include "kinematics/redundant_rows.hpp"
#include "setup.hpp"

namespace bezga {
namespace {

using simd::ArmAnglePsiInput;
using simd::ArmAnglePsiSetup;
using simd::KernelTable;
using simd::kMappedBlock;
using simd::PoseOutput;
using simd::RowMajor4;
using simd::SevenJointOutput;
using simd::ValiditySetup;
using simd::Variant;

// Row i of the outputs from one pose's solution.
void write_rows(const RedundantIkSolution& s, std::size_t i, const RedundantIkBatchOutput& out) {
  for (int b = 0; b < kBranches; ++b) {
    const std::size_t row = i * kBranches + b;
    if (out.q)
      for (int j = 0; j < kRedundantJoints; ++j) out.q[row * kRedundantJoints + j] = s.q[b][j];
    if (out.valid) out.valid[row] = s.valid[b];
    if (out.reachable) out.reachable[row] = s.reachable[b];
    if (out.singular) out.singular[row] = s.singular[b];
    if (out.branch) out.branch[row] = s.branch[b];
  }
}

// One pose by RedundantArm::ik itself.
void solve_one(const RedundantArm& arm, const double* poses, const double* redundancy, const double* references,
               const RedundantIkBatchOutput& out, std::size_t i) {
  const Pose pose = Eigen::Map<const RowMajor4>(poses + 16 * i);
  write_rows(references ? arm.ik(pose, Vector7d(Eigen::Map<const Vector7d>(references + kRedundantJoints * i)))
                        : arm.ik(pose, redundancy[i]),
             i, out);
}

// A solution with no branch yet (RedundantArm::solve's start).
RedundantIkSolution empty_solution(double redundancy) {
  RedundantIkSolution s;
  s.redundancy = redundancy;
  for (int b = 0; b < kBranches; ++b) {
    s.q[b].setConstant(std::numeric_limits<double>::quiet_NaN());
    s.branch[b] = static_cast<std::uint8_t>(b);
  }
  return s;
}

// The pose's solution from its branches' user angles (reachable rows set), finished as
// RedundantArm::ik finishes it, into row i.
void finish_and_write(const RedundantArm& arm, RedundantIkSolution& s, const std::array<Vector7d, kBranches>& user,
                      const double* references, std::size_t i, const RedundantIkBatchOutput& out) {
  if (references) {
    const Vector7d reference = Eigen::Map<const Vector7d>(references + kRedundantJoints * i);
    finish_branches(arm, user, &reference, s);
    write_rows(nearest_first(s, reference), i, out);
  } else {
    finish_branches(arm, user, nullptr, s);
    write_rows(s, i, out);
  }
}

// The redundancy value of pose i: given, or taken from its reference as RedundantArm::ik takes it.
double value_of(const RedundantArm& arm, const double* redundancy, const double* references, std::size_t i) {
  return references ? arm.redundancy_of(Eigen::Map<const Vector7d>(references + kRedundantJoints * i)) : redundancy[i];
}

// The arm angle's batch (arm_angle_psi_kernel.hpp), poses [begin, end).
struct ArmAngleBatch {
  const RedundantArm& arm;
  ArmAnglePsiSetup setup;

  void run(Variant v, const double* poses, std::size_t begin, std::size_t end, const double* redundancy,
           const double* references, const RedundantIkBatchOutput& out) const {
    thread_local std::vector<double> flanges, psi, free, q;
    thread_local std::vector<std::uint8_t> reachable, singular;
    flanges.resize(12 * kMappedBlock), psi.resize(kMappedBlock), free.resize(2 * kMappedBlock);
    q.resize(kMappedBlock * kBranches * kRedundantJoints);
    reachable.resize(kMappedBlock * kBranches), singular.resize(kMappedBlock * kBranches);
    for (std::size_t first = begin; first < end; first += kMappedBlock) {
      const std::size_t count = std::min(kMappedBlock, end - first);
      for (std::size_t k = 0; k < count; ++k) {
        const std::size_t i = first + k;
        const Pose canonical = arm.canonical_flange_pose(Eigen::Map<const RowMajor4>(poses + 16 * i));
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) flanges[12 * k + 3 * r + c] = canonical(r, c);
          flanges[12 * k + 9 + r] = canonical(r, 3);
        }
        psi[k] = value_of(arm, redundancy, references, i);
        if (references) {  // the free angles at singular poses: the reference's (RedundantArm::solve)
          const Vector7d t = arm.to_canonical(Eigen::Map<const Vector7d>(references + kRedundantJoints * i));
          free[2 * k] = wrap_angle(t[0]), free[2 * k + 1] = wrap_angle(t[4]);
        }
      }
      const ArmAnglePsiInput in{flanges.data(), psi.data(), references ? free.data() : nullptr};
      const std::size_t done = simd::run(v, &KernelTable::arm_angle_at_psi, setup, in, count,
                                         SevenJointOutput{q.data(), reachable.data(), singular.data()});
      simd::count_kernel_items(done);
      for (std::size_t k = 0; k < done; ++k) {
        RedundantIkSolution s = empty_solution(psi[k]);
        std::array<Vector7d, kBranches> user;
        for (int b = 0; b < kBranches; ++b) {
          s.reachable[b] = reachable[kBranches * k + b];
          s.singular[b] = singular[kBranches * k + b];
          user[b] = Eigen::Map<const Vector7d>(&q[(kBranches * k + b) * kRedundantJoints]);
        }
        finish_and_write(arm, s, user, references, first + k, out);
      }
      for (std::size_t i = first + done; i < first + count; ++i) solve_one(arm, poses, redundancy, references, out, i);
    }
  }
};

// The Panda's batch on its sub-arm's kernel (panda_kernel.hpp), poses [begin, end).
struct PandaBatch {
  const RedundantArm& arm;
  ValiditySetup setup;  // the sub-arm's (base and tool identity: the poses come in canonical)
  Pose link7_inverse;   // A_7(0)^-1
  double turn_sign;     // s_7: A_7(q7) = Rz(s_7 q7) A_7(0)

  void run(Variant v, const double* poses, std::size_t begin, std::size_t end, const double* redundancy,
           const double* references, const RedundantIkBatchOutput& out) const {
    thread_local std::vector<double> frames6, held, q;
    thread_local std::vector<std::uint8_t> valid, reachable;
    frames6.resize(16 * kMappedBlock), held.resize(kMappedBlock), q.resize(kMappedBlock * kBranches * kJoints);
    valid.resize(kMappedBlock * kBranches), reachable.resize(kMappedBlock * kBranches);
    for (std::size_t first = begin; first < end; first += kMappedBlock) {
      const std::size_t count = std::min(kMappedBlock, end - first);
      for (std::size_t k = 0; k < count; ++k) {
        const std::size_t i = first + k;
        held[k] = value_of(arm, redundancy, references, i);
        // Frame 6 in frame 0: frame 7 A_7(0)^-1, turned by Rz(-s_7 q7) about its z axis (joint 7's).
        const Pose at = arm.canonical_flange_pose(Eigen::Map<const RowMajor4>(poses + 16 * i)) * link7_inverse;
        const double turn = -turn_sign * held[k], c = std::cos(turn), s = std::sin(turn);
        Eigen::Map<RowMajor4> frame6(frames6.data() + 16 * k);
        frame6 = at;
        frame6.col(0) = at.col(0) * c + at.col(1) * s;
        frame6.col(1) = at.col(1) * c - at.col(0) * s;
      }
      const std::size_t done = simd::run(v, &KernelTable::panda_poses, setup, frames6.data(), count,
                                         PoseOutput{q.data(), valid.data(), reachable.data(), nullptr});
      simd::count_kernel_items(done);
      for (std::size_t k = 0; k < done; ++k) {
        // The sub-arm's slots 4 shoulder + 2 elbow + wrist to the Panda solver's rows: elbow, then
        // wrist, then shoulder, the unreachable pairs left out (ik_panda.hpp solve_panda_at_q7).
        RedundantIkSolution s = empty_solution(held[k]);
        std::array<Vector7d, kBranches> user;
        const double q7 = wrap_angle(wrap_angle(held[k]));
        int row = 0;
        for (int elbow = 0; elbow < 2; ++elbow)
          for (int wrist = 0; wrist < 2; ++wrist)
            for (int shoulder = 0; shoulder < 2; ++shoulder) {
              const std::size_t slot = kBranches * k + 4 * shoulder + 2 * elbow + wrist;
              if (!reachable[slot]) continue;
              s.reachable[row] = true;
              for (int j = 0; j < kJoints; ++j) user[row][j] = q[slot * kJoints + j];
              user[row][kJoints] = q7;
              ++row;
            }
        finish_and_write(arm, s, user, references, first + k, out);
      }
      for (std::size_t i = first + done; i < first + count; ++i) solve_one(arm, poses, redundancy, references, out, i);
    }
  }
};

// A_7 at q7 = 0 (theta_7 = offset_7), inverted.
Pose link7_inverse(const DHTable7& dh) {
  const double theta = dh.offset[6];
  Pose a7 = Pose::Identity();
  a7.topLeftCorner<3, 3>() = detail::rot_z(theta) * detail::rot_x(dh.alpha[6]);
  a7.topRightCorner<3, 1>() = Eigen::Vector3d(dh.a[6] * std::cos(theta), dh.a[6] * std::sin(theta), dh.d[6]);
  return rigid_inverse(a7);
}

// The Panda's sub-arm kernel's setup, or none when the arm has no such sub-arm (its frames are not
// the solver's, or its flange is off joint 7's axis: the scalar path then answers, or refuses in
// its words).
std::optional<PandaBatch> panda_batch(const RedundantArm& arm) {
  try {
    const Robot sub = arm.with_base(Pose::Identity()).with_tool(Pose::Identity()).sub_arm();
    return PandaBatch{arm, simd::make_setup(sub, Eigen::Matrix3d::Identity()), link7_inverse(arm.dh()), arm.signs()[6]};
  } catch (const InvalidArgument&) {
    return std::nullopt;
  }
}

// Every pose by RedundantArm::ik, on the OpenMP team for large n. An exception must not leave the
// parallel region (std::terminate): one is kept and thrown after it. The inputs were checked, so
// it is the arm's own (the joint kind's frames), the same for every pose.
void solve_each(const RedundantArm& arm, const double* poses, std::size_t n, const double* redundancy,
                const double* references, const RedundantIkBatchOutput& out) {
  std::exception_ptr failure;
  bool has_failed = false;
  const long count = static_cast<long>(n);
#pragma omp parallel for schedule(static) if (count >= 256)
  for (long i = 0; i < count; ++i) {
    bool failed = false;
#pragma omp atomic read
    failed = has_failed;
    if (failed) continue;
    try {
      solve_one(arm, poses, redundancy, references, out, static_cast<std::size_t>(i));
    } catch (...) {
#pragma omp critical(bezga_redundant_ik_failure)
      if (!failure) failure = std::current_exception();
#pragma omp atomic write
      has_failed = true;
    }
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace

void redundant_ik_batch(const RedundantArm& arm, const double* poses, std::size_t n, const double* redundancy,
                        const double* references, const RedundantIkBatchOutput& out) {
  // Checked first, in order, so the first bad input is the one named whatever the threads do. A
  // pose is checked under a fixed name, and again under its own when it fails (building the name of
  // every pose cost more than the kernel).
  static const std::string kUnnamed = "T";
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Map<const RowMajor4> pose(poses + 16 * i);
    try {
      check_pose(pose, kUnnamed);
    } catch (const InvalidArgument&) {
      check_pose(pose, n == 1 ? std::string("T") : detail::concat("T[", i, "]"));
    }
    if (references) {
      for (int j = 0; j < kRedundantJoints; ++j)
        if (!std::isfinite(references[kRedundantJoints * i + j]))
          throw_invalid(n == 1 ? std::string("reference") : detail::concat("reference[", i, "]"), "[", j,
                        "] must be finite, got ", detail::shortest(references[kRedundantJoints * i + j]));
    } else if (!std::isfinite(redundancy[i])) {
      throw_invalid(n == 1 ? std::string("redundancy") : detail::concat("redundancy[", i, "]"), " must be finite, got ",
                    detail::shortest(redundancy[i]));
    }
  }
  const Variant v = simd::chosen_variant();
  if (n < kMinRedundantKernelPoses || v == Variant::kScalar)
    return solve_each(arm, poses, n, redundancy, references, out);
  if (arm.redundancy_kind() == RedundancyKind::kArmAngle) {
    const ArmAngleBatch batch{arm, simd::make_arm_angle_psi_setup(arm)};
    simd::over_chunks(n, [&](std::size_t begin, std::size_t end) -> std::string {
      try {
        batch.run(v, poses, begin, end, redundancy, references, out);
      } catch (const std::exception& e) {  // not to leave the parallel region
        return e.what();
      }
      return {};
    });
    return;
  }
  const std::optional<PandaBatch> panda = panda_batch(arm);
  if (!panda) return solve_each(arm, poses, n, redundancy, references, out);
  simd::over_chunks(n, [&](std::size_t begin, std::size_t end) -> std::string {
    try {
      panda->run(v, poses, begin, end, redundancy, references, out);
    } catch (const std::exception& e) {  // not to leave the parallel region
      return e.what();
    }
    return {};
  });
}

}  // namespace bezga
