// IK throughput (issue 2): poses per second of branch_validity() on each SIMD variant this
// CPU runs (forced through BEZGA_SIMD), and of the scalar solve_ik() loop it replaces.
// Points: uniform in a 1 m box around the arm, x, y in [-0.5, 0.5], z in [0, 1], R = I,
// preset paper-limited; single thread. BM_Preset*: every preset, with and without base and tool.
//
//   taskset -c 0 bench_ik --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
//   bench_ik --dump_points=FILE  writes the 100000 points and their validity (kernel and
//                                solve_ik) as CSV, for bench/numpy_ik.py to check against.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "bezga/ik.hpp"
#include "bezga/robot.hpp"

namespace {

using bezga::kBranches;

std::vector<double> box_points(std::size_t n) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> xy(-0.5, 0.5), z(0.0, 1.0);
  std::vector<double> p(3 * n);
  for (std::size_t i = 0; i < n; ++i) p[3 * i] = xy(rng), p[3 * i + 1] = xy(rng), p[3 * i + 2] = z(rng);
  return p;
}

void branch_validity_on(benchmark::State& state, const std::string& variant) {
  setenv("BEZGA_SIMD", variant.c_str(), 1);
  const bezga::Robot robot = bezga::Robot::preset("paper-limited");
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const std::vector<double> points = box_points(n);
  std::vector<std::uint8_t> valid(kBranches * n);
  if (variant != bezga::simd_variant()) state.SkipWithError("variant not available");
  for (auto _ : state) {
    bezga::branch_validity(robot, Eigen::Matrix3d::Identity(), points.data(), n, valid.data());
    benchmark::DoNotOptimize(valid.data());
    benchmark::ClobberMemory();
  }
  state.counters["poses/s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(bezga::simd_variant());
  unsetenv("BEZGA_SIMD");
}

void scalar_solve_ik(benchmark::State& state) {
  const bezga::Robot robot = bezga::Robot::preset("paper-limited");
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const std::vector<double> points = box_points(n);
  bezga::Pose pose = bezga::Pose::Identity();
  for (auto _ : state) {
    int any = 0;
    for (std::size_t i = 0; i < n; ++i) {
      pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(&points[3 * i]);
      const bezga::IkSolution s = bezga::solve_ik(robot, pose);
      any += s.valid[0];
    }
    benchmark::DoNotOptimize(any);
  }
  state.counters["poses/s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}

// Per preset (issue 12): branch_validity and solve_ik on points around each arm (the box
// scaled by its upper arm + forearm), as the preset comes ("flange": its own conventions, joint
// signs included) and mounted with a base and a tool ("framed"): the mapping layer's cost.
bezga::Robot preset_robot(const std::string& name, bool framed) {
  bezga::Robot robot = bezga::Robot::preset(name);
  if (!framed) return robot;
  bezga::Pose base = bezga::Pose::Identity(), tool = bezga::Pose::Identity();
  base.topLeftCorner<3, 3>() = bezga::rpy_to_rotation(0.0, 0.0, 0.7);
  base.topRightCorner<3, 1>() = Eigen::Vector3d(0.3, -0.2, 0.1);
  tool.topRightCorner<3, 1>() = Eigen::Vector3d(0.0, 0.02, 0.1);
  return robot.with_base(base).with_tool(tool);
}

std::vector<double> preset_points(const bezga::Robot& robot, std::size_t n) {
  const double scale = robot.geometry().a2 + robot.geometry().forearm;
  std::vector<double> p = box_points(n);
  const Eigen::Vector3d origin = robot.frames(bezga::Vector6d::Zero())[0].topRightCorner<3, 1>();
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) p[3 * i + k] = origin[k] + scale * p[3 * i + k];
  return p;
}

void preset_validity(benchmark::State& state, const std::string& name, bool framed) {
  const bezga::Robot robot = preset_robot(name, framed);
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const std::vector<double> points = preset_points(robot, n);
  std::vector<std::uint8_t> valid(kBranches * n);
  for (auto _ : state) {
    bezga::branch_validity(robot, Eigen::Matrix3d::Identity(), points.data(), n, valid.data());
    benchmark::DoNotOptimize(valid.data());
    benchmark::ClobberMemory();
  }
  std::size_t any = 0;
  for (auto v : valid) any += v;
  state.counters["poses/s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["valid%"] = 100.0 * double(any) / double(valid.size());
  state.SetLabel(bezga::simd_variant());
}

void preset_solve_ik(benchmark::State& state, const std::string& name, bool framed) {
  const bezga::Robot robot = preset_robot(name, framed);
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const std::vector<double> points = preset_points(robot, n);
  bezga::Pose pose = bezga::Pose::Identity();
  for (auto _ : state) {
    int any = 0;
    for (std::size_t i = 0; i < n; ++i) {
      pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(&points[3 * i]);
      any += bezga::solve_ik(robot, pose).valid[0];
    }
    benchmark::DoNotOptimize(any);
  }
  state.counters["poses/s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}

int dump_points(const char* path) {
  const bezga::Robot robot = bezga::Robot::preset("paper-limited");
  const std::size_t n = 100000;
  const std::vector<double> points = box_points(n);
  std::vector<std::uint8_t> valid(kBranches * n);
  bezga::branch_validity(robot, Eigen::Matrix3d::Identity(), points.data(), n, valid.data());
  std::FILE* f = std::fopen(path, "w");
  if (!f) return std::perror(path), 1;
  std::fprintf(f, "# preset paper-limited, R = I, kernel %s\nx,y,z", bezga::simd_variant());
  for (int b = 0; b < kBranches; ++b) std::fprintf(f, ",kernel%d", b);
  for (int b = 0; b < kBranches; ++b) std::fprintf(f, ",reference%d", b);
  std::fprintf(f, "\n");
  bezga::Pose pose = bezga::Pose::Identity();
  for (std::size_t i = 0; i < n; ++i) {
    std::fprintf(f, "%.17g,%.17g,%.17g", points[3 * i], points[3 * i + 1], points[3 * i + 2]);
    for (int b = 0; b < kBranches; ++b) std::fprintf(f, ",%d", valid[kBranches * i + b]);
    pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(&points[3 * i]);
    const bezga::IkSolution s = bezga::solve_ik(robot, pose);
    for (int b = 0; b < kBranches; ++b) std::fprintf(f, ",%d", int(s.valid[b]));
    std::fprintf(f, "\n");
  }
  std::fclose(f);
  std::printf("wrote %zu points to %s (kernel %s)\n", n, path, bezga::simd_variant());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], "--dump_points=", 14) == 0) return dump_points(argv[i] + 14);

  // The variants this machine runs: forcing a higher one falls back, so it would repeat a lower one.
  for (const char* v : {"avx512", "avx2", "sse2", "scalar"}) {
    setenv("BEZGA_SIMD", v, 1);
    const bool runs = std::string(bezga::simd_variant()) == v;
    unsetenv("BEZGA_SIMD");
    if (!runs) continue;
    benchmark::RegisterBenchmark((std::string("BM_BranchValidity/") + v).c_str(), branch_validity_on, std::string(v))
        ->Arg(1000)
        ->Arg(100000)
        ->Unit(benchmark::kMicrosecond);
  }
  benchmark::RegisterBenchmark("BM_SolveIkScalarLoop", scalar_solve_ik)->Arg(1000)->Arg(100000)->Unit(benchmark::kMicrosecond);
  for (const std::string& name : bezga::Robot::preset_names())
    for (const bool framed : {false, true}) {
      const std::string tag = name + (framed ? "/framed" : "/flange");
      benchmark::RegisterBenchmark(("BM_PresetValidity/" + tag).c_str(), preset_validity, name, framed)
          ->Arg(1000)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("BM_PresetSolveIk/" + tag).c_str(), preset_solve_ik, name, framed)
          ->Arg(1000)
          ->Unit(benchmark::kMicrosecond);
    }

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
