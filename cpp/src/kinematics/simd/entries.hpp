#pragma once
// The entry points of every kernel for one instruction set: each ik_<arch>.cpp includes this
// once, with its own compiler flags, and names its suffix and xsimd architecture.
#include "atan2.hpp"
#include "fk_kernel.hpp"
#include "ik_kernel.hpp"
#include "pose_kernel.hpp"

#define BEZGA_SIMD_ENTRIES(suffix, Arch)                                                                             \
  std::size_t branch_validity_##suffix(const ValiditySetup& setup, const double* positions, std::size_t n,           \
                                       std::uint8_t* valid) {                                                        \
    return ValidityKernel<Arch>::run(setup, positions, n, valid);                                                    \
  }                                                                                                                  \
  std::size_t solve_poses_##suffix(const ValiditySetup& setup, const double* poses, std::size_t n,                   \
                                   const PoseOutput& out) {                                                          \
    return PoseKernel<Arch>::run_poses(setup, poses, n, out);                                                        \
  }                                                                                                                  \
  std::size_t solve_rotations_##suffix(const ValiditySetup& setup, const double* rotations, const double* positions, \
                                       std::size_t n, const PoseOutput& out) {                                       \
    return PoseKernel<Arch>::run_rotations(setup, rotations, positions, n, out);                                     \
  }                                                                                                                  \
  std::size_t solve_positions_##suffix(const ValiditySetup& setup, const double* positions, std::size_t n,           \
                                       const PoseOutput& out) {                                                      \
    return PoseKernel<Arch>::run_positions(setup, positions, n, out);                                                \
  }                                                                                                                  \
  std::size_t fk_##suffix(const FkSetup& setup, const double* q, std::size_t n, double* poses, double* frames) {     \
    return FkKernel<Arch>::run(setup, q, n, poses, frames);                                                          \
  }                                                                                                                  \
  std::size_t atan2_##suffix(const double* y, const double* x, std::size_t n, double* out) {                         \
    return Atan2<Arch>::run(y, x, n, out);                                                                           \
  }
