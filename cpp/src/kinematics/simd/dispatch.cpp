// The batch kinematics: branch_validity(), branch_angles(), solve_ik_batch() and fk_batch()
// build the robot-, rotation- and reference-dependent constants once, run the SIMD kernel
// (ik_kernel.hpp, pose_kernel.hpp, fk_kernel.hpp) compiled for the best instruction set this
// CPU has, and finish the last n % lanes points (and everything, in a BEZGA_SIMD=scalar
// build) with the scalar reference (solve_ik, Robot::frames).
//
// The kernels solve the canonical arm (robot.hpp), and every robot runs on them: the mapping
// layer is applied the way solve_ik and Robot::frames apply it. World poses become canonical
// flange poses here (map_poses, Robot::canonical_pose) and FK's canonical frames are carried
// into the world here; joint signs are applied inside the kernels (JointRange::sign,
// FkSetup::sign), and the reference goes in as canonical angles. So one kernel family serves
// every preset, with base and tool frames, reversed and antiparallel joints.
//
// Run-time override: the environment variable BEZGA_SIMD = scalar | sse2 | avx2 | avx512
// caps the variant (tests and benchmarks use it to compare them in one process). It can
// only lower the pick: a variant above what the CPU supports or the build compiled is never
// used, and other values are ignored. It is read on every call, which costs far less than
// a single pose of the scalar path.
#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "atan2.hpp"
#include "bezga/core/error.hpp"
#include "bezga/core/threads.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/kernel_items.hpp"
#include "fk_kernel.hpp"
#include "ik_kernel.hpp"
#include "pose_kernel.hpp"

namespace bezga {
namespace {

enum class Variant { kScalar, kSse2, kAvx2, kAvx512 };
constexpr const char* kVariantNames[] = {"scalar", "sse2", "avx2", "avx512"};

// The best variant this build compiled that this CPU runs.
Variant best_available() {
#if defined(BEZGA_SIMD_DISPATCH)
  static const Variant best = [] {
    __builtin_cpu_init();
    // __builtin_cpu_supports also checks that the OS saves the wider registers (XCR0).
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("fma") &&
        __builtin_cpu_supports("bmi2"))
      return Variant::kAvx512;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2"))
      return Variant::kAvx2;
    return Variant::kSse2;  // the x86-64 baseline
  }();
  return best;
#elif defined(BEZGA_SIMD_NATIVE)
  // One kernel, built for the build machine; named after the widest registers it uses.
#if defined(__AVX512F__)
  return Variant::kAvx512;
#elif defined(__AVX2__)
  return Variant::kAvx2;
#else
  return Variant::kSse2;
#endif
#else
  return Variant::kScalar;
#endif
}

Variant chosen_variant() {
  Variant v = best_available();
  if (const char* cap = std::getenv("BEZGA_SIMD")) {
    for (int i = 0; i <= static_cast<int>(Variant::kAvx512); ++i)
      if (std::strcmp(cap, kVariantNames[i]) == 0 && i < static_cast<int>(v)) v = static_cast<Variant>(i);
  }
#if defined(BEZGA_SIMD_NATIVE)
  if (v != best_available()) v = Variant::kScalar;  // the native build has one kernel only
#endif
  return v;
}

std::size_t run_kernel(Variant v, const simd::ValiditySetup& setup, const double* positions, std::size_t n,
                       std::uint8_t* valid) {
#if defined(BEZGA_SIMD_DISPATCH)
  switch (v) {
    case Variant::kAvx512:
      return simd::branch_validity_avx512(setup, positions, n, valid);
    case Variant::kAvx2:
      return simd::branch_validity_avx2(setup, positions, n, valid);
    case Variant::kSse2:
      return simd::branch_validity_sse2(setup, positions, n, valid);
    case Variant::kScalar:
      break;
  }
#elif defined(BEZGA_SIMD_NATIVE)
  if (v != Variant::kScalar) return simd::branch_validity_native(setup, positions, n, valid);
#else
  (void)v, (void)setup, (void)positions, (void)n, (void)valid;
#endif
  return 0;
}

Eigen::Matrix3d rot_z(double t) {
  Eigen::Matrix3d r;
  const double c = std::cos(t), s = std::sin(t);
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}
Eigen::Matrix3d rot_x(double t) {
  Eigen::Matrix3d r;
  const double c = std::cos(t), s = std::sin(t);
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}

// Everything of solve_ik that depends on the robot, the rotation (when there is one for all
// points) and the reference (free angles at singularities; none = 0 in joint terms, i.e.
// theta = offset).
simd::ValiditySetup make_setup(const Robot& robot, const Eigen::Matrix3d& rotation, const double* reference = nullptr) {
  const Robot::Geometry& g = robot.geometry();
  const DHTable& dh = robot.dh();
  const JointLimits& limits = robot.canonical_limits();  // the kernels solve the canonical arm
  constexpr double kPi = simd::kPi;
  simd::ValiditySetup s{};
  // Reference angles in D-H terms, wrapped first as solve_ik does.
  double ref_theta[kJoints];
  for (int j = 0; j < kJoints; ++j) ref_theta[j] = wrap_angle(reference ? reference[j] : 0.0) + dh.offset[j];
  s.has_reference = reference != nullptr;
  for (int j = 0; j < kJoints; ++j) s.reference[j] = reference ? reference[j] : 0.0;
  for (int i = 0; i < 3; ++i) s.tool_in_wrist[i] = g.tool_in_wrist[i];
  s.cos_alpha4 = std::cos(dh.alpha[3]), s.sin_alpha4 = std::sin(dh.alpha[3]);
  s.cos_alpha5 = std::cos(dh.alpha[4]), s.sin_alpha5 = std::sin(dh.alpha[4]);
  s.cos_alpha6 = std::cos(dh.alpha[5]), s.sin_alpha6 = std::sin(dh.alpha[5]);
  s.singular_theta2 = ref_theta[1];
  const Eigen::Vector3d wrist_offset = rotation * g.tool_in_wrist;
  for (int i = 0; i < 3; ++i) s.wrist_offset[i] = wrist_offset[i];
  s.reach_bound = g.reach_bound;
  s.sigma1 = g.sigma1;
  s.lateral = g.sigma1 * g.lateral;
  s.a1 = g.a1;
  s.d1 = g.d1;
  s.a2 = g.a2;
  s.forearm = g.forearm;
  s.forearm_angle = g.forearm_angle;
  s.cos_forearm_angle = std::cos(g.forearm_angle), s.sin_forearm_angle = std::sin(g.forearm_angle);
  s.cos_singular_t23 = std::cos(s.singular_theta2 - g.forearm_angle);
  s.sin_singular_t23 = std::sin(s.singular_theta2 - g.forearm_angle);
  s.a2_squared = g.a2 * g.a2;
  s.forearm_squared = g.forearm * g.forearm;
  s.cos_gamma_denominator = 2 * g.a2 * g.forearm;
  s.singular_theta1[0] = ref_theta[0];
  s.singular_theta1[1] = ref_theta[0] + kPi;
  for (int i = 0; i < 2; ++i) {
    s.singular_cos1[i] = std::cos(s.singular_theta1[i]);
    s.singular_sin1[i] = std::sin(s.singular_theta1[i]);
  }

  const Eigen::Matrix3d r_prime = rotation * rot_x(dh.alpha[5]).transpose();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s.r_prime[r][c] = r_prime(r, c);
  s.cos_alpha1 = std::cos(dh.alpha[0]);
  s.sin_alpha1 = std::sin(dh.alpha[0]);
  s.cos_alpha3 = std::cos(dh.alpha[2]);
  s.sin_alpha3 = std::sin(dh.alpha[2]);
  s.sigma4 = g.sigma4;
  s.sigma5 = g.sigma5;

  s.singular_theta4 = ref_theta[3];
  for (int c5_sign = 0; c5_sign < 2; ++c5_sign) {
    const double t5 = c5_sign == 0 ? 0.0 : kPi;
    const Eigen::Matrix3d n0 = rot_x(dh.alpha[3]) * rot_z(t5) * rot_x(dh.alpha[4]);
    const Eigen::Matrix3d rows = n0.transpose() * rot_z(-ref_theta[3]);
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 3; ++c) s.singular_t6_rows[c5_sign][r][c] = rows(r, c);
  }

  s.short_forms = true;  // until a joint says otherwise
  for (int j = 0; j < kJoints; ++j) {
    simd::JointRange& range = s.joint[j];
    range.offset = dh.offset[j];
    range.sign = robot.signs()[j];  // the pose kernel writes the user's angles
    range.lower = limits.lower[j] - kLimitTolerance;
    range.upper = limits.upper[j] + kLimitTolerance;
    // Robot::joint_within_limits then accepts every finite angle: its smallest alternative
    // at or above the lower edge is less than a turn (plus a few ulps) above it. The margin
    // kLimitTolerance dwarfs those ulps for limits of sane size.
    range.full_turn = range.upper - range.lower >= simd::kTwoPi + kLimitTolerance && std::abs(range.lower) < 1e3 &&
                      std::abs(range.upper) < 1e3;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    range.short_lower = range.full_turn ? -kInf : range.lower;
    range.short_upper = range.full_turn ? kInf : range.upper;
    // The short forms: the one-turn wrap needs |offset| <= pi (joints 2-6); the two-compare limit
    // test needs that an angle q in (-pi, pi + ulps] below the range has no alternative q + 2 pi
    // inside it (possible only when the lower limit is above -pi and the upper above pi) and one
    // above it none at q - 2 pi (upper below pi, lower below -pi). The margins (1e-12, far above
    // those ulps) only make the short forms apply less often. Most presets qualify (the KR 6's
    // joint 2, -190..45 degrees, does not).
    const bool turn_up = range.lower > -kPi - 1e-12 && range.upper > kPi - 1e-12;
    const bool turn_down = range.upper < kPi + 1e-12 && range.lower < -kPi + 1e-12;
    if ((j > 0 && !(std::abs(range.offset) <= kPi)) || (!range.full_turn && (turn_up || turn_down)))
      s.short_forms = false;
  }
  s.wrist_needed = !(s.joint[3].full_turn && s.joint[4].full_turn && s.joint[5].full_turn);
  return s;
}

// The mapping layer for the kernels: world tool positions as the canonical arm's flange
// positions (one affine map per batch); the caller's array when the robot has no frames.
const double* canonical_positions(const Robot& robot, const Eigen::Matrix3d& rotation, const double* positions,
                                  std::size_t n, std::vector<double>& buffer) {
  if (robot.identity_frames()) return positions;
  buffer.resize(3 * n);
  robot.canonical_positions(rotation, positions, n, buffer.data());
  return buffer.data();
}

// The pose kernels of one variant; 0 = none (the scalar path does everything).
std::size_t run_poses(Variant v, const simd::ValiditySetup& s, const double* poses, std::size_t n,
                      const simd::PoseOutput& out) {
#if defined(BEZGA_SIMD_DISPATCH)
  switch (v) {
    case Variant::kAvx512:
      return simd::solve_poses_avx512(s, poses, n, out);
    case Variant::kAvx2:
      return simd::solve_poses_avx2(s, poses, n, out);
    case Variant::kSse2:
      return simd::solve_poses_sse2(s, poses, n, out);
    case Variant::kScalar:
      break;
  }
#elif defined(BEZGA_SIMD_NATIVE)
  if (v != Variant::kScalar) return simd::solve_poses_native(s, poses, n, out);
#else
  (void)v, (void)s, (void)poses, (void)n, (void)out;
#endif
  return 0;
}

std::size_t run_rotations(Variant v, const simd::ValiditySetup& s, const double* rotations, const double* positions,
                          std::size_t n, const simd::PoseOutput& out) {
#if defined(BEZGA_SIMD_DISPATCH)
  switch (v) {
    case Variant::kAvx512:
      return simd::solve_rotations_avx512(s, rotations, positions, n, out);
    case Variant::kAvx2:
      return simd::solve_rotations_avx2(s, rotations, positions, n, out);
    case Variant::kSse2:
      return simd::solve_rotations_sse2(s, rotations, positions, n, out);
    case Variant::kScalar:
      break;
  }
#elif defined(BEZGA_SIMD_NATIVE)
  if (v != Variant::kScalar) return simd::solve_rotations_native(s, rotations, positions, n, out);
#else
  (void)v, (void)s, (void)rotations, (void)positions, (void)n, (void)out;
#endif
  return 0;
}

std::size_t run_positions(Variant v, const simd::ValiditySetup& s, const double* positions, std::size_t n,
                          const simd::PoseOutput& out) {
#if defined(BEZGA_SIMD_DISPATCH)
  switch (v) {
    case Variant::kAvx512:
      return simd::solve_positions_avx512(s, positions, n, out);
    case Variant::kAvx2:
      return simd::solve_positions_avx2(s, positions, n, out);
    case Variant::kSse2:
      return simd::solve_positions_sse2(s, positions, n, out);
    case Variant::kScalar:
      break;
  }
#elif defined(BEZGA_SIMD_NATIVE)
  if (v != Variant::kScalar) return simd::solve_positions_native(s, positions, n, out);
#else
  (void)v, (void)s, (void)positions, (void)n, (void)out;
#endif
  return 0;
}

std::size_t run_atan2(Variant v, const double* y, const double* x, std::size_t n, double* out) {
#if defined(BEZGA_SIMD_DISPATCH)
  switch (v) {
    case Variant::kAvx512:
      return simd::atan2_avx512(y, x, n, out);
    case Variant::kAvx2:
      return simd::atan2_avx2(y, x, n, out);
    case Variant::kSse2:
      return simd::atan2_sse2(y, x, n, out);
    case Variant::kScalar:
      break;
  }
#elif defined(BEZGA_SIMD_NATIVE)
  if (v != Variant::kScalar) return simd::atan2_native(y, x, n, out);
#else
  (void)v, (void)y, (void)x, (void)n, (void)out;
#endif
  return 0;
}

std::size_t run_fk(Variant v, const simd::FkSetup& s, const double* q, std::size_t n, double* poses, double* frames) {
#if defined(BEZGA_SIMD_DISPATCH)
  switch (v) {
    case Variant::kAvx512:
      return simd::fk_avx512(s, q, n, poses, frames);
    case Variant::kAvx2:
      return simd::fk_avx2(s, q, n, poses, frames);
    case Variant::kSse2:
      return simd::fk_sse2(s, q, n, poses, frames);
    case Variant::kScalar:
      break;
  }
#elif defined(BEZGA_SIMD_NATIVE)
  if (v != Variant::kScalar) return simd::fk_native(s, q, n, poses, frames);
#else
  (void)v, (void)s, (void)q, (void)n, (void)poses, (void)frames;
#endif
  return 0;
}

// From this many poses a call's angles (384 bytes a pose: 12 MB here) go out by non-temporal
// stores: far more than a core's L2 (1-2 MB) and a good part of a shared L3, so they would only
// evict what is cached and make every line cost a read before its write (bench/RESULTS.md, issue 13).
constexpr std::size_t kStreamPoses = 32768;

// The kernel's outputs from pose i of a call of n poses.
simd::PoseOutput shifted(const IkBatchOutput& out, std::size_t i, std::size_t n) {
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

std::string item_name(const char* what, std::size_t i, std::size_t n) {
  return n == 1 ? std::string(what) : std::string(what) + "[" + std::to_string(i) + "]";
}

// How many items the general-pose IK and the FK kernels have done (detail::kernel_items).
std::atomic<std::uint64_t> kernel_item_count{0};

void count_kernel_items(std::size_t count) {
  if (count) kernel_item_count.fetch_add(count, std::memory_order_relaxed);
}

using RowMajor4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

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

// A robot with frames goes to the kernels in blocks this small (a multiple of every lane count,
// and a divisor of kChunk), so that its mapped poses (8 KB), or the poses and frames to map
// after the FK kernel, are still in L1 when they are used.
constexpr std::size_t kMappedBlock = 64;

// Blocks of this many items go to one thread at a time: a multiple of every lane count, and
// fixed, so which items the scalar tail of a block takes does not depend on the thread count.
constexpr std::size_t kChunk = 8192;

// Runs body(begin, end) over [0, n) in chunks, on the OpenMP team when that pays; body returns
// an error message (empty = none). The first chunk's error, in index order, is thrown. The team
// has at most one thread per chunk and kMaxThreads in all, whatever OMP_NUM_THREADS says (libgomp
// ends the process when it cannot start a thread).
template <class Body>
void over_chunks(std::size_t n, const Body& body) {
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  if (chunks <= 1 || omp_in_parallel() || omp_get_max_threads() == 1) {
    const std::string error = body(std::size_t(0), n);
    if (!error.empty()) throw InvalidArgument(error);
    return;
  }
  std::vector<std::string> errors(chunks);
  const long long count = static_cast<long long>(chunks);
  const int team = static_cast<int>(std::min<std::size_t>(
      {static_cast<std::size_t>(omp_get_max_threads()), chunks, static_cast<std::size_t>(kMaxThreads)}));
#pragma omp parallel for schedule(static) num_threads(team)
  for (long long c = 0; c < count; ++c) {
    const std::size_t begin = static_cast<std::size_t>(c) * kChunk;
    errors[static_cast<std::size_t>(c)] = body(begin, std::min(n, begin + kChunk));
  }
  for (const std::string& e : errors)
    if (!e.empty()) throw InvalidArgument(e);
}

}  // namespace

void branch_validity(const Robot& robot, const Eigen::Matrix3d& rotation, const double* positions, std::size_t n,
                     std::uint8_t* valid) {
  std::size_t done = 0;
  const Variant v = chosen_variant();
  // A non-finite rotation is left to the reference, which decides it pose by pose.
  if (v != Variant::kScalar && n >= 2 && rotation.allFinite()) {
    thread_local std::vector<double> buffer;
    done = run_kernel(v, make_setup(robot, robot.canonical_rotation(rotation)),
                      canonical_positions(robot, rotation, positions, n, buffer), n, valid);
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
  const Variant v = chosen_variant();
  // The kernel solves the canonical arm: a robot with frames has its poses mapped block by
  // block (map_poses; without frames the user's pose is the canonical one, and the kernel's own
  // check sees it). The kernel writes the user's angles (reversed joints' signs applied,
  // pose_kernel.hpp user_angle). The reference goes in as canonical angles, as solve_ik maps
  // it (its free angles at singularities are wrap(sign * reference) + offset there,
  // make_setup's wrap + offset here).
  const bool framed = !robot.identity_frames();
  const Vector6d canonical_ref = robot.to_canonical(ref);
  const simd::ValiditySetup setup =
      make_setup(robot, Eigen::Matrix3d::Identity(), reference ? canonical_ref.data() : nullptr);
  over_chunks(n, [&](std::size_t begin, std::size_t end) -> std::string {
    thread_local std::vector<double> mapped_poses;  // this thread's, one block
    mapped_poses.resize(16 * kMappedBlock);         // allocates on a thread's first call only
    double* const buffer = mapped_poses.data();
    std::size_t i = begin;
    while (i < end) {
      if (v != Variant::kScalar) {
        std::size_t done;
        if (!framed) {
          done = run_poses(v, setup, poses + 16 * i, end - i, shifted(out, i, n));
        } else {
          // Blocks of kMappedBlock that end where the chunks do (the whole batch comes here in
          // one piece when it runs on one thread), so the same poses fall to the scalar tail
          // whatever the thread count.
          const std::size_t block = std::min(end, (i / kMappedBlock + 1) * kMappedBlock) - i;
          const std::size_t checked = map_poses(robot, poses + 16 * i, block, buffer);
          done = run_poses(v, setup, buffer, checked, shifted(out, i, n));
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
  const Variant v = chosen_variant();
  const bool framed = !robot.identity_frames();  // as in the poses' overload
  const Vector6d canonical_ref = robot.to_canonical(ref);
  const simd::ValiditySetup setup =
      make_setup(robot, Eigen::Matrix3d::Identity(), reference ? canonical_ref.data() : nullptr);
  std::size_t done = 0;
  if (v != Variant::kScalar && n >= 2) {
    if (!framed) {
      done = run_rotations(v, setup, rotations, positions, n, shifted(out, 0, n));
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
        const std::size_t k =
            run_rotations(v, setup, mapped_rotations.data(), mapped_positions.data(), block, shifted(out, done, n));
        done += k;
        if (k < block) break;
      }
    }
  }
  count_kernel_items(done);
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
  const Variant v = chosen_variant();
  if (v != Variant::kScalar && n >= 2 && rotation.allFinite()) {
    thread_local std::vector<double> buffer;
    const double* pc = canonical_positions(robot, rotation, positions, n, buffer);
    done = run_positions(v, make_setup(robot, robot.canonical_rotation(rotation)), pc, n, shifted(out, 0, n));
  }
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = rotation;
  for (std::size_t i = done; i < n; ++i) {
    pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(positions + 3 * i);
    write_solution(solve_ik(robot, pose), i, out);
  }
}

void fk_batch(const Robot& robot, const double* q, std::size_t n, double* poses, double* frames, const char* what) {
  if (n == 0) return;
  const DHTable& dh = robot.dh();
  simd::FkSetup setup{};
  for (int j = 0; j < kJoints; ++j) {
    setup.sign[j] = robot.signs()[j];
    setup.offset[j] = dh.offset[j], setup.d[j] = dh.d[j], setup.a[j] = dh.a[j];
    setup.cos_alpha[j] = std::cos(dh.alpha[j]), setup.sin_alpha[j] = std::sin(dh.alpha[j]);
  }
  const Variant v = chosen_variant();
  // The kernel gives the canonical arm's frames 1..6 in its frame 0 (frame 0 = I), with each
  // joint's sign applied as Robot::frames does. A robot with frames then gets those of
  // Robot::frames / fk: frame k = (base mount) * kernel frame k, pose = (base mount) * kernel
  // pose * (flange tool), in blocks of kMappedBlock while they are in cache. The same products
  // as Robot::frames, grouped differently: they agree to rounding, not bit for bit.
  const bool framed = !robot.identity_frames();
  const Pose world_from_frame0 = robot.base() * robot.mount(), frame6_to_tool = robot.flange() * robot.tool();
  over_chunks(n, [&](std::size_t begin, std::size_t end) -> std::string {
    std::size_t i = begin;
    while (i < end) {
      if (v != Variant::kScalar) {
        // Without frames all of [i, end) at once; with them a block that ends where the
        // chunks do (as in solve_ik_batch).
        const std::size_t block = framed ? std::min(end, (i / kMappedBlock + 1) * kMappedBlock) - i : end - i;
        const std::size_t done = run_fk(v, setup, q + 6 * i, block, poses ? poses + 16 * i : nullptr,
                                        frames ? frames + 7 * 16 * i : nullptr);
        if (framed) {
          for (std::size_t k = i; k < i + done; ++k) {
            if (poses) {
              Eigen::Map<RowMajor4> p(poses + 16 * k);
              const Pose world = world_from_frame0 * Pose(p) * frame6_to_tool;
              p = world;
            }
            if (frames)
              for (int f = 0; f <= kJoints; ++f) {
                Eigen::Map<RowMajor4> t(frames + (7 * k + f) * 16);
                const Pose world = world_from_frame0 * Pose(t);
                t = world;
              }
          }
        }
        count_kernel_items(done);
        i += done;
        if (i >= end) break;
        if (done == block) continue;  // a whole block: the next one
      }
      const Vector6d qi = Eigen::Map<const Vector6d>(q + 6 * i);  // a copy, checked and then used
      if (!qi.allFinite()) return item_name(what, i, n) + " must be finite, got a NaN or infinite entry";
      const std::array<Pose, kJoints + 1> f = robot.frames(qi);
      // Robot::fk is frames(q)[6] * (flange tool), the same product: not the frames twice.
      if (poses) Eigen::Map<RowMajor4>(poses + 16 * i) = framed ? Pose(f[kJoints] * frame6_to_tool) : f[kJoints];
      if (frames)
        for (int k = 0; k <= kJoints; ++k) Eigen::Map<RowMajor4>(frames + (7 * i + k) * 16) = f[k];
      ++i;
    }
    return {};
  });
}

const char* simd_variant() { return kVariantNames[static_cast<int>(chosen_variant())]; }

namespace detail {
std::uint64_t kernel_items() { return kernel_item_count.load(std::memory_order_relaxed); }

void simd_atan2(const double* y, const double* x, std::size_t n, double* out) {
  for (std::size_t i = run_atan2(chosen_variant(), y, x, n, out); i < n; ++i) out[i] = std::atan2(y[i], x[i]);
}
}  // namespace detail

}  // namespace bezga
