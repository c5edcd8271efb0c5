#include "bezga/planner.hpp"

#include <chrono>
#include <utility>

#include <omp.h>

#include "bezga/error.hpp"
#include "bezga/memory.hpp"
#include "bezga/objective.hpp"
#include "bezga/objective_executable.hpp"

namespace bezga {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Planner::Planner(Robot robot, Scenario scenario, GAConfig config)
    : robot_(std::move(robot)), scenario_(std::move(scenario)), config_(std::move(config)) {
  validate(scenario_, robot_);
  validate(config_);
}

PlanResult Planner::plan(int order, const ProgressFn& progress, const std::atomic<bool>* cancel) const {
  check_order(order);
  const auto t0 = std::chrono::steady_clock::now();
  if (order == 1) {
    PlanResult r = straight_line();
    r.seed = config_.seed;
    r.wall_time_s = seconds_since(t0);
    return r;
  }
  // Refused before anything is allocated: a plan that cannot fit is bad input, not std::bad_alloc.
  check_plan_memory(config_, scenario_, order, config_.num_threads > 0 ? config_.num_threads : omp_get_max_threads());
  const std::unique_ptr<Objective> chosen = make_objective(config_.objective, robot_, scenario_, order);
  const Objective& objective = *chosen;
  const GAResult ga = run_ga(objective, config_, progress, cancel);
  PlanResult r = objective.analyse(objective.control_points(ga.best_genes.data()));
  // r.best_fitness is recomputed from the same control points by the same code: it equals
  // ga.best_fitness bit for bit (the tests check it).
  r.best_fitness_history = Eigen::Map<const Eigen::VectorXd>(ga.best_history.data(), static_cast<Eigen::Index>(ga.best_history.size()));
  r.mean_fitness_history = Eigen::Map<const Eigen::VectorXd>(ga.mean_history.data(), static_cast<Eigen::Index>(ga.mean_history.size()));
  r.best_generation = ga.best_generation;
  r.generations_run = ga.generations_run;
  r.interrupted = ga.interrupted;
  r.evaluations = ga.evaluations;
  r.threads = ga.threads;
  r.seed = config_.seed;
  r.wall_time_s = seconds_since(t0);
  return r;
}

PlanResult Planner::evaluate(const Eigen::Ref<const Points>& control_points) const {
  const auto t0 = std::chrono::steady_clock::now();
  const int order = check_control_points(control_points);
  PlanResult r = make_objective(config_.objective, robot_, scenario_, order)->analyse(control_points);
  r.evaluations = 1;
  r.seed = config_.seed;
  r.wall_time_s = seconds_since(t0);
  return r;
}

PlanResult Planner::straight_line() const {
  Points line(2, 3);
  line.row(0) = scenario_.start.transpose();
  line.row(1) = scenario_.goal.transpose();
  return evaluate(line);
}

}  // namespace bezga
