// branch_validity(): builds the robot- and rotation-dependent constants once, runs the SIMD
// kernel (ik_kernel.hpp) compiled for the best instruction set this CPU has, and finishes
// the last n % lanes points (and everything, in a BEZGA_SIMD=scalar build) with solve_ik.
//
// Run-time override: the environment variable BEZGA_SIMD = scalar | sse2 | avx2 | avx512
// caps the variant (tests and benchmarks use it to compare them in one process). It can
// only lower the pick: a variant above what the CPU supports or the build compiled is never
// used, and other values are ignored. It is read on every call, which costs far less than
// a single pose of the scalar path.
#include <Eigen/Core>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "bezga/ik.hpp"
#include "angles_kernel.hpp"
#include "ik_kernel.hpp"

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
        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("fma"))
      return Variant::kAvx512;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return Variant::kAvx2;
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
    case Variant::kAvx512: return simd::branch_validity_avx512(setup, positions, n, valid);
    case Variant::kAvx2: return simd::branch_validity_avx2(setup, positions, n, valid);
    case Variant::kSse2: return simd::branch_validity_sse2(setup, positions, n, valid);
    case Variant::kScalar: break;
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

// Everything of solve_ik that depends on the robot and the rotation only, with the zero
// reference (free angles at singularities = 0 in joint terms, i.e. theta = offset).
simd::ValiditySetup make_setup(const Robot& robot, const Eigen::Matrix3d& rotation) {
  const Robot::Geometry& g = robot.geometry();
  const DHTable& dh = robot.dh();
  const JointLimits& limits = robot.canonical_limits();  // the kernels solve the canonical arm
  constexpr double kPi = simd::kPi;
  simd::ValiditySetup s{};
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
  s.a2_squared = g.a2 * g.a2;
  s.forearm_squared = g.forearm * g.forearm;
  s.cos_gamma_denominator = 2 * g.a2 * g.forearm;
  s.singular_theta1[0] = dh.offset[0];
  s.singular_theta1[1] = dh.offset[0] + kPi;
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

  s.singular_theta4 = dh.offset[3];
  for (int c5_sign = 0; c5_sign < 2; ++c5_sign) {
    const double t5 = c5_sign == 0 ? 0.0 : kPi;
    const Eigen::Matrix3d n0 = rot_x(dh.alpha[3]) * rot_z(t5) * rot_x(dh.alpha[4]);
    const Eigen::Matrix3d rows = n0.transpose() * rot_z(-dh.offset[3]);
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 3; ++c) s.singular_t6_rows[c5_sign][r][c] = rows(r, c);
  }

  for (int j = 0; j < kJoints; ++j) {
    simd::JointRange& range = s.joint[j];
    range.offset = dh.offset[j];
    range.lower = limits.lower[j] - kLimitTolerance;
    range.upper = limits.upper[j] + kLimitTolerance;
    // Robot::joint_within_limits then accepts every finite angle: its smallest alternative
    // at or above the lower edge is less than a turn (plus a few ulps) above it. The margin
    // kLimitTolerance dwarfs those ulps for limits of sane size.
    range.full_turn = range.upper - range.lower >= simd::kTwoPi + kLimitTolerance && std::abs(range.lower) < 1e3 &&
                      std::abs(range.upper) < 1e3;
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

// The executable objective's batch IK (angles_kernel.hpp); the tail and a scalar build go
// through solve_ik without a reference, which the kernel mirrors.
void branch_angles(const Robot& robot, const Eigen::Matrix3d& rotation, const double* positions, std::size_t n,
                   double* q, std::uint8_t* valid, std::uint8_t* singular) {
  std::size_t done = 0;
  const Variant v = chosen_variant();
  if (v != Variant::kScalar && n >= 2 && rotation.allFinite()) {
    const simd::ValiditySetup setup = make_setup(robot, robot.canonical_rotation(rotation));
    thread_local std::vector<double> buffer;
    const double* pc = canonical_positions(robot, rotation, positions, n, buffer);
#if defined(BEZGA_SIMD_DISPATCH)
    switch (v) {
      case Variant::kAvx512: done = simd::branch_angles_avx512(setup, pc, n, q, valid, singular); break;
      case Variant::kAvx2: done = simd::branch_angles_avx2(setup, pc, n, q, valid, singular); break;
      case Variant::kSse2: done = simd::branch_angles_sse2(setup, pc, n, q, valid, singular); break;
      case Variant::kScalar: break;
    }
#elif defined(BEZGA_SIMD_NATIVE)
    done = simd::branch_angles_native(setup, pc, n, q, valid, singular);
#else
    (void)setup;
    (void)pc;
#endif
    // Canonical angles back to the user's: a reversed joint's angle changes sign (wrapped
    // again into (-pi, pi], as solve_ik gives it).
    const Joints& sign = robot.signs();
    for (int j = 0; j < kJoints; ++j) {
      if (sign[j] > 0) continue;
      for (std::size_t k = 0; k < done * kBranches; ++k) q[k * kJoints + j] = wrap_angle(-q[k * kJoints + j]);
    }
  }
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = rotation;
  for (std::size_t i = done; i < n; ++i) {
    pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(positions + 3 * i);
    const IkSolution s = solve_ik(robot, pose);
    for (int b = 0; b < kBranches; ++b) {
      for (int j = 0; j < kJoints; ++j) q[(i * kBranches + b) * kJoints + j] = s.q[b][j];
      valid[i * kBranches + b] = s.valid[b];
      singular[i * kBranches + b] = s.singular[b];
    }
  }
}

const char* simd_variant() { return kVariantNames[static_cast<int>(chosen_variant())]; }

}  // namespace bezga
