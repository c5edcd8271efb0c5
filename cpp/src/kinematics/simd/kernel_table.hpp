#pragma once
// The batch kernels of one instruction set as one table of entry points, and run(), the one
// way the batch entry points call them. Each entry handles the largest multiple of its lane
// count not above n (or stops earlier, before a block it refuses: see the kernel's header) and
// returns how many items it did; the caller finishes the rest with the scalar reference.
#include <cstddef>
#include <cstdint>

#include "kernel_inputs.hpp"
#include "variant.hpp"

namespace bezga::simd {

struct KernelTable {
  // ik_kernel.hpp: one rotation, n positions (n x 3), the 8-branch validity (n x 8).
  std::size_t (*branch_validity)(const ValiditySetup& setup, const double* positions, std::size_t n,
                                 std::uint8_t* valid);
  // pose_kernel.hpp: general poses, n x 16 (row-major 4x4). Every pose is checked as
  // check_pose() does (finite, last row 0 0 0 1, orthonormal rotation, no reflection) on the
  // copy that is then solved, so what is checked is what is used. Stops before the first block
  // holding a pose that fails.
  std::size_t (*solve_poses)(const ValiditySetup& setup, const double* poses, std::size_t n, const PoseOutput& out);
  // pose_kernel.hpp: separate rotations (n x 9, row-major 3x3, trusted: made by the library)
  // and positions (n x 3).
  std::size_t (*solve_rotations)(const ValiditySetup& setup, const double* rotations, const double* positions,
                                 std::size_t n, const PoseOutput& out);
  // pose_kernel.hpp: one rotation for all (setup.r_prime, setup.wrist_offset), positions n x 3.
  std::size_t (*solve_positions)(const ValiditySetup& setup, const double* positions, std::size_t n,
                                 const PoseOutput& out);
  // fk_kernel.hpp: q n x 6; poses n x 16 (row-major 4x4); frames (optional) n x 7 x 16 (base,
  // then after each joint), written when not null. Each block of lanes is checked finite on the
  // copy that is then used; stops before the first block with a non-finite entry.
  std::size_t (*fk)(const FkSetup& setup, const double* q, std::size_t n, double* poses, double* frames);
  // atan2.hpp: out[i] = atan2(y[i], x[i]), for the accuracy test (detail::simd_atan2).
  std::size_t (*atan2)(const double* y, const double* x, std::size_t n, double* out);
  // three_parallel_kernel.hpp: solve_poses, solve_rotations and solve_positions for the
  // three-parallel-axes family (robot.hpp, IkFamily), with the same contracts.
  std::size_t (*three_parallel_poses)(const ValiditySetup& setup, const double* poses, std::size_t n,
                                      const PoseOutput& out);
  std::size_t (*three_parallel_rotations)(const ValiditySetup& setup, const double* rotations, const double* positions,
                                          std::size_t n, const PoseOutput& out);
  std::size_t (*three_parallel_positions)(const ValiditySetup& setup, const double* positions, std::size_t n,
                                          const PoseOutput& out);
  // arm_angle_kernel.hpp: the same three for the sub-arm of an S-R-S arm with joint 7 held
  // (IkFamily::kHeldJoint7 on an arm-angle arm: ValiditySetup::arm_angle).
  std::size_t (*arm_angle_poses)(const ValiditySetup& setup, const double* poses, std::size_t n, const PoseOutput& out);
  std::size_t (*arm_angle_rotations)(const ValiditySetup& setup, const double* rotations, const double* positions,
                                     std::size_t n, const PoseOutput& out);
  std::size_t (*arm_angle_positions)(const ValiditySetup& setup, const double* positions, std::size_t n,
                                     const PoseOutput& out);
  // panda_kernel.hpp: the same three for the Panda's sub-arm (ValiditySetup::panda).
  std::size_t (*panda_poses)(const ValiditySetup& setup, const double* poses, std::size_t n, const PoseOutput& out);
  std::size_t (*panda_rotations)(const ValiditySetup& setup, const double* rotations, const double* positions,
                                 std::size_t n, const PoseOutput& out);
  std::size_t (*panda_positions)(const ValiditySetup& setup, const double* positions, std::size_t n,
                                 const PoseOutput& out);
  // arm_angle_psi_kernel.hpp: a seven-joint S-R-S arm (the iiwa) at a given arm angle per pose,
  // every branch's seven angles (ArmAnglePsiInput, SevenJointOutput), the largest multiple of the
  // lane count; the inputs are trusted (checked and mapped by redundant_batch.cpp).
  std::size_t (*arm_angle_at_psi)(const ArmAnglePsiSetup& setup, const ArmAnglePsiInput& in, std::size_t n,
                                  const SevenJointOutput& out);
};

// The tables of the compiled variants, one per ik_<arch>.cpp (entries.hpp).
const KernelTable& kernels_sse2();
const KernelTable& kernels_avx2();
const KernelTable& kernels_avx512();
const KernelTable& kernels_native();

// The kernels of variant v; nullptr for the scalar variant, whose work the caller does.
const KernelTable* kernels_for(Variant v);

// Entry `entry` of variant v on args: how many items it did, 0 for the scalar variant.
//   run(v, &KernelTable::fk, setup, q, n, poses, frames)
template <class Entry, class... Args>
std::size_t run(Variant v, Entry KernelTable::*entry, const Args&... args) {
  const KernelTable* table = kernels_for(v);
  return table ? (table->*entry)(args...) : 0;
}

}  // namespace bezga::simd
