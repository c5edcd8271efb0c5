#pragma once
// The kernels of one instruction set as a KernelTable: each ik_<arch>.cpp includes this once,
// with its own compiler flags, and returns kernel_table<Arch>() from its kernels_<arch>().
#include "arm_angle_kernel.hpp"
#include "arm_angle_psi_kernel.hpp"
#include "atan2.hpp"
#include "fk_kernel.hpp"
#include "ik_kernel.hpp"
#include "kernel_table.hpp"
#include "panda_kernel.hpp"
#include "pose_kernel.hpp"
#include "three_parallel_kernel.hpp"

namespace bezga::simd {
namespace {  // internal linkage, as the kernels: each ik_<arch>.cpp has its own

template <class Arch>
constexpr KernelTable kernel_table() {
  return {&ValidityKernel<Arch>::run,
          &PoseKernel<Arch>::run_poses,
          &PoseKernel<Arch>::run_rotations,
          &PoseKernel<Arch>::run_positions,
          &FkKernel<Arch>::run,
          &Atan2<Arch>::run,
          &ThreeParallelKernel<Arch>::run_poses,
          &ThreeParallelKernel<Arch>::run_rotations,
          &ThreeParallelKernel<Arch>::run_positions,
          &ArmAngleKernel<Arch>::run_poses,
          &ArmAngleKernel<Arch>::run_rotations,
          &ArmAngleKernel<Arch>::run_positions,
          &PandaKernel<Arch>::run_poses,
          &PandaKernel<Arch>::run_rotations,
          &PandaKernel<Arch>::run_positions,
          &ArmAnglePsiKernel<Arch>::run};
}

}  // namespace
}  // namespace bezga::simd
