// The batch IK: branch_validity(), branch_angles() and solve_ik_batch() build the robot-,
// rotation- and reference-dependent constants once, run the SIMD kernel of the robot's closed
// form (ik_kernel.hpp and pose_kernel.hpp for the spherical wrist, three_parallel_kernel.hpp for
// three parallel axes, arm_angle_kernel.hpp and panda_kernel.hpp for the seven-joint arms' sub-arms with joint 7
// held) compiled for the best instruction set this CPU has, and finish the last n % lanes points
// (and everything, in a BEZGA_SIMD=scalar build) with the scalar reference (solve_ik); the search
// family (ik_search.cpp) has no kernel and runs on solve_ik throughout.
// fk_batch.cpp does the same for FK, whose kernel serves every family.
//
// The kernels solve the canonical arm (robot.hpp), and every robot runs on them: the mapping
// layer is applied the way solve_ik and Robot::frames apply it. World poses become canonical
// flange poses here (map_poses, Robot::canonical_pose) and FK's canonical frames are carried
// into the world in fk_batch.cpp; joint signs are applied inside the kernels (JointRange::sign,
// FkSetup::sign), and the reference goes in as canonical angles. So one kernel family serves
// every preset, with base and tool frames, reversed and antiparallel joints.
//
// The variant is chosen per call (variant.cpp: BEZGA_SIMD caps it); the kernels' constants come
// from setup.cpp, and batch_common.hpp cuts large batches into chunks for the OpenMP team.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "batch_common.hpp"
#include "bezga/core/error.hpp"
#include "bezga/kinematics/ik.hpp"
#include "kernel_table.hpp"
#include "kinematics/ik_thresholds.hpp"
#include "kinematics/sub_arm_ik.hpp"
#include "setup.hpp"

namespace bezga {
namespace {

using simd::chosen_variant;
using simd::count_kernel_items;
using simd::item_name;
using simd::KernelTable;
using simd::kMappedBlock;
using simd::make_setup;
using simd::over_chunks;
using simd::PoseOutput;
using simd::RowMajor4;
using simd::run;
using simd::ValiditySetup;
using simd::Variant;

// The mapping layer for the kernels: world tool positions as the canonical arm's flange
// positions (one affine map per batch); the caller's array when the robot has no frames.
const double* canonical_positions(const Robot& robot, const Eigen::Matrix3d& rotation, const double* positions,
                                  std::size_t n, std::vector<double>& buffer) {
  if (robot.identity_frames()) return positions;
  buffer.resize(3 * n);
  robot.canonical_positions(rotation, positions, n, buffer.data());
  return buffer.data();
}

// From this many poses a call's angles (384 bytes a pose: 12 MB here) go out by non-temporal
// stores: far more than a core's L2 (1-2 MB) and a good part of a shared L3, so they would only
// evict what is cached and make every line cost a read before its write (bench/RESULTS.md, "General-pose IK and FK").
constexpr std::size_t kStreamPoses = 32768;

// The kernel's outputs from pose i of a call of n poses.
PoseOutput shifted(const IkBatchOutput& out, std::size_t i, std::size_t n) {
  return {out.q ? out.q + i * kBranches * kJoints : nullptr, out.valid + i * kBranches,
          out.reachable ? out.reachable + i * kBranches : nullptr,
          out.singular ? out.singular + i * kBranches : nullptr, out.q != nullptr && n >= kStreamPoses};
}

void write_solution(const IkSolution& s, std::size_t i, const IkBatchOutput& out) {
  for (int b = 0; b < kBranches; ++b) {
    const std::size_t k = i * kBranches + b;
    if (out.q) std::memcpy(out.q + k * kJoints, s.q[b].data(), sizeof(double) * kJoints);
    out.valid[k] = s.valid[b];
    if (out.reachable) out.reachable[k] = s.reachable[b];
    if (out.singular) out.singular[k] = s.singular[b];
  }
}

// The kernel's poses [begin, begin + count) whose elbow is so near stretched or folded that
// solve_ik's limit test allows more than kLimitTolerance for rounding (ik.cpp,
// elbow_limit_slack; |sin gamma| below kElbowSlackSine) and that have a reachable branch the
// kernel found outside the limits: solved again by solve_ik, whose answer replaces the kernel's
// where that slack makes a branch valid, so that both say the same. Such poses are rare (a limit
// passed by 1e-12 to 1e-7 rad: none among random ones), so the kernel keeps its plain test; this
// costs a few compares per pose. Needs the angles (out.q) and the reachability to find them.
// pose_of(i): pose i as the user gave it.
// The slack is the spherical wrist's (solve_spherical_wrist_ik); the other family's limit test is
// the plain one in both paths.
template <class PoseOf>
void refit_near_stretched_elbows(const Robot& robot, std::size_t begin, std::size_t count, const IkBatchOutput& out,
                                 const Vector6d* reference, const PoseOf& pose_of) {
  if (!out.q || !out.reachable || robot.ik_family() != IkFamily::kSphericalWrist) return;
  const double sign3 = robot.signs()[2], offset3 = robot.dh().offset[2];
  const double forearm_angle = robot.geometry().forearm_angle;
  for (std::size_t i = begin; i < begin + count; ++i) {
    bool refit = false;
    for (int shoulder = 0; shoulder < 2 && !refit; ++shoulder) {
      const std::size_t first = i * kBranches + 4 * shoulder;  // both elbows share |sin gamma|
      const double gamma = sign3 * out.q[first * kJoints + 2] + offset3 + forearm_angle;
      const double from_straight = gamma - kPi * std::nearbyint(gamma / kPi);  // NaN when unreachable
      if (!(std::abs(from_straight) < 2 * kElbowSlackSine)) continue;
      for (int b = 0; b < 4; ++b) refit = refit || (out.reachable[first + b] && !out.valid[first + b]);
    }
    if (!refit) continue;
    const IkSolution s = solve_ik(robot, pose_of(i), reference);
    bool gained = false;
    for (int b = 0; b < kBranches; ++b) gained = gained || (s.valid[b] && !out.valid[i * kBranches + b]);
    if (gained) write_solution(s, i, out);
  }
}

// The mapping layer for the general-pose kernel: world poses [0, n) as the canonical arm's
// flange poses (Robot::canonical_pose, the very products solve_ik applies, so the kernel sees
// the pose solve_ik would), into `buffer` (16 n). Each pose is copied, checked as check_pose
// does, and the copy mapped: the kernel's own check then sees only the mapped copy, so the
// user's pose must pass here. Stops before the first pose that fails and returns how many it
// mapped; the caller's scalar fallback reports that pose by the user's name.
std::size_t map_poses(const Robot& robot, const double* poses, std::size_t n, double* buffer) {
  static const std::string kUnnamed = "T";  // the message is not used: the fallback names the pose
  for (std::size_t i = 0; i < n; ++i) {
    const Pose world = Eigen::Map<const RowMajor4>(poses + 16 * i);
    try {
      check_pose(world, kUnnamed);  // check_pose itself, so the decision is exactly the scalar path's
    } catch (const InvalidArgument&) {
      return i;
    }
    Eigen::Map<RowMajor4>(buffer + 16 * i) = robot.canonical_pose(world);
  }
  return n;
}

// A held-joint-7 sub-arm's closed form, by its seven-joint arm: the arm angle's
// (arm_angle_kernel.hpp) or the Panda's (panda_kernel.hpp); none for another solver.
enum class HeldKernel { kNone, kArmAngle, kPanda };
HeldKernel held_kernel(const Robot& robot) {
  if (robot.ik_family() != IkFamily::kHeldJoint7) return HeldKernel::kNone;
  if (dynamic_cast<const ArmAngleSubArmIk*>(robot.sub_arm_ik())) return HeldKernel::kArmAngle;
  if (dynamic_cast<const PandaSubArmIk*>(robot.sub_arm_ik())) return HeldKernel::kPanda;
  return HeldKernel::kNone;
}

// The general-pose kernel's entries for the robot's closed form (robot.hpp, IkFamily).
struct FamilyEntries {
  decltype(&KernelTable::solve_poses) poses;
  decltype(&KernelTable::solve_rotations) rotations;
  decltype(&KernelTable::solve_positions) positions;
};
FamilyEntries family_entries(const Robot& robot) {
  switch (robot.ik_family()) {
    case IkFamily::kThreeParallelAxes:
      return {&KernelTable::three_parallel_poses, &KernelTable::three_parallel_rotations,
              &KernelTable::three_parallel_positions};
    case IkFamily::kHeldJoint7:
      if (held_kernel(robot) == HeldKernel::kArmAngle)
        return {&KernelTable::arm_angle_poses, &KernelTable::arm_angle_rotations, &KernelTable::arm_angle_positions};
      if (held_kernel(robot) == HeldKernel::kPanda)
        return {&KernelTable::panda_poses, &KernelTable::panda_rotations, &KernelTable::panda_positions};
      break;  // no kernel: batch_variant sends it to solve_ik
    case IkFamily::kSphericalWrist:
    case IkFamily::kSearchTwoIntersecting:  // no kernel: batch_variant sends it to solve_ik
      break;
  }
  return {&KernelTable::solve_poses, &KernelTable::solve_rotations, &KernelTable::solve_positions};
}

// The variant a batch runs on: the scalar reference for a family without a kernel (the 1-D
// search, ik_search.cpp; a sub-arm whose seven-joint solver has none).
Variant batch_variant(const Robot& robot) {
  const IkFamily family = robot.ik_family();
  const bool no_kernel = (family == IkFamily::kHeldJoint7 && held_kernel(robot) == HeldKernel::kNone) ||
                         family == IkFamily::kSearchTwoIntersecting;
  return no_kernel ? Variant::kScalar : chosen_variant();
}

}  // namespace

void branch_validity(const Robot& robot, const Eigen::Matrix3d& rotation, const double* positions, std::size_t n,
                     std::uint8_t* valid) {
  std::size_t done = 0;
  const Variant v = batch_variant(robot);
  // A non-finite rotation is left to the reference, which decides it pose by pose.
  if (v != Variant::kScalar && n >= 2 && rotation.allFinite()) {
    thread_local std::vector<double> buffer;
    const ValiditySetup setup = make_setup(robot, robot.canonical_rotation(rotation));
    const double* canonical = canonical_positions(robot, rotation, positions, n, buffer);
    if (robot.ik_family() == IkFamily::kSphericalWrist) {
      done = run(v, &KernelTable::branch_validity, setup, canonical, n, valid);
    } else {  // the family's general-pose kernel, writing the validity only
      done = run(v, family_entries(robot).positions, setup, canonical, n, PoseOutput{nullptr, valid, nullptr, nullptr});
    }
  }

  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = rotation;
  for (std::size_t i = done; i < n; ++i) {
    pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(positions + 3 * i);
    const IkSolution s = solve_ik(robot, pose);
    for (int b = 0; b < kBranches; ++b) valid[i * kBranches + b] = s.valid[b];
  }
}

void solve_ik_batch(const Robot& robot, const double* poses, std::size_t n, const IkBatchOutput& out,
                    const double* reference, const char* what) {
  if (n == 0) return;
  if (!out.valid) throw_invalid("solve_ik_batch: valid must not be null");
  Vector6d ref = Vector6d::Zero();
  if (reference) {
    ref = Eigen::Map<const Vector6d>(reference);
    if (!ref.allFinite()) throw_invalid("reference must be finite, got ", ref.transpose());
  }
  const Variant v = batch_variant(robot);
  const FamilyEntries entries = family_entries(robot);
  // The kernel solves the canonical arm: a robot with frames has its poses mapped block by
  // block (map_poses; without frames the user's pose is the canonical one, and the kernel's own
  // check sees it). The kernel writes the user's angles (reversed joints' signs applied,
  // pose_kernel.hpp user_angle). The reference goes in as canonical angles, as solve_ik maps
  // it (its free angles at singularities are wrap(sign * reference) + offset there,
  // make_setup's wrap + offset here).
  const bool framed = !robot.identity_frames();
  const Vector6d canonical_ref = robot.to_canonical(ref);
  const ValiditySetup setup =
      make_setup(robot, Eigen::Matrix3d::Identity(), reference ? canonical_ref.data() : nullptr);
  const auto user_pose = [&](std::size_t k) { return Pose(Eigen::Map<const RowMajor4>(poses + 16 * k)); };
  over_chunks(n, [&](std::size_t begin, std::size_t end) -> std::string {
    thread_local std::vector<double> mapped_poses;  // this thread's, one block
    mapped_poses.resize(16 * kMappedBlock);         // allocates on a thread's first call only
    double* const buffer = mapped_poses.data();
    std::size_t i = begin;
    while (i < end) {
      if (v != Variant::kScalar) {
        std::size_t done;
        if (!framed) {
          done = run(v, entries.poses, setup, poses + 16 * i, end - i, shifted(out, i, n));
          refit_near_stretched_elbows(robot, i, done, out, reference ? &ref : nullptr, user_pose);
        } else {
          // Blocks of kMappedBlock that end where the chunks do (the whole batch comes here in
          // one piece when it runs on one thread), so the same poses fall to the scalar tail
          // whatever the thread count.
          const std::size_t block = std::min(end, (i / kMappedBlock + 1) * kMappedBlock) - i;
          const std::size_t checked = map_poses(robot, poses + 16 * i, block, buffer);
          done = run(v, entries.poses, setup, buffer, checked, shifted(out, i, n));
          refit_near_stretched_elbows(robot, i, done, out, reference ? &ref : nullptr, user_pose);
          if (done == block && i + done < end) {  // a whole block done: map the next
            count_kernel_items(done);
            i += done;
            continue;
          }
        }
        count_kernel_items(done);
        i += done;
        if (i >= end) break;
      }
      // The tail, or the first pose of a block that holds one the kernel (or map_poses)
      // refused: the reference, on a copy of the user's pose that is checked and then used,
      // so an error names the user's item.
      const Pose pose = Eigen::Map<const RowMajor4>(poses + 16 * i);
      try {
        check_pose(pose, item_name(what, i, n));
      } catch (const InvalidArgument& e) {
        return e.what();
      }
      write_solution(solve_ik(robot, pose, reference ? &ref : nullptr), i, out);
      ++i;
    }
    return {};
  });
}

void solve_ik_batch(const Robot& robot, const double* rotations, const double* positions, std::size_t n,
                    const IkBatchOutput& out, const double* reference) {
  Vector6d ref = Vector6d::Zero();
  if (reference) ref = Eigen::Map<const Vector6d>(reference);
  const Variant v = batch_variant(robot);
  const FamilyEntries entries = family_entries(robot);
  const bool framed = !robot.identity_frames();  // as in the poses' overload
  const Vector6d canonical_ref = robot.to_canonical(ref);
  const ValiditySetup setup =
      make_setup(robot, Eigen::Matrix3d::Identity(), reference ? canonical_ref.data() : nullptr);
  std::size_t done = 0;
  if (v != Variant::kScalar && n >= 2) {
    if (!framed) {
      done = run(v, entries.rotations, setup, rotations, positions, n, shifted(out, 0, n));
    } else {
      thread_local std::vector<double> mapped_rotations, mapped_positions;
      mapped_rotations.resize(9 * kMappedBlock);
      mapped_positions.resize(3 * kMappedBlock);
      Pose world = Pose::Identity();
      while (done < n) {
        const std::size_t block = std::min(n - done, kMappedBlock);
        for (std::size_t k = 0; k < block; ++k) {
          const std::size_t i = done + k;
          world.topLeftCorner<3, 3>() =
              Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(rotations + 9 * i);
          world.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(positions + 3 * i);
          const Pose flange = robot.canonical_pose(world);  // solve_ik's own products
          Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(mapped_rotations.data() + 9 * k) =
              flange.topLeftCorner<3, 3>();
          Eigen::Map<Eigen::Vector3d>(mapped_positions.data() + 3 * k) = flange.topRightCorner<3, 1>();
        }
        // kMappedBlock is a multiple of every lane count: only the last block leaves a tail.
        const std::size_t k = run(v, entries.rotations, setup, mapped_rotations.data(), mapped_positions.data(), block,
                                  shifted(out, done, n));
        done += k;
        if (k < block) break;
      }
    }
  }
  count_kernel_items(done);
  refit_near_stretched_elbows(robot, 0, done, out, reference ? &ref : nullptr, [&](std::size_t i) {
    Pose world = Pose::Identity();
    world.topLeftCorner<3, 3>() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(rotations + 9 * i);
    world.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(positions + 3 * i);
    return world;
  });
  Pose pose = Pose::Identity();
  for (std::size_t i = done; i < n; ++i) {
    pose.topLeftCorner<3, 3>() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(rotations + 9 * i);
    pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(positions + 3 * i);
    write_solution(solve_ik(robot, pose, reference ? &ref : nullptr), i, out);
  }
}

void solve_ik_batch(const Robot& robot, const double* poses, std::size_t n, double* q, std::uint8_t* valid,
                    const double* reference) {
  IkBatchOutput out;
  out.q = q, out.valid = valid;
  solve_ik_batch(robot, poses, n, out, reference);
}

// The executable objective's batch IK: the general-pose kernel with the one rotation in every
// lane; the tail and a scalar build go through solve_ik without a reference.
void branch_angles(const Robot& robot, const Eigen::Matrix3d& rotation, const double* positions, std::size_t n,
                   double* q, std::uint8_t* valid, std::uint8_t* singular) {
  IkBatchOutput out;
  out.q = q, out.valid = valid, out.singular = singular;
  std::size_t done = 0;
  const Variant v = batch_variant(robot);
  if (v != Variant::kScalar && n >= 2 && rotation.allFinite()) {
    thread_local std::vector<double> buffer;
    const double* pc = canonical_positions(robot, rotation, positions, n, buffer);
    done = run(v, family_entries(robot).positions, make_setup(robot, robot.canonical_rotation(rotation)), pc, n,
               shifted(out, 0, n));
  }
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = rotation;
  for (std::size_t i = done; i < n; ++i) {
    pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(positions + 3 * i);
    write_solution(solve_ik(robot, pose), i, out);
  }
}

}  // namespace bezga
