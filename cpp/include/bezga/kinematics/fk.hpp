#pragma once
// Forward kinematics. One joint vector: Robot::fk (the tool's world pose) and Robot::frames
// (the canonical D-H frames, robot.hpp). Many: fk_batch, on the SIMD kernel.
#include <cstddef>

#include "bezga/kinematics/robot.hpp"

namespace bezga {

// Forward kinematics of n joint vectors (n x 6) on the SIMD kernel (simd/fk_kernel.hpp) picked
// for this CPU (simd_variant(), ik.hpp): one sincos per joint, the D-H products unrolled; poses
// (n x 16 row-major 4x4, or null) and, when frames is not null, the frames 0..6 of
// Robot::frames (n x 7 x 16) for link geometry. Agrees with Robot::fk / frames to an ulp or
// two. Each vector is checked finite on the copy that is used: InvalidArgument naming
// `what`[i] (or `what` when n = 1) for the first that is not. Large batches run on the OpenMP
// team (not when called inside a parallel region), with the same result whatever the thread
// count.
void fk_batch(const Robot& robot, const double* q, std::size_t n, double* poses, double* frames = nullptr,
              const char* what = "q");

}  // namespace bezga
