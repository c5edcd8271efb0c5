#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <omp.h>

#include "../../cpp/src/planning/eval_pool.hpp"
#include "bezga/core/error.hpp"
#include "bezga/planning/ga.hpp"
#include "bezga/planning/objective.hpp"
#include "bezga/planning/planner.hpp"

namespace bezga {
namespace {

Robot limited() { return Robot::preset("paper-limited"); }

// A small budget so that the suite stays fast (the full Table 3 run is bench/bench_plan.cpp):
// 60 path points, 30 individuals, 20 generations; Table 3's probabilities. One thread unless a
// test is about threads: on a loaded 2-core machine OpenMP's spin-waiting makes small
// parallel runs slower, not faster.
GAConfig small_budget(std::uint64_t seed = 1, int threads = 1) {
  GAConfig c;
  c.population = 30;
  c.generations = 20;
  c.seed = seed;
  c.threads = threads;
  return c;
}

Scenario small_scenario() {
  Scenario s;  // the seed's line A(-0.1, 0.2, 0.7) -> B(0.3, -0.1, 0.4), R = I
  s.points = 60;
  return s;
}

// The Table 5 box for each order (the second-order one with its corners in order, docs/paper.md reading 7).
Box table5_box(int order) {
  switch (order) {
    case 2:
      return Box::from_limits(-0.2, 0.1, -0.3, 0.0, 0.5, 0.6);
    case 3:
      return Box::from_limits(0.2, 0.3, 0.3, 0.4, 0.5, 0.6);
    default:
      return Box::from_limits(-0.1, 0, 0.3, 0.4, 0.4, 0.5);
  }
}

template <class M>
bool same_bits(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(typename M::Scalar) * a.size()) == 0;
}

void expect_identical(const PlanResult& a, const PlanResult& b) {
  EXPECT_TRUE(same_bits(a.control_points, b.control_points));
  EXPECT_TRUE(same_bits(a.path, b.path));
  EXPECT_TRUE(same_bits(a.best_fitness_history, b.best_fitness_history));
  EXPECT_TRUE(same_bits(a.mean_fitness_history, b.mean_fitness_history));
  EXPECT_TRUE(same_bits(a.joint_angles, b.joint_angles));  // NaNs compared by bits
  EXPECT_TRUE(same_bits(a.available8, b.available8));
  EXPECT_EQ(std::memcmp(&a.best_fitness, &b.best_fitness, sizeof(double)), 0);
  EXPECT_EQ(a.best_generation, b.best_generation);
  EXPECT_EQ(a.generations_run, b.generations_run);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.switches, b.switches);
  EXPECT_EQ(a.total_available, b.total_available);
}

TEST(GaRandom, UniformAndNormalAreOurOwn) {
  GaRandom a(42), b(42);
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = b.bits();
    EXPECT_EQ(a.uniform(), static_cast<double>(x >> 11) * 0x1p-53);
  }
  GaRandom r(7);
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    ASSERT_TRUE(std::isfinite(z));
    sum += z;
    sum2 += z * z;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.03);
  EXPECT_NEAR(sum2 / n, 1.0, 0.05);
  GaRandom c(9);
  for (int i = 0; i < 1000; ++i) {
    const int k = c.below(7);
    ASSERT_GE(k, 0);
    ASSERT_LT(k, 7);
  }
}

TEST(Ga, BitIdenticalOnOneTwoAndFourThreads) {
  const Scenario s = small_scenario();
  const PlanResult one = Planner(limited(), s, small_budget(3, 1)).plan(3);
  const PlanResult two = Planner(limited(), s, small_budget(3, 2)).plan(3);
  const PlanResult four = Planner(limited(), s, small_budget(3, 4)).plan(3);
  EXPECT_EQ(one.threads, 1);
  EXPECT_EQ(two.threads, 2);
  EXPECT_EQ(four.threads, 4);
  expect_identical(one, two);
  expect_identical(one, four);
  // And with the uniform-reset mutation.
  GAConfig u1 = small_budget(5, 1), u4 = small_budget(5, 4);
  u1.mutation_operator = u4.mutation_operator = MutationOperator::kUniformReset;
  u1.generations = u4.generations = 8;
  expect_identical(Planner(limited(), s, u1).plan(2), Planner(limited(), s, u4).plan(2));
}

TEST(Ga, DifferentSeedsDiffer) {
  const Scenario s = small_scenario();
  GAConfig a = small_budget(1), b = small_budget(2);
  a.generations = b.generations = 3;
  const PlanResult ra = Planner(limited(), s, a).plan(3), rb = Planner(limited(), s, b).plan(3);
  EXPECT_FALSE(same_bits(ra.mean_fitness_history, rb.mean_fitness_history));
  EXPECT_FALSE(same_bits(ra.control_points, rb.control_points));
  EXPECT_EQ(ra.seed, 1u);
  EXPECT_EQ(rb.seed, 2u);
}

TEST(Ga, ResultIsConsistent) {
  const GAConfig c = small_budget(11);
  const PlanResult r = Planner(limited(), small_scenario(), c).plan(3);
  EXPECT_EQ(r.objective, ObjectiveKind::paper);
  EXPECT_EQ(r.order, 3);
  EXPECT_EQ(r.generations_run, 20);
  EXPECT_FALSE(r.interrupted);
  ASSERT_EQ(r.best_fitness_history.size(), 20);
  ASSERT_EQ(r.mean_fitness_history.size(), 20);
  // Elitism: the best never drops; best_generation is the first to reach the final best.
  for (int g = 1; g < 20; ++g) EXPECT_GE(r.best_fitness_history[g], r.best_fitness_history[g - 1]);
  EXPECT_EQ(r.best_fitness_history[19], r.best_fitness);
  ASSERT_GE(r.best_generation, 1);
  EXPECT_EQ(r.best_fitness_history[r.best_generation - 1], r.best_fitness);
  for (int g = 0; g + 1 < r.best_generation; ++g) EXPECT_LT(r.best_fitness_history[g], r.best_fitness);
  for (int g = 0; g < 20; ++g) EXPECT_LE(r.mean_fitness_history[g], r.best_fitness_history[g]);
  // The analysis recomputes the best individual's fitness bit for bit (see Planner::plan).
  EXPECT_EQ(Planner(limited(), small_scenario()).evaluate(r.control_points).best_fitness, r.best_fitness);
  // Endpoints are A and B; inner control points within the gene bounds.
  EXPECT_EQ(r.control_points.row(0), small_scenario().start.transpose());
  EXPECT_EQ(r.control_points.row(3), small_scenario().goal.transpose());
  EXPECT_LE(r.control_points.middleRows(1, 2).cwiseAbs().maxCoeff(), c.bounds);
  // The cache saved work: elites alone save one evaluation per generation.
  EXPECT_LE(r.evaluations, 30 + 19 * 29);
  EXPECT_GT(r.wall_time_s, 0.0);
}

TEST(Ga, CopiesAreNotReevaluated) {
  GAConfig c = small_budget(4);
  c.crossover = 0;
  c.mutation = 0;
  c.generations = 6;
  const PlanResult r = Planner(limited(), small_scenario(), c).plan(2);
  EXPECT_EQ(r.evaluations, c.population);  // only the initial population was ever evaluated
}

TEST(Ga, ProgressCancelsAfterKGenerations) {
  int calls = 0;
  const PlanResult r =
      Planner(limited(), small_scenario(), small_budget(2, 2)).plan(2, [&](int generation, double best, double mean) {
        ++calls;
        EXPECT_EQ(generation, calls);
        EXPECT_GE(best, mean);
        return generation < 4;
      });
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.generations_run, 4);
  EXPECT_EQ(calls, 4);
  EXPECT_EQ(r.best_fitness_history.size(), 4);
  EXPECT_EQ(r.path.rows(), 60);  // the partial result is complete
}

TEST(Ga, CancelFlagStopsAfterTheGenerationInProgress) {
  std::atomic<bool> cancel{false};
  const Planner planner(limited(), small_scenario(), small_budget(2, 2));
  const PlanResult r = planner.plan(
      2,
      [&](int generation, double, double) {
        if (generation == 3) cancel = true;  // as another thread would
        return true;
      },
      &cancel);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.generations_run, 3);
  // A flag raised before the call still evaluates generation 1.
  const PlanResult early = planner.plan(2, {}, &cancel);
  EXPECT_TRUE(early.interrupted);
  EXPECT_EQ(early.generations_run, 1);
}

TEST(Ga, EarlyStopAfterKGenerationsWithoutImprovement) {
  GAConfig c = small_budget(6);
  c.generations = 200;
  c.early_stop = 3;
  const PlanResult r = Planner(limited(), small_scenario(), c).plan(2);
  EXPECT_FALSE(r.interrupted);
  ASSERT_LT(r.generations_run, 200);
  EXPECT_EQ(r.generations_run - r.best_generation, 3);
}

TEST(Ga, OrderOneIsTheStraightLine) {
  const Planner planner(limited(), small_scenario(), small_budget());
  const PlanResult r = planner.plan(1);
  EXPECT_EQ(r.order, 1);
  EXPECT_EQ(r.generations_run, 0);
  EXPECT_EQ(r.best_fitness_history.size(), 0);
  EXPECT_EQ(r.best_fitness, planner.straight_line().best_fitness);
  EXPECT_THROW(planner.plan(0), InvalidArgument);
  try {
    planner.plan(11);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "order must be between 1 and 10, got 11");
  }
  const PaperObjective no_genes(limited(), small_scenario(), 1);
  EXPECT_THROW(run_ga(no_genes, small_budget()), InvalidArgument);
}

// The seed's claim on its own line under paper-limited: each planned curve of order 2, 3 and 4
// beats the straight line (higher fitness, no more switches).
TEST(Ga, PlansBeatTheStraightLine) {
  const Planner planner(limited(), small_scenario(), small_budget(2024));
  const PlanResult line = planner.straight_line();
  for (int order : {2, 3, 4}) {
    const PlanResult r = planner.plan(order);
    EXPECT_GT(r.best_fitness, line.best_fitness) << "order " << order;
    EXPECT_LE(r.switches, line.switches) << "order " << order;
    EXPECT_GT(r.total_available, line.total_available) << "order " << order;
  }
}

// Table 5: with the box in the scenario, the plan has fewer points within delta of it than
// the plan made without it (judged against the same box). The seed places each obstacle "along
// the current motion path" (section 4.3); bezga's box-free plans need not pass through the
// seed's boxes, so the Table 5 box is required to give no more near points (and strictly fewer
// when the box-free plan comes near it), and a box placed on the box-free plan's own midpoint,
// as the seed's procedure does, is required to give strictly fewer.
TEST(Ga, ObstacleAwarePlansStayFurtherFromTheBox) {
  const Scenario free = small_scenario();
  for (int order : {2, 3, 4}) {
    const PlanResult without_box = Planner(limited(), free, small_budget(77)).plan(order);
    const Eigen::Vector3d middle = without_box.path.row(free.points / 2).transpose();
    const Box on_path{middle.array() - 0.05, middle.array() + 0.05};
    const Box boxes[2] = {table5_box(order), on_path};
    for (int which = 0; which < 2; ++which) {
      const Box& box = boxes[which];
      Scenario blocked = free;
      blocked.obstacles = {box};
      const Planner aware(limited(), blocked, small_budget(77));
      const PlanResult with_box = aware.plan(order);
      const int before = aware.evaluate(without_box.control_points).points_near_obstacles;
      ASSERT_EQ(with_box.min_clearance.size(), 1);
      if (which == 1 || before > 0)
        EXPECT_LT(with_box.points_near_obstacles, before) << "order " << order << " box " << which;
      else
        EXPECT_EQ(with_box.points_near_obstacles, 0) << "order " << order;
    }
  }
}

// OMP_NUM_THREADS was used without the bound that ga.threads has.
TEST(GaThreads, OpenMpsDefaultIsBoundedLikeTheSetting) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(100'000);
  GAConfig c;
  c.threads = 0;
  try {
    resolve_threads(c);
    ADD_FAILURE() << "accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("OMP_NUM_THREADS gives 100000 threads, more than the limit of 1024"),
              std::string::npos)
        << e.what();
  }
  omp_set_num_threads(3);
  EXPECT_EQ(resolve_threads(c), 3);
  c.threads = 7;
  EXPECT_EQ(resolve_threads(c), 7);
  omp_set_num_threads(saved);
}

// Under a limit on processes, std::thread's "Resource temporarily unavailable" reached the user
// as it was. A real limit: a child process, as an unprivileged user, with RLIMIT_NPROC at 4.
TEST(GaThreads, AThreadTheMachineRefusesNamesTheSetting) {
  if (::geteuid() != 0)
    GTEST_SKIP() << "needs root to take an unprivileged user's identity (RLIMIT_NPROC binds no root)";
  int pipe_ends[2];
  ASSERT_EQ(::pipe(pipe_ends), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_ends[0]);
    const rlimit few{4, 4};
    std::string message = "no refusal";
    if (::setgid(65534) != 0 || ::setuid(65534) != 0 || ::setrlimit(RLIMIT_NPROC, &few) != 0) {
      message = "setup failed";
    } else {
      omp_set_num_threads(1);  // libgomp's pool does not survive fork: no parallel region in the child
      GAConfig c = small_budget(1, 64);
      c.population = 100;  // jobs large enough for the workers (eval_pool.hpp's small-job rule)
      Scenario s = small_scenario();
      s.points = 1000;
      try {
        Planner(limited(), s, c).plan(2);
      } catch (const InvalidArgument& e) {
        message = e.what();
      } catch (const std::exception& e) {
        message = std::string("other: ") + e.what();
      }
    }
    (void)!::write(pipe_ends[1], message.data(), message.size());
    ::_exit(0);
  }
  ::close(pipe_ends[1]);
  std::string message;
  char buffer[512];
  for (ssize_t n; (n = ::read(pipe_ends[0], buffer, sizeof buffer)) > 0;)
    message.append(buffer, static_cast<std::size_t>(n));
  ::close(pipe_ends[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  if (message == "setup failed") GTEST_SKIP() << "cannot take user 65534's identity here";
  EXPECT_NE(message.find("ga.threads = 64: the machine refused to start thread"), std::string::npos) << message;
  EXPECT_NE(message.find("set ga.threads to at most"), std::string::npos) << message;
}

// A worker that stalls in its item (as a preempted one does) made the caller wait longer than it
// would have taken alone: such a job sends the next ones to the caller alone, 1, then 2, 4 ...
TEST(EvalPool, AJobSlowerThanTheCallerAloneSendsTheNextJobsToTheCaller) {
  detail::EvalPool pool(1);
  constexpr int kCount = 10;
  // Job 0 learns the pace on the caller; 1 is parallel and loses; 2 alone; 3 parallel, loses; 4, 5 alone.
  const std::vector<bool> expected{false, true, false, true, false, false};
  std::vector<int> runs(kCount);
  std::atomic<bool> worker_in_item{false}, expect_parallel{false};
  std::vector<int> slots_seen;
  std::mutex seen_mutex;
  const auto body = [&](int item, int slot) {
    ++runs[item];
    {
      std::lock_guard<std::mutex> lock(seen_mutex);
      slots_seen.push_back(slot);
    }
    if (slot == 1) {
      worker_in_item = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // stalls
      return;
    }
    // In a job expected in parallel, the caller's first item waits (up to 1 s) until the worker
    // holds an item, so that the job has a stalled worker whatever the machine's load.
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (item == 0 && expect_parallel && !worker_in_item && std::chrono::steady_clock::now() < until)
      std::this_thread::yield();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  };
  std::vector<bool> parallel;  // whether each job used the worker
  for (std::size_t job = 0; job < expected.size(); ++job) {
    slots_seen.clear();
    worker_in_item = false;
    expect_parallel = expected[job];
    pool.run(kCount, body);
    parallel.push_back(std::count(slots_seen.begin(), slots_seen.end(), 1) > 0);
  }
  for (int item = 0; item < kCount; ++item) EXPECT_EQ(runs[item], 6) << item;  // each item once per job
  EXPECT_EQ(parallel, expected);
  EXPECT_EQ(pool.lost_jobs(), 2);
}

TEST(GaValidation, EveryRuleNamesItsField) {
  auto check = [](auto edit, const std::string& expected) {
    GAConfig c;
    edit(c);
    try {
      validate(c);
      ADD_FAILURE() << "no exception for " << expected;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << "got: " << e.what();
    }
  };
  check([](GAConfig& c) { c.population = 1; }, "ga.population must be at least 2, got 1");
  check([](GAConfig& c) { c.generations = 0; }, "ga.generations must be at least 1, got 0");
  check([](GAConfig& c) { c.crossover = 1.5; }, "ga.crossover must be between 0 and 1, got 1.5");
  check([](GAConfig& c) { c.mutation = -0.1; }, "ga.mutation must be between 0 and 1, got -0.1");
  check([](GAConfig& c) { c.mutation = NAN; }, "ga.mutation must be between 0 and 1, got nan");
  check([](GAConfig& c) { c.tournament = 0; }, "ga.tournament must be between 1 and ga.population (100), got 0");
  check([](GAConfig& c) { c.tournament = 101; }, "ga.tournament");
  check([](GAConfig& c) { c.elite = 100; }, "ga.elite must be between 0 and ga.population - 1 (99), got 100");
  check([](GAConfig& c) { c.elite = -1; }, "ga.elite");
  check([](GAConfig& c) { c.bounds = 0; }, "ga.bounds must be finite and above 0, got 0");
  check([](GAConfig& c) { c.bounds = INFINITY; }, "ga.bounds");
  check([](GAConfig& c) { c.mutation_sigma = -1; }, "ga.mutation_sigma");
  check([](GAConfig& c) { c.early_stop = -1; }, "ga.early_stop must be at least 0");
  check([](GAConfig& c) { c.threads = -2; }, "ga.threads must be between 0 (0 = OpenMP default) and 1024, got -2");
  check([](GAConfig& c) { c.threads = 1025; }, "ga.threads must be between 0 (0 = OpenMP default) and 1024, got 1025");
  EXPECT_NO_THROW(validate(GAConfig{}));
  EXPECT_THROW(Planner(limited(), small_scenario(),
                       [] {
                         GAConfig c;
                         c.population = 1;
                         return c;
                       }()),
               InvalidArgument);
  EXPECT_EQ(parse_mutation_operator("uniform"), MutationOperator::kUniformReset);
  EXPECT_STREQ(to_string(parse_mutation_operator("gaussian")), "gaussian");
  try {
    parse_mutation_operator("cauchy");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "ga.mutation_operator must be 'gaussian' or 'uniform', got 'cauchy'");
  }
}

}  // namespace
}  // namespace bezga
