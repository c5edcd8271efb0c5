#pragma once
// The genetic algorithm (the seed's Table 3 and docs/paper.md readings 8 and 10), generic over an
// Objective (objective.hpp): it searches gene vectors in the box [-bounds, bounds]^D,
// D = objective.gene_count(), maximising objective.evaluate().
//
// One generation, exactly (so that another implementation can reproduce it draw for draw):
//  1. Generation 1 is the initial population: population x D genes, individual by individual,
//     gene by gene, each -bounds + 2 * bounds * U.
//  2. Each later generation: the `elite` best individuals (fitness descending, ties by lower
//     index) are copied unchanged, best first. The rest is filled in pairs, in order: parent a
//     by tournament, parent b by tournament (each: `tournament` indices drawn with
//     replacement, I = floor(U * population); the fittest wins, ties to the earliest drawn);
//     then U < crossover decides two-point crossover: cut points c1 = 1 + floor(U * D),
//     c2 = 1 + floor(U * (D - 1)), c2 += 1 if c2 >= c1, else swap them; genes [c1, c2) are
//     exchanged (D >= 2). Then child 1 and child 2 (child 2 only if there is room for it)
//     are mutated gene by gene: U < mutation decides, and the gene becomes
//       gaussian:      clip(g + mutation_sigma * bounds * N, -bounds, bounds)
//       uniform reset: -bounds + 2 * bounds * U.
//  3. The individuals whose fitness is not known are evaluated in parallel (OpenMP,
//     schedule(dynamic)); a child bitwise equal to one of its parents (no crossover and no
//     mutation, crossover of equal genes, a mutation clipped back to the same bound) and
//     every elite keeps the known fitness instead.
// Random numbers: one std::mt19937_64 seeded with `seed`, drawn only on the calling thread in
// the order above. U = (x >> 11) * 2^-53 in [0, 1); N = Box-Muller
// sqrt(-2 ln(1 - U1)) cos(2 pi U2), one normal per two draws. No standard-library
// distribution is used, so results are the same with any library and any thread count.
#include <atomic>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "bezga/core/threads.hpp"
#include "bezga/planning/objective_kind.hpp"

namespace bezga {

class Objective;

enum class MutationOperator {
  kGaussian,      // add mutation_sigma * bounds * N(0, 1), clipped to the bounds
  kUniformReset,  // replace by a uniform draw in [-bounds, bounds]
};
// "gaussian" / "uniform".
const char* to_string(MutationOperator op);
// Inverse of to_string; throws InvalidArgument naming ga.mutation_operator otherwise.
MutationOperator parse_mutation_operator(const std::string& name);

struct GAConfig {
  int population = 100;     // individuals per generation (Table 3)
  int generations = 200;    // generations, the initial population being generation 1 (Table 3)
  double crossover = 0.89;  // probability that a pair is crossed (Table 3)
  double mutation = 0.05;   // per-gene mutation probability (Table 3)
  int tournament = 2;       // tournament size (not in the paper; the usual default)
  int elite = 1;            // best individuals copied unchanged into the next generation
  double bounds = 0.5517;   // genes in [-bounds, bounds] m (docs/paper.md reading 8)
  std::uint64_t seed = 0;
  int early_stop = 0;  // 0 = off; k > 0: stop after k generations without improvement
  MutationOperator mutation_operator = MutationOperator::kGaussian;
  double mutation_sigma = 0.1;  // gaussian: standard deviation as a fraction of bounds (0.1 -> 0.055 m)
  int threads = 0;              // 0 = OpenMP's default (omp_get_max_threads())
  // What the planner maximises: the paper's fitness (objective.hpp) or the executable objective
  // (objective_executable.hpp).
  ObjectiveKind objective = ObjectiveKind::paper;
  // The executable objective only (issue 11): false = stop as soon as the best path is
  // executable and clear (roadmap.hpp seeds the population); true = run every generation.
  bool refine = false;
};

// Throws InvalidArgument naming the field ("ga.population must be at least 2, got 1") unless:
// population >= 2, generations >= 1, crossover and mutation in [0, 1], tournament in
// [1, population], elite in [0, population - 1], bounds and mutation_sigma finite and > 0,
// early_stop >= 0, threads in [0, kMaxThreads], objective one of ObjectiveKind.
void validate(const GAConfig& config);

// The threads a run uses: config.threads, or omp_get_max_threads() for 0. Throws
// InvalidArgument naming ga.threads or OMP_NUM_THREADS when that is beyond kMaxThreads.
int resolve_threads(const GAConfig& config);

// Called on the calling thread after every generation; return false to stop (the result is
// then marked interrupted).
using ProgressFn = std::function<bool(int generation, double best, double mean)>;

struct GAResult {
  std::vector<double> best_genes;  // the best individual ever evaluated (the first one found, on ties)
  double best_fitness = 0;
  std::vector<double> best_history;  // per generation: the population's best fitness
  std::vector<double> mean_history;  // per generation: the population's mean fitness
  int best_generation = 0;           // first generation whose best equals best_fitness (1-based)
  int generations_run = 0;
  bool interrupted = false;      // progress returned false or *cancel was set
  std::int64_t evaluations = 0;  // objective evaluations computed (not taken from the cache)
  int threads = 1;
};

// Runs the GA. `cancel`, when given, is read once per generation, after the progress
// callback: a raised flag stops the run after the generation in progress (at least
// generation 1 is always evaluated) and returns the partial result with interrupted = true.
// Throws InvalidArgument for a bad config or an objective without genes.
GAResult run_ga(const Objective& objective, const GAConfig& config, const ProgressFn& progress = {},
                const std::atomic<bool>* cancel = nullptr);

// The same with a seeded start (the executable objective's roadmap seeds, planner.cpp): the
// initial population is drawn exactly as above, then its first seeds.size() individuals are
// replaced by the seeds (each gene_count() values, clipped to the bounds); the run also stops
// after the first generation whose best fitness is >= stop_at and whose best genes `accept`
// takes (no accept: any); accept is asked once per new best, on the calling thread, so the run
// stays the same for every thread count. With no seeds and stop_at = +inf it is run_ga above,
// draw for draw.
using AcceptFn = std::function<bool(const std::vector<double>& genes)>;
GAResult run_ga_seeded(const Objective& objective, const GAConfig& config,
                       const std::vector<std::vector<double>>& seeds, double stop_at, const ProgressFn& progress = {},
                       const std::atomic<bool>* cancel = nullptr, const AcceptFn& accept = {});

// The GA's random numbers (see the top of this file).
class GaRandom {
 public:
  explicit GaRandom(std::uint64_t seed) : engine_(seed) {}
  std::uint64_t bits() { return engine_(); }
  double uniform() { return static_cast<double>(bits() >> 11) * 0x1p-53; }  // [0, 1)
  int below(int n) {                                                        // [0, n)
    const int i = static_cast<int>(uniform() * n);
    return i < n ? i : n - 1;
  }
  double normal();  // Box-Muller, two uniforms per call

 private:
  std::mt19937_64 engine_;
};

}  // namespace bezga
