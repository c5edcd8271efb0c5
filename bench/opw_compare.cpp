// bezga's batch IK against opw_kinematics (Jmeyer1292/opw_kinematics, header-only C++, the
// analytic OPW solver of ROS-Industrial), on the same poses, in the same process.
// Built only when the CMake cache variable BEZGA_OPW_KINEMATICS_INCLUDE points at an
// opw_kinematics checkout's include/ folder; no line of it is in this repository:
//
//   git clone https://github.com/Jmeyer1292/opw_kinematics /tmp/opw_kinematics
//   cmake -S . -B build/opw -G Ninja -DCMAKE_BUILD_TYPE=Release -DBEZGA_BUILD_BENCH=ON \
//         -DBEZGA_OPW_KINEMATICS_INCLUDE=/tmp/opw_kinematics/include && cmake --build build/opw --target opw_compare
//   OMP_NUM_THREADS=1 taskset -c 0 build/opw/bench/opw_compare --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
//
// The arm is opw_kinematics' own example, the ABB IRB 2400 (a1 0.100, a2 -0.135, b 0, c1 0.615,
// c2 0.705, c3 0.755, c4 0.085), on both sides from the same seven numbers (bezga through
// Robot::from_opw), with ABB's joint limits. Poses: FK of 1 M joint vectors uniform in the limits
// (clipped to +-pi). What is timed, per pose:
//   BM_OpwInverse           opw_kinematics::inverse: the eight solutions' angles, nothing else
//                           (no limits, no reachability flag: NaN where out of reach);
//   BM_OpwInverseLimits     the same plus what bezga's answer also holds: each angle wrapped
//                           into (-pi, pi], every solution tested finite and within the limits
//                           (a loop of ours, as opw_kinematics' isValid + a limit test would be);
//   BM_BezgaBatch           bezga::solve_ik_batch on the SIMD kernel this CPU runs: angles of
//                           the eight branches, valid (within limits), reachable, singular flags;
//   BM_BezgaScalarLoop      bezga::solve_ik per pose.
// Before timing, both answers are checked on the first 100 000 poses: every finite opw solution
// and every reachable bezga branch reproduces its pose (FK residual printed), and both find the
// same number of in-limit solutions per pose.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <opw_kinematics/opw_kinematics.h>

#include "bezga/core/math.hpp"
#include "bezga/kinematics/fk.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/robot.hpp"

namespace {

using bezga::kPi;
constexpr double kDeg = kPi / 180.0;
constexpr std::size_t kPoses = 1'000'000;

bezga::OpwParameters irb2400_opw() {
  bezga::OpwParameters p;
  p.a1 = 0.100, p.a2 = -0.135, p.b = 0, p.c1 = 0.615, p.c2 = 0.705, p.c3 = 0.755, p.c4 = 0.085;
  p.offsets = {0, 0, -kPi / 2, 0, 0, 0};  // opw_kinematics' make_abb2400: joint 3 offset -pi/2
  return p;
}

bezga::JointLimits irb2400_limits() {
  bezga::JointLimits lim;
  const double lo[6] = {-180, -100, -60, -200, -120, -400}, hi[6] = {180, 110, 65, 200, 120, 400};
  for (int j = 0; j < 6; ++j) lim.lower[j] = lo[j] * kDeg, lim.upper[j] = hi[j] * kDeg;
  return lim;
}

opw_kinematics::Parameters<double> to_opw(const bezga::OpwParameters& p) {
  opw_kinematics::Parameters<double> o;
  o.a1 = p.a1, o.a2 = p.a2, o.b = p.b, o.c1 = p.c1, o.c2 = p.c2, o.c3 = p.c3, o.c4 = p.c4;
  for (int j = 0; j < 6; ++j) o.offsets[j] = p.offsets[j], o.sign_corrections[j] = static_cast<signed char>(p.signs[j]);
  return o;
}

struct Setup {
  bezga::Robot robot = bezga::Robot::from_opw(irb2400_opw(), irb2400_limits(), "irb2400");
  opw_kinematics::Parameters<double> opw = to_opw(irb2400_opw());
  std::vector<double> poses;                                  // n x 16, row-major
  std::vector<opw_kinematics::Transform<double>> isometries;  // the same poses, as opw takes them
};

const Setup& setup() {
  static const Setup s = [] {
    Setup s;
    std::mt19937_64 rng(13);
    std::vector<double> q(6 * kPoses);
    for (std::size_t i = 0; i < kPoses; ++i)
      for (int j = 0; j < 6; ++j) {
        std::uniform_real_distribution<double> u(std::max(s.robot.limits().lower[j], -3.14159),
                                                 std::min(s.robot.limits().upper[j], 3.14159));
        q[6 * i + j] = u(rng);
      }
    s.poses.resize(16 * kPoses);
    bezga::fk_batch(s.robot, q.data(), kPoses, s.poses.data());
    s.isometries.resize(kPoses);
    for (std::size_t i = 0; i < kPoses; ++i) {
      Eigen::Matrix4d m;
      for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = s.poses[16 * i + k];
      s.isometries[i].matrix() = m;
    }
    return s;
  }();
  return s;
}

// Wrapped into (-pi, pi], finite and within [lower, upper] at some 2 pi alternative.
bool within_limits(double* q, const bezga::JointLimits& lim) {
  for (int j = 0; j < 6; ++j) {
    if (!std::isfinite(q[j])) return false;
    double a = std::remainder(q[j], 2 * kPi);
    if (a <= -kPi) a += 2 * kPi;
    q[j] = a;
    const double lifted = a + 2 * kPi * std::ceil((lim.lower[j] - a) / (2 * kPi));
    if (!((a >= lim.lower[j] && a <= lim.upper[j]) || lifted <= lim.upper[j])) return false;
  }
  return true;
}

double residual(const bezga::Robot& robot, const double* q, const double* pose) {
  const bezga::Pose t = robot.fk(Eigen::Map<const bezga::Vector6d>(q));
  double worst = 0;
  for (int k = 0; k < 16; ++k) worst = std::max(worst, std::abs(t(k / 4, k % 4) - pose[k]));
  return worst;
}

void cross_check() {
  const Setup& s = setup();
  const std::size_t n = 100'000;
  std::vector<double> q(48 * n);
  std::vector<std::uint8_t> valid(8 * n), reachable(8 * n);
  bezga::solve_ik_batch(s.robot, s.poses.data(), n,
                        bezga::IkBatchOutput{q.data(), valid.data(), reachable.data(), nullptr});
  double worst_opw = 0, worst_bezga = 0;
  std::size_t count_opw = 0, count_bezga = 0, differ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double sol[48];
    opw_kinematics::inverse(s.opw, s.isometries[i], sol);
    int in_opw = 0, in_bezga = 0;
    for (int b = 0; b < 8; ++b) {
      if (within_limits(sol + 6 * b, s.robot.limits())) {
        ++in_opw;
        worst_opw = std::max(worst_opw, residual(s.robot, sol + 6 * b, &s.poses[16 * i]));
      }
      if (reachable[8 * i + b])
        worst_bezga = std::max(worst_bezga, residual(s.robot, &q[48 * i + 6 * b], &s.poses[16 * i]));
      in_bezga += valid[8 * i + b];
    }
    count_opw += in_opw, count_bezga += in_bezga, differ += in_opw != in_bezga;
  }
  std::printf(
      "cross-check on %zu poses (bezga kernel %s): in-limit solutions %zu (opw_kinematics) and %zu (bezga), "
      "poses whose counts differ %zu; worst FK residual %.2g (opw) and %.2g (bezga)\n",
      n, bezga::simd_variant(), count_opw, count_bezga, differ, worst_opw, worst_bezga);
}

void BM_OpwInverse(benchmark::State& state) {
  const Setup& s = setup();
  std::vector<double> out(48 * kPoses);
  for (auto _ : state) {
    for (std::size_t i = 0; i < kPoses; ++i) opw_kinematics::inverse(s.opw, s.isometries[i], &out[48 * i]);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["poses/s"] = benchmark::Counter(double(kPoses), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_OpwInverseLimits(benchmark::State& state) {
  const Setup& s = setup();
  std::vector<double> out(48 * kPoses);
  std::vector<std::uint8_t> valid(8 * kPoses);
  for (auto _ : state) {
    for (std::size_t i = 0; i < kPoses; ++i) {
      opw_kinematics::inverse(s.opw, s.isometries[i], &out[48 * i]);
      for (int b = 0; b < 8; ++b) valid[8 * i + b] = within_limits(&out[48 * i + 6 * b], s.robot.limits());
    }
    benchmark::DoNotOptimize(valid.data());
    benchmark::ClobberMemory();
  }
  state.counters["poses/s"] = benchmark::Counter(double(kPoses), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_BezgaBatch(benchmark::State& state) {
  const Setup& s = setup();
  std::vector<double> q(48 * kPoses);
  std::vector<std::uint8_t> valid(8 * kPoses), reachable(8 * kPoses), singular(8 * kPoses);
  const bezga::IkBatchOutput out{q.data(), valid.data(), reachable.data(), singular.data()};
  for (auto _ : state) {
    bezga::solve_ik_batch(s.robot, s.poses.data(), kPoses, out);
    benchmark::DoNotOptimize(valid.data());
    benchmark::ClobberMemory();
  }
  state.counters["poses/s"] = benchmark::Counter(double(kPoses), benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(bezga::simd_variant());
}

void BM_BezgaScalarLoop(benchmark::State& state) {
  const Setup& s = setup();
  std::size_t any = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < kPoses; ++i) {
      const bezga::Pose t = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(&s.poses[16 * i]);
      any += bezga::solve_ik(s.robot, t).valid[0];
    }
    benchmark::DoNotOptimize(any);
  }
  state.counters["poses/s"] = benchmark::Counter(double(kPoses), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_OpwInverse)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpwInverseLimits)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BezgaBatch)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BezgaScalarLoop)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  cross_check();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
