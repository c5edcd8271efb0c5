// The seed's full run (issue 3) and the pieces of one objective evaluation.
//
//   bench_plan --benchmark_filter=SeedRun            # the figure in bench/RESULTS.md (and SeedRunExecutable)
//   bench_plan --benchmark_filter='Evaluate|Sampling|Validity|Near|Fcl|Analyse'
//   bench_plan --benchmark_filter=AnalyseExecutable  # samples only (/0) and with the check between samples (/1)
//
// SeedRun: order 3, Table 3 parameters (population 100, 200 generations, crossover 0.89,
// mutation 0.05, tournament 2, elite 1, bounds 0.5517, seed 0), 1000 points, robot
// paper-limited, the seed's line A(-0.1, 0.2, 0.7) -> B(0.3, -0.1, 0.4), R = I, no obstacle;
// on 1 and 2 threads, wall time, median of 3 repetitions.
#include <benchmark/benchmark.h>

#include <vector>

#include "bezga/analysis/executable.hpp"
#include "bezga/collision/obstacles.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/objective.hpp"
#include "bezga/planning/objective_executable.hpp"
#include "bezga/planning/planner.hpp"

namespace {

using namespace bezga;

// The seed's Table 4 third-order optimum, as a representative curve.
const double kTable4Order3Genes[6] = {0.3299, 0.3317, 0.4009, 0.5517, 0.5517, 0.5517};

std::vector<Box> table5_boxes() {
  return {Box::from_limits(-0.2, 0.1, -0.3, 0.0, 0.5, 0.6), Box::from_limits(0.2, 0.3, 0.3, 0.4, 0.5, 0.6),
          Box::from_limits(-0.1, 0, 0.3, 0.4, 0.4, 0.5)};
}

// The seed's full run (Table 3, order 3, 1000 points, paper-limited) with one objective.
void seed_run(benchmark::State& state, const char* objective) {
  GAConfig config;  // Table 3
  config.threads = static_cast<int>(state.range(0));
  config.objective = parse_objective_kind(objective);
  const Planner planner(Robot::preset("paper-limited"), Scenario{}, config);
  PlanResult r;
  for (auto _ : state) {
    r = planner.plan(3);
    // The whole struct: DoNotOptimize on a double lvalue corrupts it with GCC 12 and
    // benchmark 1.7.1 (google/benchmark#903, GCC bug 92597).
    benchmark::DoNotOptimize(r);
  }
  state.counters["threads"] = r.threads;
  state.counters["evaluations"] = static_cast<double>(r.evaluations);
  state.counters["best_fitness"] = r.best_fitness;
  state.counters["best_generation"] = r.best_generation;
  state.counters["total_available"] = r.total_available;
  state.counters["switches"] = r.switches;
  state.SetLabel(simd_variant());
}

void SeedRun(benchmark::State& state) { seed_run(state, "paper"); }
BENCHMARK(SeedRun)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3)->UseRealTime();

// The same run with the executable objective (issue 5): coverage of the best continuous branch,
// then whole-arm clearance, then joint-space length (objective_executable.hpp).
void SeedRunExecutable(benchmark::State& state) { seed_run(state, "executable"); }
BENCHMARK(SeedRunExecutable)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3)->UseRealTime();

// One objective evaluation of an order-3 curve, 1000 points: what the GA repeats ~20 000 times.
void Evaluate(benchmark::State& state) {
  Scenario s;
  if (state.range(0)) s.obstacles = table5_boxes();
  const PaperObjective objective(Robot::preset("paper-limited"), s, 3);
  auto ws = objective.make_workspace();
  for (auto _ : state) benchmark::DoNotOptimize(objective.evaluate(kTable4Order3Genes, *ws));
  state.SetItemsProcessed(state.iterations() * s.points);
  state.SetLabel(simd_variant());
}
BENCHMARK(Evaluate)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The executable objective: Arg 0 the same curve (not executable: batch IK with angles and the
// branch walks), Arg 1 the straight line with Table 5's order-3 box (executable and clear of it:
// also the whole-arm clearance along the best branch at every point).
void EvaluateExecutable(benchmark::State& state) {
  Scenario s;
  const bool line = state.range(0) != 0;
  if (line) s.obstacles = {table5_boxes()[1]};
  const ExecutableObjective objective(Robot::preset("paper-limited"), s, line ? 1 : 3);
  auto ws = objective.make_workspace();
  const double* genes = line ? nullptr : kTable4Order3Genes;
  double f = 0;
  for (auto _ : state) benchmark::DoNotOptimize(f = objective.evaluate(genes, *ws));
  state.counters["fitness"] = f;
  state.SetItemsProcessed(state.iterations() * s.points);
  state.SetLabel(simd_variant());
}
BENCHMARK(EvaluateExecutable)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Its parts: the IK kernel, the path sampling, the near-obstacle mask, the route count.
void BranchValidity(benchmark::State& state) {
  const PaperObjective objective(Robot::preset("paper-limited"), Scenario{}, 3);
  auto ws = objective.make_workspace();
  objective.evaluate(kTable4Order3Genes, *ws);  // fills ws->path
  for (auto _ : state) {
    branch_validity(objective.robot(), objective.rotation(), ws->path.data(), 1000, ws->valid8.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * 1000);
  state.SetLabel(simd_variant());
}
BENCHMARK(BranchValidity)->Unit(benchmark::kMicrosecond);

void Sampling(benchmark::State& state) {
  Scenario s;
  s.arc_length = state.range(0) != 0;
  const PaperObjective objective(Robot::preset("paper-limited"), s, 3);
  auto ws = objective.make_workspace();
  const Points cp = objective.control_points(kTable4Order3Genes);
  for (auto _ : state) {
    ws->sampler.sample(cp.data(), ws->path.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * 1000);
  state.SetLabel(s.arc_length ? "arc length" : "equal t");
}
BENCHMARK(Sampling)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void RouteCount(benchmark::State& state) {
  const PaperObjective objective(Robot::preset("paper-limited"), Scenario{}, 3);
  auto ws = objective.make_workspace();
  objective.evaluate(kTable4Order3Genes, *ws);  // fills ws->masks
  for (auto _ : state) benchmark::DoNotOptimize(count_switches(ws->masks.data(), 1000));
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(RouteCount)->Unit(benchmark::kMicrosecond);

// Near-delta test for 1000 points against the three Table 5 boxes: closed form (the hot loop)
// against FCL (one fcl::distance per point and box), to back the choice in obstacles.hpp.
void NearMaskClosedForm(benchmark::State& state) {
  const ObstacleSet set(table5_boxes(), 0.05);
  const Points path =
      sample_curve(PaperObjective(Robot::preset("paper-limited"), Scenario{}, 3).control_points(kTable4Order3Genes));
  std::vector<std::uint8_t> near(1000);
  for (auto _ : state) benchmark::DoNotOptimize(set.near_mask(path.data(), 1000, near.data()));
  state.SetItemsProcessed(state.iterations() * 1000 * 3);  // point-box pairs
}
BENCHMARK(NearMaskClosedForm)->Unit(benchmark::kMicrosecond);

void NearMaskFcl(benchmark::State& state) {
  const std::vector<Box> boxes = table5_boxes();
  const Points path =
      sample_curve(PaperObjective(Robot::preset("paper-limited"), Scenario{}, 3).control_points(kTable4Order3Genes));
  for (auto _ : state) {
    int near = 0;
    for (int i = 0; i < 1000; ++i)
      for (const Box& b : boxes) near += point_box_distance_fcl(b, path.row(i).transpose()) <= 0.05;
    benchmark::DoNotOptimize(near);
  }
  state.SetItemsProcessed(state.iterations() * 1000 * 3);
}
BENCHMARK(NearMaskFcl)->Unit(benchmark::kMicrosecond);

// The full analysis of the best curve (once per plan): route, joint angles, FCL clearances.
void Analyse(benchmark::State& state) {
  Scenario s;
  s.obstacles = table5_boxes();
  const PaperObjective objective(Robot::preset("paper-limited"), s, 3);
  const Points cp = objective.control_points(kTable4Order3Genes);
  for (auto _ : state) benchmark::DoNotOptimize(objective.analyse(cp).best_fitness);
}
BENCHMARK(Analyse)->Unit(benchmark::kMillisecond);

// The executable-path analysis at the seed's 1000 points, R = I, no boxes: Arg 0 the path,
// 0 = Table 4's order-3 optimum (its best stretch covers a third of it), 1 = the straight line
// A -> B (executable: all 999 segments checked); Arg 1: 0 = the samples-only rule, 1 = with the
// check between samples (issue 11).
void AnalyseExecutable(benchmark::State& state) {
  const Robot robot = Robot::preset("paper-limited");
  const Scenario scenario;
  const PaperObjective objective(robot, scenario, 3);
  Points path = objective.analyse(objective.control_points(kTable4Order3Genes)).path;
  if (state.range(0) == 1)
    for (Eigen::Index i = 0; i < path.rows(); ++i)
      path.row(i) = (scenario.start + (scenario.goal - scenario.start) * (i / (path.rows() - 1.0))).transpose();
  const OrientationPath orientation(Eigen::Matrix3d::Identity());
  ExecutableOptions options;
  options.check_between_samples = state.range(1) != 0;
  ExecutableReport r;
  for (auto _ : state) {
    r = analyse_executable(robot, path, orientation, {}, options);
    benchmark::DoNotOptimize(r);
  }
  state.counters["executable"] = r.executable;
  state.counters["stretch"] = r.last - r.first + 1;
  state.counters["evaluations"] = r.deviation_evaluations;
  state.counters["deviation_um"] = r.position_deviation * 1e6;
}
BENCHMARK(AnalyseExecutable)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond)->Repetitions(5);

}  // namespace

BENCHMARK_MAIN();
