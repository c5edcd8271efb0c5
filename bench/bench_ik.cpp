// IK throughput: poses per second of branch_validity() on each SIMD variant this
// CPU runs (forced through BEZGA_SIMD), and of the scalar solve_ik() loop it replaces.
// Points: uniform in a 1 m box around the arm, x, y in [-0.5, 0.5], z in [0, 1], R = I,
// preset paper-limited; single thread. BM_Preset*: every preset, with and without base and tool.
//
//   taskset -c 0 bench_ik --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
//   bench_ik --dump_points=FILE  writes the 100000 points and their validity (kernel and
//                                solve_ik) as CSV, for bench/numpy_ik.py to check against.
//
// General poses: BM_PoseIk/<variant>/<robot> is solve_ik_batch (all eight branches,
// angles, valid/reachable/singular, the pose checks) on random poses, BM_PoseIkReference the
// same with a reference, BM_SolveIkPoseLoop the scalar solve_ik loop on the same poses, and
// BM_Fk/<variant>/<robot> fk_batch against BM_FkScalarLoop (Robot::fk per vector). Robots:
// "paper-limited" and "irb2400" (an ABB IRB 2400 D-H table built from its published OPW
// parameters, bench/bench_pose_ik.py), and "kr6" / "kr6-framed" (a preset with reversed joints,
// and the same with a base and a tool: the mapped robots, see bench_robot). The poses are FK of joint vectors uniform
// in the limits (clipped to +-pi), 100000 of them, or, with --poses_dir=DIR (bench/bench_pose_ik.py),
// DIR/<robot>.poses.f64 and DIR/<robot>.q.f64 (raw float64, n x 16 and n x 6) so that every
// implementation in that script's run times the same poses.
//   OMP_NUM_THREADS=1 taskset -c 0 bench_ik --benchmark_filter='Pose|Fk' --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "bezga/core/math.hpp"
#include "bezga/kinematics/fk.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/robot.hpp"

namespace {

using bezga::kBranches;

// Robot::fk per vector (Eigen 4x4 products), row by row: q n x 6, poses n x 16 (row-major 4x4).
void fk_each(const bezga::Robot& robot, const double* q, std::size_t n, double* poses) {
  for (std::size_t i = 0; i < n; ++i)
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(poses + 16 * i) =
        robot.fk(Eigen::Map<const bezga::Vector6d>(q + 6 * i));
}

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

// Per preset: branch_validity and solve_ik on points around each arm (the box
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

// An ABB IRB 2400 as a standard D-H table from its OPW parameters (a1 0.100, a2 -0.135, b 0,
// c1 0.615, c2 0.705, c3 0.755, c4 0.085 m; limits from ABB's product specification, degrees:
// +-180, -100..110, -60..65, +-200, +-120, +-400). Home (q = 0): upper arm vertical,
// forearm and flange pointing along +x, flange centre at (0.940, 0, 1.455).
bezga::Robot irb2400() {
  using bezga::kPi;
  constexpr double kDeg = kPi / 180.0;
  bezga::DHTable dh;
  dh.alpha = {-kPi / 2, 0, -kPi / 2, kPi / 2, -kPi / 2, 0};
  dh.a = {0.100, 0.705, 0.135, 0, 0, 0};
  dh.d = {0.615, 0, 0, 0.755, 0, 0.085};
  dh.offset = {0, -kPi / 2, 0, 0, 0, 0};
  bezga::JointLimits lim;
  const double lo[6] = {-180, -100, -60, -200, -120, -400}, hi[6] = {180, 110, 65, 200, 120, 400};
  for (int j = 0; j < 6; ++j) lim.lower[j] = lo[j] * kDeg, lim.upper[j] = hi[j] * kDeg;
  return bezga::Robot(dh, lim, "irb2400");
}

// "kr6": the KUKA KR 6 R700 sixx preset as it comes (joints 1, 4 and 6 reversed: the mapping
// layer's sign flips); "kr6-framed": the same mounted with a base and a tool (preset_robot's
// frames: all of the mapping layer). Both run on the kernels; BM_PoseIk/scalar/<robot> measures
// the scalar path (solve_ik per pose inside solve_ik_batch) that they took before.
// "kr6-canonical": the same arm without the mapping (its canonical table and limits, signs +1),
// solving kr6's poses (pose_set): the mapping layer's cost is kr6 against kr6-canonical. kr6-framed
// solves the same joint vectors' poses seen through its frames, so the same canonical poses.
bezga::Robot bench_robot(const std::string& name) {
  if (name == "irb2400") return irb2400();
  if (name == "kr6") return bezga::Robot::preset("kuka-kr6-r700-sixx");
  if (name == "kr6-canonical") {
    const bezga::Robot kr6 = bezga::Robot::preset("kuka-kr6-r700-sixx");
    return bezga::Robot(kr6.dh(), kr6.canonical_limits(), "kr6-canonical");
  }
  if (name == "kr6-framed") return preset_robot("kuka-kr6-r700-sixx", true);
  return bezga::Robot::preset(name);
}

std::string g_poses_dir;

std::vector<double> read_f64(const std::string& path) {
  std::vector<double> v;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    double buf[4096];
    std::size_t got;
    while ((got = std::fread(buf, sizeof(double), 4096, f)) > 0) v.insert(v.end(), buf, buf + got);
    std::fclose(f);
  }
  return v;
}

// Joint vectors uniform in the limits (clipped to +-pi) and their poses.
struct PoseSet {
  std::vector<double> q, poses;
  std::size_t n = 0;
};
const PoseSet& pose_set(const std::string& name) {
  const std::string robot_name = name == "kr6-canonical" ? "kr6" : name;  // see bench_robot
  static std::map<std::string, PoseSet> cache;
  auto it = cache.find(robot_name);
  if (it != cache.end()) return it->second;
  PoseSet s;
  if (!g_poses_dir.empty()) {
    s.q = read_f64(g_poses_dir + "/" + robot_name + ".q.f64");
    s.poses = read_f64(g_poses_dir + "/" + robot_name + ".poses.f64");
    s.n = s.q.size() / 6;
    if (s.n == 0 || s.poses.size() != 16 * s.n)
      std::fprintf(stderr, "bad pose files in %s\n", g_poses_dir.c_str()), std::exit(2);
  } else {
    const bezga::Robot robot = bench_robot(robot_name);
    s.n = 100000;
    std::mt19937_64 rng(13);
    s.q.resize(6 * s.n);
    for (std::size_t i = 0; i < s.n; ++i)
      for (int j = 0; j < 6; ++j) {
        std::uniform_real_distribution<double> u(std::max(-3.14159, robot.limits().lower[j]),
                                                 std::min(3.14159, robot.limits().upper[j]));
        s.q[6 * i + j] = u(rng);
      }
    s.poses.resize(16 * s.n);
    fk_each(robot, s.q.data(), s.n, s.poses.data());
  }
  return cache.emplace(robot_name, std::move(s)).first->second;
}

void pose_ik_on(benchmark::State& state, const std::string& variant, const std::string& robot_name, bool reference) {
  setenv("BEZGA_SIMD", variant.c_str(), 1);
  const bezga::Robot robot = bench_robot(robot_name);
  const PoseSet& set = pose_set(robot_name);
  std::vector<double> q(48 * set.n);
  std::vector<std::uint8_t> valid(8 * set.n), reachable(8 * set.n), singular(8 * set.n);
  const bezga::IkBatchOutput out{q.data(), valid.data(), reachable.data(), singular.data()};
  const double ref[6] = {0.1, -0.2, 0.3, 0.4, -0.5, 0.6};
  if (variant != bezga::simd_variant()) state.SkipWithError("variant not available");
  for (auto _ : state) {
    bezga::solve_ik_batch(robot, set.poses.data(), set.n, out, reference ? ref : nullptr);
    benchmark::DoNotOptimize(q.data());
    benchmark::ClobberMemory();
  }
  state.counters["poses/s"] =
      benchmark::Counter(static_cast<double>(set.n), benchmark::Counter::kIsIterationInvariantRate);
  unsetenv("BEZGA_SIMD");
}

void scalar_pose_loop(benchmark::State& state, const std::string& robot_name) {
  const bezga::Robot robot = bench_robot(robot_name);
  const PoseSet& set = pose_set(robot_name);
  for (auto _ : state) {
    int any = 0;
    for (std::size_t i = 0; i < set.n; ++i) {
      const bezga::Pose pose = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(&set.poses[16 * i]);
      any += bezga::solve_ik(robot, pose).valid[0];
    }
    benchmark::DoNotOptimize(any);
  }
  state.counters["poses/s"] =
      benchmark::Counter(static_cast<double>(set.n), benchmark::Counter::kIsIterationInvariantRate);
}

void fk_on(benchmark::State& state, const std::string& variant, const std::string& robot_name) {
  setenv("BEZGA_SIMD", variant.c_str(), 1);
  const bezga::Robot robot = bench_robot(robot_name);
  const PoseSet& set = pose_set(robot_name);
  std::vector<double> poses(16 * set.n);
  if (variant != bezga::simd_variant()) state.SkipWithError("variant not available");
  for (auto _ : state) {
    bezga::fk_batch(robot, set.q.data(), set.n, poses.data());
    benchmark::DoNotOptimize(poses.data());
    benchmark::ClobberMemory();
  }
  state.counters["poses/s"] =
      benchmark::Counter(static_cast<double>(set.n), benchmark::Counter::kIsIterationInvariantRate);
  unsetenv("BEZGA_SIMD");
}

void scalar_fk_loop(benchmark::State& state, const std::string& robot_name) {
  const bezga::Robot robot = bench_robot(robot_name);
  const PoseSet& set = pose_set(robot_name);
  std::vector<double> poses(16 * set.n);
  for (auto _ : state) {
    fk_each(robot, set.q.data(), set.n, poses.data());
    benchmark::DoNotOptimize(poses.data());
    benchmark::ClobberMemory();
  }
  state.counters["poses/s"] =
      benchmark::Counter(static_cast<double>(set.n), benchmark::Counter::kIsIterationInvariantRate);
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
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--dump_points=", 14) == 0) return dump_points(argv[i] + 14);
    if (std::strncmp(argv[i], "--poses_dir=", 12) == 0) {
      g_poses_dir = argv[i] + 12;
      for (int k = i; k + 1 < argc; ++k) argv[k] = argv[k + 1];
      --argc, --i;
    }
  }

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
  benchmark::RegisterBenchmark("BM_SolveIkScalarLoop", scalar_solve_ik)
      ->Arg(1000)
      ->Arg(100000)
      ->Unit(benchmark::kMicrosecond);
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

  for (const std::string robot : {"paper-limited", "irb2400", "kr6-canonical", "kr6", "kr6-framed"}) {
    for (const char* v : {"avx512", "avx2", "sse2", "scalar"}) {
      setenv("BEZGA_SIMD", v, 1);
      const bool runs = std::string(bezga::simd_variant()) == v;
      unsetenv("BEZGA_SIMD");
      if (!runs) continue;
      const std::string tail = std::string("/") + v + "/" + robot;
      benchmark::RegisterBenchmark(("BM_PoseIk" + tail).c_str(), pose_ik_on, std::string(v), robot, false)
          ->Unit(benchmark::kMillisecond);
      if (std::string(v) == "avx512" || std::string(v) == "avx2")
        benchmark::RegisterBenchmark(("BM_PoseIkReference" + tail).c_str(), pose_ik_on, std::string(v), robot, true)
            ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("BM_Fk" + tail).c_str(), fk_on, std::string(v), robot)
          ->Unit(benchmark::kMillisecond);
    }
    benchmark::RegisterBenchmark(("BM_SolveIkPoseLoop/" + robot).c_str(), scalar_pose_loop, robot)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_FkScalarLoop/" + robot).c_str(), scalar_fk_loop, robot)
        ->Unit(benchmark::kMillisecond);
  }

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
