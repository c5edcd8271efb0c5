#include "bezga/planning/ga.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>

#include "bezga/core/error.hpp"
#include "bezga/planning/objective.hpp"
#include "detail/number_format.hpp"
#include "eval_pool.hpp"

namespace bezga {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;

void check_probability(double p, const char* what) {
  if (!(p >= 0.0 && p <= 1.0)) throw_invalid(what, " must be between 0 and 1, got ", detail::shortest(p));
}

void check_positive(double v, const char* what) {
  if (!std::isfinite(v) || !(v > 0)) throw_invalid(what, " must be finite and above 0, got ", detail::shortest(v));
}

// The population: genes row by row, each row's fitness, and whether it is known.
struct Population {
  int size = 0, dim = 0;
  std::vector<double> genes;
  std::vector<double> fitness;
  std::vector<char> known;

  Population(int n, int d) : size(n), dim(d), genes(static_cast<std::size_t>(n) * d), fitness(n), known(n, 0) {}
  double* row(int i) { return genes.data() + static_cast<std::size_t>(i) * dim; }
  const double* row(int i) const { return genes.data() + static_cast<std::size_t>(i) * dim; }
};

bool same_genes(const double* a, const double* b, int dim) { return std::memcmp(a, b, sizeof(double) * dim) == 0; }

class Engine {
 public:
  Engine(const Objective& objective, const GAConfig& config)
      : objective_(objective),
        config_(config),
        dim_(objective.gene_count()),
        rng_(config.seed),
        threads_(resolve_threads(config)),
        pool_(threads_ - 1) {
    workspaces_.reserve(threads_);
    for (int t = 0; t < threads_; ++t) workspaces_.push_back(objective.make_workspace());
  }

  GAResult run(const ProgressFn& progress, const std::atomic<bool>* cancel,
               const std::vector<std::vector<double>>* seeds = nullptr,
               double stop_at = std::numeric_limits<double>::infinity(), const AcceptFn* accept = nullptr) {
    const double b = config_.bounds;
    Population pop(config_.population, dim_);
    for (double& g : pop.genes) g = -b + 2 * b * rng_.uniform();
    if (seeds)
      for (std::size_t s = 0; s < seeds->size() && s < static_cast<std::size_t>(pop.size); ++s)
        for (int d = 0; d < dim_ && d < static_cast<int>((*seeds)[s].size()); ++d)
          pop.row(static_cast<int>(s))[d] = std::min(b, std::max(-b, (*seeds)[s][d]));
    GAResult out;
    out.threads = threads_;
    out.best_genes.assign(dim_, 0.0);
    out.best_fitness = -std::numeric_limits<double>::infinity();
    int last_improvement = 0;
    int judged = 0;  // the generation whose new best `accept` last judged
    for (int generation = 1;; ++generation) {
      if (generation > 1) pop = breed(pop);
      evaluate(pop, out.evaluations);
      // Record: the population's best (lowest index on ties) and mean, serially.
      int best = 0;
      double sum = 0;
      for (int i = 0; i < pop.size; ++i) {
        sum += pop.fitness[i];
        if (pop.fitness[i] > pop.fitness[best]) best = i;
      }
      const double mean = sum / pop.size;
      out.best_history.push_back(pop.fitness[best]);
      out.mean_history.push_back(mean);
      out.generations_run = generation;
      if (pop.fitness[best] > out.best_fitness) {
        out.best_fitness = pop.fitness[best];
        std::copy(pop.row(best), pop.row(best) + dim_, out.best_genes.begin());
        out.best_generation = generation;
        last_improvement = generation;
      }
      if (progress && !progress(generation, pop.fitness[best], mean)) {
        out.interrupted = true;
        break;
      }
      if (cancel && cancel->load()) {
        out.interrupted = true;
        break;
      }
      if (generation >= config_.generations) break;
      if (out.best_fitness >= stop_at && out.best_generation != judged) {
        judged = out.best_generation;
        if (!accept || !*accept || (*accept)(out.best_genes)) break;
      }
      if (config_.early_stop > 0 && generation - last_improvement >= config_.early_stop) break;
    }
    return out;
  }

 private:
  int tournament(const Population& pop) {
    int winner = rng_.below(pop.size);
    for (int k = 1; k < config_.tournament; ++k) {
      const int challenger = rng_.below(pop.size);
      if (pop.fitness[challenger] > pop.fitness[winner]) winner = challenger;
    }
    return winner;
  }

  void mutate(double* genes) {
    const double b = config_.bounds;
    for (int d = 0; d < dim_; ++d) {
      if (!(rng_.uniform() < config_.mutation)) continue;
      if (config_.mutation_operator == MutationOperator::kGaussian)
        genes[d] = std::min(b, std::max(-b, genes[d] + config_.mutation_sigma * b * rng_.normal()));
      else
        genes[d] = -b + 2 * b * rng_.uniform();
    }
  }

  // A child keeps a parent's fitness when its genes are bitwise that parent's.
  static void inherit(Population& next, int i, const Population& pop, int a, int b) {
    const double* child = next.row(i);
    for (int parent : {a, b})
      if (same_genes(child, pop.row(parent), pop.dim)) {
        next.fitness[i] = pop.fitness[parent];
        next.known[i] = 1;
        return;
      }
  }

  Population breed(const Population& pop) {
    Population next(pop.size, pop.dim);
    std::vector<int> order(pop.size);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return pop.fitness[x] > pop.fitness[y]; });
    int i = 0;
    for (; i < config_.elite; ++i) {
      std::copy(pop.row(order[i]), pop.row(order[i]) + dim_, next.row(i));
      next.fitness[i] = pop.fitness[order[i]];
      next.known[i] = 1;
    }
    while (i < pop.size) {
      const int a = tournament(pop), b = tournament(pop);
      double* c1 = next.row(i);
      const bool room_for_two = i + 1 < pop.size;
      // When there is no room for child 2 it is built in scratch (crossover is still
      // drawn, so the sequence of draws does not depend on where the pair falls).
      scratch_.resize(dim_);
      double* c2 = room_for_two ? next.row(i + 1) : scratch_.data();
      std::copy(pop.row(a), pop.row(a) + dim_, c1);
      std::copy(pop.row(b), pop.row(b) + dim_, c2);
      if (rng_.uniform() < config_.crossover && dim_ >= 2) {
        int cut1 = 1 + rng_.below(dim_), cut2 = 1 + rng_.below(dim_ - 1);
        if (cut2 >= cut1)
          ++cut2;
        else
          std::swap(cut1, cut2);
        for (int d = cut1; d < cut2; ++d) std::swap(c1[d], c2[d]);
      }
      mutate(c1);
      inherit(next, i, pop, a, b);
      if (room_for_two) {
        mutate(c2);
        inherit(next, i + 1, pop, a, b);
      }
      i += room_for_two ? 2 : 1;
    }
    return next;
  }

  void evaluate(Population& pop, std::int64_t& evaluations) {
    todo_.clear();
    for (int i = 0; i < pop.size; ++i)
      if (!pop.known[i]) todo_.push_back(i);
    const int count = static_cast<int>(todo_.size());
    // On the pool (eval_pool.hpp), not an OpenMP team: two threads must not lose to one when
    // the other core is busy. Each evaluation depends on its genes alone, so which thread
    // computes an item does not change the result.
    std::exception_ptr failure;
    std::mutex failure_mutex;
    run_on_pool(count, [&](int j, int slot) {
      const int i = todo_[j];
      try {
        pop.fitness[i] = objective_.evaluate(pop.row(i), *workspaces_[slot]);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
    });
    if (failure) std::rethrow_exception(failure);
    for (int i : todo_) pop.known[i] = 1;
    evaluations += count;
  }

  // pool_.run, with a thread the machine refuses to start (a limit on processes, a pids
  // cgroup) reported as a setting that is too high.
  void run_on_pool(int count, const std::function<void(int, int)>& body) {
    try {
      pool_.run(count, body);
    } catch (const detail::ThreadStartFailed& e) {
      throw_invalid("ga.threads = ", threads_, ": the machine refused to start thread ", e.started + 1, " (", e.reason,
                    "; a limit on processes or threads, `ulimit -u` or a pids cgroup, is lower): it started ",
                    e.started, ", so set ga.threads to at most ", e.started);
    }
  }

  const Objective& objective_;
  const GAConfig& config_;
  int dim_;
  GaRandom rng_;
  int threads_ = 1;
  detail::EvalPool pool_;
  std::vector<std::unique_ptr<Workspace>> workspaces_;
  std::vector<int> todo_;
  std::vector<double> scratch_;
};

}  // namespace

const char* to_string(MutationOperator op) { return op == MutationOperator::kGaussian ? "gaussian" : "uniform"; }

MutationOperator parse_mutation_operator(const std::string& name) {
  if (name == "gaussian") return MutationOperator::kGaussian;
  if (name == "uniform") return MutationOperator::kUniformReset;
  throw_invalid("ga.mutation_operator must be 'gaussian' or 'uniform', got '", name, "'");
}

double GaRandom::normal() {
  const double u1 = 1.0 - uniform();  // (0, 1]: the logarithm stays finite
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

void validate(const GAConfig& c) {
  if (c.population < 2) throw_invalid("ga.population must be at least 2, got ", c.population);
  if (c.generations < 1) throw_invalid("ga.generations must be at least 1, got ", c.generations);
  check_probability(c.crossover, "ga.crossover");
  check_probability(c.mutation, "ga.mutation");
  if (c.tournament < 1 || c.tournament > c.population)
    throw_invalid("ga.tournament must be between 1 and ga.population (", c.population, "), got ", c.tournament);
  if (c.elite < 0 || c.elite > c.population - 1)
    throw_invalid("ga.elite must be between 0 and ga.population - 1 (", c.population - 1, "), got ", c.elite);
  check_positive(c.bounds, "ga.bounds");
  // Genes are drawn as -bounds + 2 * bounds * U: beyond half the largest double that overflows.
  if (!std::isfinite(2 * c.bounds))
    throw_invalid("ga.bounds must be at most ", detail::shortest(std::numeric_limits<double>::max() / 2), ", got ",
                  detail::shortest(c.bounds));
  check_positive(c.mutation_sigma, "ga.mutation_sigma");
  if (c.early_stop < 0) throw_invalid("ga.early_stop must be at least 0 (0 = off), got ", c.early_stop);
  if (c.threads < 0 || c.threads > kMaxThreads)
    throw_invalid("ga.threads must be between 0 (0 = OpenMP default) and ", kMaxThreads, ", got ", c.threads);
  if (c.mutation_operator != MutationOperator::kGaussian && c.mutation_operator != MutationOperator::kUniformReset)
    throw_invalid("ga.mutation_operator must be gaussian or uniform, got ", static_cast<int>(c.mutation_operator));
  if (c.objective != ObjectiveKind::paper && c.objective != ObjectiveKind::executable)
    throw_invalid("ga.objective must be paper or executable, got ", static_cast<int>(c.objective));
}

int resolve_threads(const GAConfig& config) {
  if (config.threads > 0) return config.threads;
  const int openmp = std::max(1, omp_get_max_threads());
  if (openmp > kMaxThreads)
    throw_invalid("ga.threads is 0, so OpenMP's default applies: OMP_NUM_THREADS gives ", openmp,
                  " threads, more than the limit of ", kMaxThreads, "; set OMP_NUM_THREADS or ga.threads to at most ",
                  kMaxThreads);
  return openmp;
}

GAResult run_ga(const Objective& objective, const GAConfig& config, const ProgressFn& progress,
                const std::atomic<bool>* cancel) {
  validate(config);
  if (objective.gene_count() < 1)
    throw_invalid("the objective has no genes (order ", objective.order(), "): there is nothing to search");
  Engine engine(objective, config);
  return engine.run(progress, cancel);
}

GAResult run_ga_seeded(const Objective& objective, const GAConfig& config,
                       const std::vector<std::vector<double>>& seeds, double stop_at, const ProgressFn& progress,
                       const std::atomic<bool>* cancel, const AcceptFn& accept) {
  validate(config);
  if (objective.gene_count() < 1)
    throw_invalid("the objective has no genes (order ", objective.order(), "): there is nothing to search");
  Engine engine(objective, config);
  return engine.run(progress, cancel, &seeds, stop_at, &accept);
}

}  // namespace bezga
