// solve_ik_batch on n random poses of a preset, twice; the second call sits between two
// getppid() calls, the markers bench/tools/step_count.c counts between. Instructions per pose are
// the difference of two pose counts over the difference of the counts (that cancels the call's
// set-up): bench/RESULTS.md, "General-pose IK and FK".
//
//   BEZGA_SIMD=avx512 OMP_NUM_THREADS=1 build/step_count build/ctest/bench/ik_instructions abb-irb2400 64 [reference]
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/robot.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s PRESET N [reference]\n", argv[0]);
    return 2;
  }
  const bezga::Robot robot = bezga::Robot::preset(argv[1]);
  const std::size_t n = std::strtoul(argv[2], nullptr, 10);
  const bool with_reference = argc > 3 && std::string(argv[3]) == "reference";
  // Joint vectors uniform in the limits (clipped to +-pi), and their poses.
  std::mt19937_64 rng(13);
  std::vector<double> poses(16 * n);
  for (std::size_t i = 0; i < n; ++i) {
    bezga::Vector6d q;
    for (int j = 0; j < 6; ++j)
      q[j] = std::uniform_real_distribution<double>(std::max(robot.limits().lower[j], -3.14159),
                                                    std::min(robot.limits().upper[j], 3.14159))(rng);
    const bezga::Pose t = robot.fk(q);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) poses[16 * i + 4 * r + c] = t(r, c);
  }
  // Outputs as NumPy allocates them: 16 bytes past a 64-byte line.
  std::vector<double> q(48 * n + 8);
  std::vector<std::uint8_t> valid(8 * n), reachable(8 * n), singular(8 * n);
  const bezga::IkBatchOutput out{q.data() + 2, valid.data(), reachable.data(), singular.data()};
  const double reference[6] = {0.1, -0.2, 0.3, 0.4, -0.5, 0.6};
  bezga::solve_ik_batch(robot, poses.data(), n, out, with_reference ? reference : nullptr);  // warm
  syscall(SYS_getppid);
  bezga::solve_ik_batch(robot, poses.data(), n, out, with_reference ? reference : nullptr);
  syscall(SYS_getppid);
  int any = 0;
  for (std::uint8_t v : valid) any += v;
  std::printf("%d valid branches\n", any);
  return 0;
}
