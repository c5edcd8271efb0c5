#!/usr/bin/env python3
"""Seed-run baseline: the seed's GA and fitness (7) in vectorised NumPy, against the
C++ core, in one run.

    OMP_WAIT_POLICY=passive python3 bench/numpy_ga.py --cpp build/h5/bench/bench_plan

The GA is cpp/include/bezga/planning/ga.hpp step for step (initial population, elitism, tournament,
two-point crossover, Gaussian mutation, fitness cache for elites and children bitwise equal
to a parent), with the random numbers of std::mt19937_64 reimplemented in Python
(U = (x >> 11) * 2^-53, Box-Muller normals), so that it reproduces the C++ run draw for draw.
The fitness is objective_paper.cpp's: SAC_i = configurations available at point i (lambda
near a box), summed, / (switches + 2) on the fewest-switch route (route.hpp). What is
vectorised: per generation, every individual that needs an evaluation is done in one batch:
the Bézier sampling of all their curves (k x n x 3), one call of bench/numpy_ik.py's
branch_validity on all k * n points, the configuration masks and counts, and the switch
count (the route's greedy as run lengths and pointer doubling over the points, all curves at
once). The breeding itself stays a Python loop: its draws depend on each other (a crossover
draw decides whether cut points are drawn, a mutation draw whether a normal is), so they
cannot be drawn ahead; it is ~1000 draws and ~100 small row copies per generation.

The driver, in one process tree: (1) checks the pieces (mt19937_64 reference value; the
Bézier path, branch validity, switches and fitness against bezga's Planner.evaluate on random
curves, with and without the Table 5 boxes; the vectorised switch count against route.cpp's
walk), (2) times the C++ core: bench_plan's SeedRun (1 and 2 threads, 3 repetitions; only for
the 200-generation seed run) and Planner(...).plan(3) through the Python API (threads 1 and
2, --repeats runs), which also gives the result to reproduce, (3) times the NumPy GA
(--repeats runs within --budget seconds) and checks that it reproduces the C++ run bit for
bit (best fitness, control points, best and mean fitness of every generation, evaluations),
and (4) prints the table and the ratios of this run, with the CPU others used meanwhile.
It exits non-zero when a check fails. `--generations 20` makes a quick run.

NumPy runs on one thread (element-wise ufuncs; no BLAS call in the hot path).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, fields

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # no BLAS in the hot path; keep it so

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from numpy_ik import Robot, branch_validity  # noqa: E402

NEAR_TOLERANCE = 1e-12  # obstacles.hpp kNearTolerance
TWO_PI = 6.28318530717958647692  # ga.cpp kTwoPi
SEED_START, SEED_GOAL = (-0.1, 0.2, 0.7), (0.3, -0.1, 0.4)  # the seed's line A -> B (scenario.hpp)


# ---------------------------------------------------------------------------------------------
# Random numbers: std::mt19937_64 and ga.hpp's GaRandom on top of it.


class MT19937_64:
    """std::mt19937_64 (Matsumoto-Nishimura 64-bit MT, the C++11 parameters), pure Python."""

    N, M = 312, 156
    MATRIX_A = 0xB5026F5AA96619E9
    UPPER, LOWER = 0xFFFFFFFF80000000, 0x7FFFFFFF
    MASK = (1 << 64) - 1

    def __init__(self, seed: int = 5489):
        mt = [seed & self.MASK]
        for i in range(1, self.N):
            mt.append((6364136223846793005 * (mt[-1] ^ (mt[-1] >> 62)) + i) & self.MASK)
        self.mt, self.index = mt, self.N

    def _twist(self):
        mt, n, m, a, up, lo = self.mt, self.N, self.M, self.MATRIX_A, self.UPPER, self.LOWER
        for i in range(n):
            x = (mt[i] & up) | (mt[(i + 1) % n] & lo)
            mt[i] = mt[(i + m) % n] ^ (x >> 1) ^ (a if x & 1 else 0)
        self.index = 0

    def __call__(self) -> int:
        if self.index >= self.N:
            self._twist()
        y = self.mt[self.index]
        self.index += 1
        y ^= (y >> 29) & 0x5555555555555555
        y ^= (y << 17) & 0x71D67FFFEDA60000
        y ^= (y << 37) & 0xFFF7EEE000000000
        y ^= y >> 43
        return y & self.MASK


class GaRandom:
    """ga.hpp GaRandom: U = (x >> 11) * 2^-53, below(n) = floor(U n) (clamped), Box-Muller normals."""

    def __init__(self, seed: int):
        self.engine = MT19937_64(seed)
        self.draws = 0

    def uniform(self) -> float:
        self.draws += 1
        return (self.engine() >> 11) * 2.0**-53

    def below(self, n: int) -> int:
        i = int(self.uniform() * n)
        return i if i < n else n - 1

    def normal(self) -> float:
        u1 = 1.0 - self.uniform()
        u2 = self.uniform()
        return math.sqrt(-2.0 * math.log(u1)) * math.cos(TWO_PI * u2)


def check_mt19937_64():
    """The C++ standard's check: the 10000th output of a default-constructed mt19937_64."""
    g = MT19937_64()
    for _ in range(9999):
        g()
    value = g()
    if value != 9981545732273789042:
        sys.exit(f"mt19937_64 reimplementation is wrong: 10000th output {value}")
    print("check: mt19937_64, 10000th output of the default seed = 9981545732273789042 (as [rand.predef])")


# ---------------------------------------------------------------------------------------------
# The objective: objective_paper.cpp, vectorised over a batch of curves.


def bernstein_weights(order: int, n: int) -> np.ndarray:
    """PathSampler's n x (order + 1) weights: bernstein() of bezier.cpp (de Casteljau's
    recurrence, the same operations in the same order) at t_i = i / (n - 1), t_{n-1} = 1."""
    t = np.arange(n, dtype=float) / (n - 1)
    t[-1] = 1.0
    s = 1.0 - t
    w = np.zeros((n, order + 1))
    w[:, 0] = 1.0
    for k in range(1, order + 1):
        w[:, k] = t * w[:, k - 1]
        for j in range(k - 1, 0, -1):
            w[:, j] = s * w[:, j] + t * w[:, j - 1]
        w[:, 0] = s * w[:, 0]
    return w


def count_switches_loop(masks: np.ndarray):
    """route.cpp's greedy walk, literally, on one (n,) mask array: (switches, gaps). The reference."""
    switches = gaps = 0
    i, n = 0, len(masks)
    while i < n:
        if masks[i] == 0:
            while i < n and masks[i] == 0:
                i += 1
                gaps += 1
            switches += 1
            continue
        first_interval = True
        while i < n and masks[i] != 0:
            alive = masks[i]
            i += 1
            while i < n and (alive & masks[i]):
                alive &= masks[i]
                i += 1
            if not first_interval:
                switches += 1
            first_interval = False
    return switches, gaps


def count_switches(masks: np.ndarray):
    """The same greedy on (k, n) uint8 masks, vectorised over curves and points: (switches, gaps).

    An interval that starts at point j (m_j != 0) lasts as long as some configuration of m_j
    stays available, so it ends just before reach(j) = max over configurations c in m_j of the
    first point >= j without c (one reversed minimum.accumulate per configuration). The greedy
    walks j -> reach(j) (and j -> j + 1 through a gap); the interval starts are the non-gap
    points of that walk from 0, counted by pointer doubling (log2(n) gathers). Then
    switches = intervals - gap-free stretches + gap runs (route.hpp: the first interval of a
    stretch is free, each gap run is one switch)."""
    k, n = masks.shape
    idx = np.arange(n)
    gap = masks == 0
    reach = np.zeros((k, n), np.int64)
    for c in range(4):
        stop = np.where((masks >> c) & 1 != 0, n, idx)  # n where c is available, else j
        reach = np.maximum(reach, np.minimum.accumulate(stop[:, ::-1], axis=1)[:, ::-1])
    step = np.empty((k, n + 1), np.int64)  # column n: the end, a fixed point
    step[:, :n] = np.where(gap, idx + 1, reach)
    step[:, n] = n
    count = np.zeros((k, n + 1), np.int64)  # interval starts on the walk from j to step(j), j excluded
    count[:, :n] = ~gap
    hops = 1
    while hops < n + 1:
        count += np.take_along_axis(count, step, axis=1)
        step = np.take_along_axis(step, step, axis=1)
        hops *= 2
    intervals = count[:, 0]
    run_start = np.empty((k, n), bool)  # point j starts a gap run or a gap-free stretch
    run_start[:, 0] = True
    run_start[:, 1:] = gap[:, 1:] != gap[:, :-1]
    stretches = (~gap & run_start).sum(1)
    gap_runs = (gap & run_start).sum(1)
    return intervals - stretches + gap_runs, gap.sum(1)


class PaperFitness:
    """objective_paper.cpp for curves of one order: genes (k, 3 (order - 1)) -> fitness (k,)."""

    def __init__(
        self,
        robot: Robot,
        order=3,
        points=1000,
        start=SEED_START,
        goal=SEED_GOAL,
        rotation=None,
        obstacles=(),
        safe_distance=0.05,
        reduction=-1.0,
    ):
        self.robot, self.order, self.points = robot, order, points
        self.start, self.goal = np.asarray(start, float), np.asarray(goal, float)
        self.rotation = np.eye(3) if rotation is None else np.asarray(rotation, float)
        self.weights = bernstein_weights(order, points)
        self.boxes = [(np.asarray(lo, float), np.asarray(hi, float)) for lo, hi in obstacles]
        limit = safe_distance + NEAR_TOLERANCE
        self.threshold2 = limit * limit
        self.reduction = float(reduction)

    @property
    def dim(self):
        return 3 * (self.order - 1)

    def control_points(self, genes: np.ndarray) -> np.ndarray:
        genes = np.asarray(genes, float).reshape(-1, self.order - 1, 3)
        cp = np.empty((len(genes), self.order + 1, 3))
        cp[:, 0], cp[:, 1:-1], cp[:, -1] = self.start, genes, self.goal
        return cp

    def paths(self, cp: np.ndarray) -> np.ndarray:
        """(k, order + 1, 3) -> (k, n, 3); sum_j W_ij P_j accumulated from 0 in j order, as
        bezier.cpp's weighted_sum (so the path is the same to the bit)."""
        out = np.zeros((len(cp), self.points, 3))
        for j in range(self.order + 1):
            out += self.weights[None, :, j, None] * cp[:, None, j, :]
        return out

    def near(self, path: np.ndarray) -> np.ndarray:
        """(k, n, 3) -> (k, n) bool: within delta of some box (obstacles.cpp near_mask)."""
        near = np.zeros(path.shape[:2], bool)
        for lo, hi in self.boxes:
            below, above = lo - path, path - hi
            gap = np.where(below > 0, below, np.where(above > 0, above, 0.0))
            d2 = 0.0 + gap[..., 0] * gap[..., 0]
            d2 = d2 + gap[..., 1] * gap[..., 1]
            d2 = d2 + gap[..., 2] * gap[..., 2]
            near |= d2 <= self.threshold2
        return near

    def availability(self, path: np.ndarray):
        """(k, n, 3) -> (k, n, 8) bool branches, (k, n, 4) bool configurations, (k, n) uint8 masks."""
        k, n, _ = path.shape
        valid8 = branch_validity(self.robot, self.rotation, path.reshape(k * n, 3)).reshape(k, n, 8)
        conf = valid8[..., 0::2] | valid8[..., 1::2]  # C_k = branches 2k, 2k + 1
        masks = (conf[..., 0] | (conf[..., 1] << 1) | (conf[..., 2] << 2) | (conf[..., 3] << 3)).astype(np.uint8)
        return valid8, conf, masks

    def __call__(self, genes: np.ndarray) -> np.ndarray:
        return self.evaluate(genes)["fitness"]

    def evaluate(self, genes: np.ndarray) -> dict:
        path = self.paths(self.control_points(genes))
        valid8, conf, masks = self.availability(path)
        counts = conf.sum(axis=2)
        if self.boxes:
            near = self.near(path)
            far_sum, near_sum = np.where(near, 0, counts).sum(1), np.where(near, counts, 0).sum(1)
        else:
            far_sum, near_sum = counts.sum(1), np.zeros(len(path), np.int64)
        switches, gaps = count_switches(masks)
        total = far_sum.astype(float) + self.reduction * near_sum.astype(float)
        return {
            "fitness": total / (switches + 2),
            "total_available": counts.sum(1),
            "switches": switches,
            "gaps": gaps,
            "path": path,
            "valid8": valid8,
        }


# ---------------------------------------------------------------------------------------------
# The GA: ga.cpp's Engine, draw for draw.


@dataclass
class GAConfig:
    """Table 3 (ga.hpp GAConfig; Gaussian mutation, no early stop)."""

    population: int = 100
    generations: int = 200
    crossover: float = 0.89
    mutation: float = 0.05
    tournament: int = 2
    elite: int = 1
    bounds: float = 0.5517
    seed: int = 0
    mutation_sigma: float = 0.1


def same_bits(a, b) -> bool:
    return np.asarray(a, float).tobytes() == np.asarray(b, float).tobytes()


def run_ga(fitness: PaperFitness, config: GAConfig) -> dict:
    """ga.cpp's run; per generation, one fitness call on all the individuals to evaluate."""
    rng = GaRandom(config.seed)
    size, dim, b = config.population, fitness.dim, config.bounds

    def tournament(fit):
        winner = rng.below(size)
        for _ in range(1, config.tournament):
            challenger = rng.below(size)
            if fit[challenger] > fit[winner]:
                winner = challenger
        return winner

    def mutate(genes):  # a list of Python floats, in place
        for d in range(dim):
            if not (rng.uniform() < config.mutation):
                continue
            genes[d] = min(b, max(-b, genes[d] + config.mutation_sigma * b * rng.normal()))

    def breed(pop, fit):
        order = sorted(range(size), key=lambda i: -fit[i])  # descending; sorted() is stable
        genes, new_fit = [], [None] * size
        for i in range(config.elite):
            genes.append(list(pop[order[i]]))
            new_fit[i] = fit[order[i]]
        i = config.elite
        while i < size:
            pa, pb = tournament(fit), tournament(fit)
            c1, c2 = list(pop[pa]), list(pop[pb])
            room_for_two = i + 1 < size
            if rng.uniform() < config.crossover and dim >= 2:
                cut1, cut2 = 1 + rng.below(dim), 1 + rng.below(dim - 1)
                if cut2 >= cut1:
                    cut2 += 1
                else:
                    cut1, cut2 = cut2, cut1
                c1[cut1:cut2], c2[cut1:cut2] = c2[cut1:cut2], c1[cut1:cut2]
            children = (c1, c2) if room_for_two else (c1,)
            for child in children:
                mutate(child)
                for parent in (pa, pb):  # a child bitwise equal to a parent keeps its fitness
                    if same_bits(child, pop[parent]):
                        new_fit[len(genes)] = fit[parent]
                        break
                genes.append(child)
            i += len(children)
        return genes, new_fit

    pop = [[-b + 2 * b * rng.uniform() for _ in range(dim)] for _ in range(size)]
    fit = [None] * size
    out = {
        "best_fitness": -math.inf,
        "best_genes": None,
        "best_generation": 0,
        "best_history": [],
        "mean_history": [],
        "evaluations": 0,
        "fitness_seconds": 0.0,
    }
    for generation in range(1, config.generations + 1):
        if generation > 1:
            pop, fit = breed(pop, fit)
        todo = [i for i in range(size) if fit[i] is None]
        if todo:
            t0 = time.process_time()  # CPU time: the split stays meaningful on a loaded machine
            for i, v in zip(todo, fitness(np.array([pop[i] for i in todo])).tolist()):
                fit[i] = v
            out["fitness_seconds"] += time.process_time() - t0
        out["evaluations"] += len(todo)
        best, total = 0, 0.0
        for i in range(size):  # serial sum, lowest index on ties, as ga.cpp
            total += fit[i]
            if fit[i] > fit[best]:
                best = i
        out["best_history"].append(fit[best])
        out["mean_history"].append(total / size)
        if fit[best] > out["best_fitness"]:
            out["best_fitness"], out["best_genes"], out["best_generation"] = fit[best], list(pop[best]), generation
    out["generations_run"] = config.generations
    out["draws"] = rng.draws
    # The analysis of the best curve that Planner::plan ends with (its counts only).
    final = fitness.evaluate(np.array([out["best_genes"]]))
    out["control_points"] = fitness.control_points(np.array(out["best_genes"]))[0]
    out["total_available"], out["switches"] = int(final["total_available"][0]), int(final["switches"][0])
    return out


# ---------------------------------------------------------------------------------------------
# Checks against the C++ core.

TABLE5_BOXES = [
    ((-0.2, -0.3, 0.5), (0.1, 0.0, 0.6)),
    ((0.2, 0.3, 0.5), (0.3, 0.4, 0.6)),
    ((-0.1, 0.3, 0.4), (0.0, 0.4, 0.5)),
]


def seed_planner(bezga, threads=1, generations=200, obstacles=()):
    scenario = bezga.Scenario(
        start=SEED_START,
        goal=SEED_GOAL,  # R = I, 1000 points, no obstacle by default
        obstacles=[bezga.Box(lo, hi) for lo, hi in obstacles],
    )
    return bezga.Planner(
        bezga.Robot.preset("paper-limited"), scenario, bezga.GAConfig(threads=threads, generations=generations)
    )


def check_pieces(bezga, fitness: PaperFitness, curves=200):
    """Random order-3 curves in the gene box: path, 8-branch availability, switches and fitness
    against Planner.evaluate (the C++ objective and its analysis), the fitness with the Table 5
    boxes too, and the vectorised switch count against the literal loop."""
    planner = seed_planner(bezga)
    rng = np.random.default_rng(7)
    genes = rng.uniform(-0.5517, 0.5517, (curves, fitness.dim))
    ours = fitness.evaluate(genes)
    path_bits = valid_bad = fit_bad = sw_bad = 0
    for k in range(curves):
        r = planner.evaluate(fitness.control_points(genes[k])[0])
        path_bits += not same_bits(r.path, ours["path"][k])
        valid_bad += int((np.asarray(r.available8, bool) != ours["valid8"][k]).sum())
        fit_bad += not same_bits(r.best_fitness, ours["fitness"][k])
        sw_bad += r.switches != ours["switches"][k]
    print(
        f"check: {curves} random order-3 curves against Planner.evaluate: paths not bit-equal {path_bits}, "
        f"branch decisions differing {valid_bad} of {curves * fitness.points * 8}, switch counts differing {sw_bad}, "
        f"fitness not bit-equal {fit_bad}"
    )
    boxed = PaperFitness(fitness.robot, obstacles=TABLE5_BOXES)
    boxed_planner = seed_planner(bezga, obstacles=TABLE5_BOXES)
    near_genes = rng.uniform(-0.3, 0.4, (curves // 4, fitness.dim))  # curves that pass near the boxes
    boxed_ours = boxed.evaluate(near_genes)
    near_points = near_bad = boxed_fit_bad = 0
    for k in range(len(near_genes)):
        r = boxed_planner.evaluate(boxed.control_points(near_genes[k])[0])
        near_points += int(r.points_near_obstacles)
        boxed_fit_bad += not same_bits(r.best_fitness, boxed_ours["fitness"][k])
        near_bad += int((np.asarray(r.near_obstacle, bool) != boxed.near(boxed_ours["path"][k : k + 1])[0]).sum())
    print(
        f"check: {len(near_genes)} curves with the Table 5 boxes (lambda = -1, delta = 0.05): {near_points} points "
        f"near a box, near flags differing {near_bad}, fitness not bit-equal {boxed_fit_bad}"
    )
    # The switch-count scan against the literal loop, on masks with many runs, gaps and switches.
    masks = rng.choice(np.array([0, 1, 3, 5, 6, 8, 12, 15], np.uint8), size=(50, 400))
    masks = np.tile(np.repeat(masks, rng.integers(1, 6, size=400), axis=1), 3)[:, : fitness.points]
    masks = np.concatenate([masks, fitness.availability(ours["path"][:10])[2]])  # and a few real ones
    scan = count_switches(masks)[0]
    loop = np.array([count_switches_loop(m.tolist())[0] for m in masks])
    bad = int((scan != loop).sum())
    print(f"check: vectorised switch count against route.cpp's walk on {len(masks)} mask rows: {bad} differ")
    failed = path_bits or valid_bad or fit_bad or sw_bad or near_bad or boxed_fit_bad or bad
    return not failed


def compare_runs(ours: dict, theirs, label: str) -> bool:
    """NumPy GA result against a bezga PlanResult of the same configuration."""
    hist = np.asarray(theirs.fitness_history)
    mean = np.asarray(theirs.mean_fitness_history)
    diverge = [
        g + 1
        for g in range(len(hist))
        if not (same_bits(hist[g], ours["best_history"][g]) and same_bits(mean[g], ours["mean_history"][g]))
    ]
    cp_diff = float(np.abs(np.asarray(theirs.control_points) - ours["control_points"]).max())
    same = {
        "best fitness": same_bits(theirs.best_fitness, ours["best_fitness"]),
        "control points (bitwise)": same_bits(theirs.control_points, ours["control_points"]),
        "best generation": theirs.best_generation == ours["best_generation"],
        "evaluations": theirs.evaluations == ours["evaluations"],
        "best and mean history (bitwise, every generation)": not diverge,
        "total available": theirs.total_available == ours["total_available"],
        "switches": theirs.switches == ours["switches"],
    }
    ok = all(same.values())
    print(
        f"reproduction, {label}: {'MATCH' if ok else 'DIFFERS'}: C++ best {theirs.best_fitness:.17g} at generation "
        f"{theirs.best_generation}, {theirs.evaluations} evaluations, total available {theirs.total_available}, "
        f"switches {theirs.switches}; NumPy best {ours['best_fitness']:.17g} at generation {ours['best_generation']}, "
        f"{ours['evaluations']} evaluations, total available {ours['total_available']}, switches {ours['switches']}; "
        f"control points max |diff| {cp_diff:.3g}; {ours['draws']} random draws"
    )
    for what, equal in same.items():
        if not equal:
            print(
                f"  differs: {what}" + (f" (first generation: {diverge[0]})" if diverge and "history" in what else "")
            )
    return ok


# ---------------------------------------------------------------------------------------------
# Timings.

CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


def _machine_busy_seconds():
    """CPU seconds the whole machine (all CPUs) spent other than idle and iowait."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:9]]  # user .. steal (guest is inside user)
    return (sum(v) - v[3] - v[4]) / CLOCK_TICKS


def _own_seconds():
    t = os.times()  # this process (all its threads) and its waited-for children
    return t.user + t.system + t.children_user + t.children_system


def load_average():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def wait_until_quiet(max_others: float, patience=300.0) -> float:
    """Waits (at most `patience` s) until the rest of the machine uses below max_others cores
    over 2 s; returns the seconds waited."""
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < patience:
        with Timed() as timed:
            time.sleep(2.0)
        if timed.others < max_others:
            break
    return time.perf_counter() - t0


class Timed:
    """Wall time of a block, the CPU time of this process tree in it, and the CPU the rest of
    the machine used meanwhile, in cores (machine busy time minus ours, over the wall time)."""

    def __enter__(self):
        self.b0, self.o0, self.t0 = _machine_busy_seconds(), _own_seconds(), time.perf_counter()
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self.t0
        self.cpu = _own_seconds() - self.o0
        self.others = max(0.0, (_machine_busy_seconds() - self.b0 - self.cpu) / self.wall)


class Row:
    """One timed configuration: per run, its round, the wall time, our CPU time (None if
    unknown) and the others' CPU meanwhile."""

    def __init__(self, label):
        self.label, self.rounds, self.times, self.cpus, self.others = label, [], [], [], []

    def add(self, round_, wall, cpu, others):
        self.rounds.append(round_)
        self.times.append(wall)
        self.cpus.append(cpu)
        self.others.append(others)

    @property
    def median(self):
        return statistics.median(self.times)

    @property
    def cpu_median(self):
        return statistics.median(self.cpus) if None not in self.cpus else None

    def round_median(self, round_):
        return statistics.median(t for r, t in zip(self.rounds, self.times) if r == round_)

    def cells(self):
        cpu = "-" if self.cpu_median is None else f"{self.cpu_median:.3f}"
        return (
            f"| {self.label} | {self.median:.3f} | {cpu} | {', '.join(f'{t:.3f}' for t in self.times)} | "
            f"{', '.join(f'{o:.2f}' for o in self.others)} |"
        )


def bench_plan_seed_run(binary: str, rows: dict, round_: int):
    """One bench_plan SeedRun call (1 and 2 threads, 3 repetitions each, JSON), its wall times
    added to rows[threads] (created on the first call); the others' CPU is the whole call's."""
    cmd = [binary, "--benchmark_filter=^SeedRun/", "--benchmark_format=json"]
    with Timed() as timed:
        out = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    for b in out["benchmarks"]:
        if b.get("run_type") == "aggregate":
            continue
        threads = int(b["run_name"].split("/")[1])  # SeedRun/<threads>/...; the "threads" key is ambiguous
        if threads not in rows:
            rows[threads] = Row(f"C++ bench_plan SeedRun, {threads} thread{'s' if threads > 1 else ''}")
            print(
                f"{rows[threads].label}: best {b['best_fitness']:g} at generation {b['best_generation']:g}, "
                f"{b['evaluations']:g} evaluations, kernel {b.get('label', '?')}; command: {' '.join(cmd)}"
            )
        scale = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[b["time_unit"]]
        rows[threads].add(round_, b["real_time"] * scale, None, timed.others)


def same_plan(a, b) -> bool:
    """Two PlanResults equal in everything but the wall time and the thread count."""
    for f in fields(a):
        if f.name in ("wall_time", "threads"):
            continue
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            if np.shape(x) != np.shape(y) or np.asarray(x).tobytes() != np.asarray(y).tobytes():
                return False
        elif x != y:
            return False
    return True


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        "--cpp",
        help="path to bench_plan (e.g. build/h5/bench/bench_plan); it times the 200-generation "
        "seed run only, so it is skipped for other --generations",
    )
    parser.add_argument("--generations", type=int, default=200, help="GA generations (default 200, the seed run)")
    parser.add_argument(
        "--repeats",
        type=int,
        default=3,
        help="rounds of timed runs, each: bench_plan, the Python API, the NumPy GA (medians reported)",
    )
    parser.add_argument(
        "--budget",
        type=float,
        default=300.0,
        help="seconds for the NumPy GA runs: no further run starts if it would exceed them (the first always runs)",
    )
    parser.add_argument(
        "--quiet",
        type=float,
        metavar="CORES",
        help="before each round, wait (up to 300 s) until the others use fewer than CORES cores",
    )
    args = parser.parse_args()
    if args.generations < 1:
        parser.error(f"--generations must be at least 1, got {args.generations}")
    if args.repeats < 1:
        parser.error(f"--repeats must be at least 1, got {args.repeats}")

    import bezga

    print(
        f"start: load average {load_average()}; OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY', '(unset)')}; "
        f"NumPy {np.__version__}, Python {sys.version.split()[0]}, bezga {bezga.__version__} "
        f"({bezga.simd_variant()}); {os.cpu_count()} CPUs"
    )
    fitness = PaperFitness(Robot.preset("paper-limited"))  # the seed scenario: A -> B, R = I, 1000 points
    check_mt19937_64()
    if not check_pieces(bezga, fitness):
        sys.exit("FAILED: the NumPy objective differs from the C++ one (see the checks above)")

    # Rounds of: bench_plan (1 and 2 threads), the Python API (1 and 2 threads; it also gives the
    # result to reproduce) and the NumPy GA, so that the machine's load varies alike for all.
    if args.cpp and args.generations != 200:
        print(f"(bench_plan skipped: its SeedRun has 200 generations, not {args.generations})")
    bench_rows, api = {}, {}
    planners = {t: seed_planner(bezga, threads=t, generations=args.generations) for t in (1, 2)}
    api_rows = {t: Row(f"C++ via Python API Planner.plan(3), threads={t}") for t in (1, 2)}
    numpy_row = Row("NumPy GA, 1 thread")
    for round_ in range(args.repeats):
        if numpy_row.times and sum(numpy_row.times) + numpy_row.times[-1] > args.budget:
            print(
                f"(stopped after {len(numpy_row.times)} rounds: another NumPy run would exceed --budget {args.budget:g} s)"
            )
            break
        if args.quiet is not None:
            print(
                f"round {round_ + 1}: waited {wait_until_quiet(args.quiet):.0f} s for the others to use < {args.quiet:g} cores"
            )
        if args.cpp and args.generations == 200:
            bench_plan_seed_run(args.cpp, bench_rows, round_)
        for t, planner in planners.items():
            with Timed() as timed:
                api[t] = planner.plan(3)
            api_rows[t].add(round_, timed.wall, timed.cpu, timed.others)
        with Timed() as timed:
            ours = run_ga(fitness, GAConfig(generations=args.generations))
        numpy_row.add(round_, timed.wall, timed.cpu, timed.others)
    deterministic = same_plan(api[1], api[2])
    print(f"check: C++ results on 1 and 2 threads identical (all but wall time and threads): {deterministic}")
    print(
        f"NumPy GA, last run: {ours['evaluations']} evaluations; CPU time {numpy_row.cpus[-1]:.2f} s, of which "
        f"fitness calls {ours['fitness_seconds']:.2f} s ({ours['fitness_seconds'] / ours['evaluations'] * 1e3:.2f} ms "
        f"per curve), the rest mostly the breeding in Python"
    )
    matched = compare_runs(ours, api[1], f"{args.generations} generations")

    print(f"\nend: load average {load_average()}\n")
    rows = [bench_rows[t] for t in sorted(bench_rows)] + list(api_rows.values()) + [numpy_row]
    print(
        "| run | wall time, median (s) | CPU time, median (s) | wall times (s) | others' CPU during each (cores of 2) |"
    )
    print("|---|---:|---:|---|---|")
    for r in rows:
        print(r.cells())
    print()
    one, two = (bench_rows[1], bench_rows[2]) if bench_rows else (api_rows[1], api_rows[2])
    for cpp in (one, two):  # each round's NumPy run over the same round's C++ runs: the load varies less
        ratios = [numpy_row.times[r] / cpp.round_median(r) for r in range(len(numpy_row.times))]
        print(
            f"wall: NumPy / {cpp.label}: {numpy_row.median / cpp.median:.1f}x (medians); per round "
            f"{', '.join(f'{x:.1f}' for x in ratios)}x, median {statistics.median(ratios):.1f}x"
        )
    speedups = [one.round_median(r) / two.round_median(r) for r in range(len(numpy_row.times))]
    print(
        f"wall: C++, 1 thread / 2 threads: {one.median / two.median:.2f}x (medians); per round "
        f"{', '.join(f'{x:.2f}' for x in speedups)}x"
    )
    print(f"CPU time: NumPy / {api_rows[1].label}: {numpy_row.cpu_median / api_rows[1].cpu_median:.1f}x")
    if bench_rows:
        print(
            f"wall: Python API / bench_plan: {api_rows[1].median / one.median:.3f} (1 thread), "
            f"{api_rows[2].median / two.median:.3f} (2 threads)"
        )
    print(f"reproduced the C++ run: {'yes' if matched else 'NO'}")
    if not (matched and deterministic):
        sys.exit(
            "FAILED: "
            + (
                "the NumPy GA does not reproduce the C++ run"
                if not matched
                else "the C++ results differ between 1 and 2 threads"
            )
        )


if __name__ == "__main__":
    main()
