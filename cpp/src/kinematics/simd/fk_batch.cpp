// The batch FK: fk_batch() runs the FK kernel (fk_kernel.hpp) compiled for the best
// instruction set this CPU has (variant.cpp), carries its canonical frames into the world for
// a robot with frames, and finishes the last n % lanes vectors (and everything, in a
// BEZGA_SIMD=scalar build) with the scalar reference (Robot::frames).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <string>

#include "batch_common.hpp"
#include "bezga/kinematics/fk.hpp"
#include "kernel_table.hpp"
#include "setup.hpp"

namespace bezga {

using simd::KernelTable;
using simd::RowMajor4;

void fk_batch(const Robot& robot, const double* q, std::size_t n, double* poses, double* frames, const char* what) {
  if (n == 0) return;
  const simd::FkSetup setup = simd::make_fk_setup(robot);
  const simd::Variant v = simd::chosen_variant();
  // The kernel gives the canonical arm's frames 1..6 in its frame 0 (frame 0 = I), with each
  // joint's sign applied as Robot::frames does. A robot with frames then gets those of
  // Robot::frames / fk: frame k = (base mount) * kernel frame k, pose = (base mount) * kernel
  // pose * (flange tool), in blocks of kMappedBlock while they are in cache. The same products
  // as Robot::frames, grouped differently: they agree to rounding, not bit for bit.
  const bool framed = !robot.identity_frames();
  const Pose world_from_frame0 = robot.base() * robot.mount(), frame6_to_tool = robot.flange() * robot.tool();
  simd::over_chunks(n, [&](std::size_t begin, std::size_t end) -> std::string {
    std::size_t i = begin;
    while (i < end) {
      if (v != simd::Variant::kScalar) {
        // Without frames all of [i, end) at once; with them a block that ends where the
        // chunks do (as in solve_ik_batch).
        const std::size_t block =
            framed ? std::min(end, (i / simd::kMappedBlock + 1) * simd::kMappedBlock) - i : end - i;
        const std::size_t done = simd::run(v, &KernelTable::fk, setup, q + 6 * i, block,
                                           poses ? poses + 16 * i : nullptr, frames ? frames + 7 * 16 * i : nullptr);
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
        simd::count_kernel_items(done);
        i += done;
        if (i >= end) break;
        if (done == block) continue;  // a whole block: the next one
      }
      const Vector6d qi = Eigen::Map<const Vector6d>(q + 6 * i);  // a copy, checked and then used
      if (!qi.allFinite()) return simd::item_name(what, i, n) + " must be finite, got a NaN or infinite entry";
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

}  // namespace bezga
