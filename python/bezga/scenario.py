"""The planning problem and the GA's settings, as plain frozen dataclasses.

Defaults are the seed's (Table 3, section 4); ``validate()`` runs the core's own checks so that
Python and C++ users get the same messages.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

from . import _core
from ._arrays import INT_MAX, as_float, as_int, as_vector, show

MAX_POINTS: int = _core.MAX_POINTS
"""The most points a scenario may have (the core's limit: memory is about 100 bytes per point and thread)."""

MAX_OBSTACLE_COORDINATE: float = _core.MAX_OBSTACLE_COORDINATE
"""The largest |coordinate| of a box corner, in metres (the core's limit: squared distances stay exact)."""

MAX_THREADS = 1024
"""The most threads a plan may ask for: a bound far above any machine, so that a typo cannot make the
core try to start tens of thousands of threads (the GA's pool, and the OpenMP team of batch calls,
fail or end the process when thread creation fails)."""


@dataclass(frozen=True)
class Box:
    """An axis-aligned box obstacle, corners in metres."""

    min: tuple[float, float, float]
    max: tuple[float, float, float]

    def __post_init__(self):
        object.__setattr__(self, "min", as_vector(self.min, "box.min", 3))
        object.__setattr__(self, "max", as_vector(self.max, "box.max", 3))
        for axis, lo, hi in zip("xyz", self.min, self.max):
            for end, value in (("min", lo), ("max", hi)):
                if abs(value) > MAX_OBSTACLE_COORDINATE:
                    raise ValueError(
                        f"box: {axis} {end} must be at most {MAX_OBSTACLE_COORDINATE:g} m in magnitude, got {value:g}"
                    )
            if lo > hi:
                raise ValueError(f"box: {axis} min {lo:g} is above max {hi:g}")


MAX_OBSTACLES = 1000
"""The most boxes a scenario may hold: each is checked against every point of every candidate path,
and drawn in the figures; a scene of more belongs in a coarser model."""


def check_obstacle_count(count: int, what: str = "obstacles") -> None:
    """ValueError naming ``what`` when ``count`` boxes are more than MAX_OBSTACLES (checked before any is built)."""
    if count > MAX_OBSTACLES:
        raise ValueError(f"{what}: {count:,} boxes, more than the {MAX_OBSTACLES:,} a scenario may hold")


def as_boxes(obstacles) -> tuple[Box, ...]:
    """``obstacles`` as a tuple of bezga.Box; TypeError naming ``obstacles`` (or the item) otherwise,
    ValueError for more than MAX_OBSTACLES."""
    if isinstance(obstacles, Box):
        raise TypeError("obstacles must be a sequence of bezga.Box, got a single Box (wrap it in a list)")
    try:
        boxes = tuple(obstacles)
    except TypeError:
        raise TypeError(f"obstacles must be a sequence of bezga.Box, got {type(obstacles).__name__}") from None
    check_obstacle_count(len(boxes))
    for i, box in enumerate(boxes):
        if not isinstance(box, Box):
            raise TypeError(f"obstacles[{i}] must be a bezga.Box, got {type(box).__name__}")
    return boxes


@dataclass(frozen=True)
class Scenario:
    """From ``start`` to ``goal``, ``points`` samples, tool orientation rpy = (roll, pitch, yaw) at the start.

    Every field has the seed's default, as C++ ``bezga::Scenario{}`` has: ``Scenario()`` is the
    seed's straight line from A(-0.1, 0.2, 0.7) to B(0.3, -0.1, 0.4) m with no obstacle.
    ``goal_rpy`` is the orientation at the goal (None: the same as ``rpy``, the seed's fixed
    orientation); along the path the orientation is the slerp between the two.
    """

    start: tuple[float, float, float] = (-0.1, 0.2, 0.7)
    goal: tuple[float, float, float] = (0.3, -0.1, 0.4)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    points: int = 1000
    obstacles: tuple[Box, ...] = ()
    safe_distance: float = 0.05
    reduction: float = -1.0
    arc_length: bool = False
    goal_rpy: tuple[float, float, float] | None = None
    # The smallest wrist margin |sin θ5| an "executable" result may have (docs/executable.md says why 5e-4).
    min_wrist_margin: float = _core.DEFAULT_MIN_WRIST_MARGIN

    def __post_init__(self):
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731 (frozen)
        set_("start", as_vector(self.start, "start", 3))
        set_("goal", as_vector(self.goal, "goal", 3))
        set_("rpy", as_vector(self.rpy, "rpy", 3))
        if self.goal_rpy is not None:
            set_("goal_rpy", as_vector(self.goal_rpy, "goal_rpy", 3))
        set_("points", as_int(self.points, "points"))
        if not 2 <= self.points <= MAX_POINTS:
            raise ValueError(
                f"points must be {'at least 2' if self.points < 2 else f'at most {MAX_POINTS}'}, "
                f"got {show(self.points)}"
            )
        set_("obstacles", as_boxes(self.obstacles))
        set_("safe_distance", as_float(self.safe_distance, "safe_distance"))
        if self.safe_distance < 0:
            raise ValueError(f"safe_distance must be at least 0, got {self.safe_distance:g}")
        set_("reduction", as_float(self.reduction, "reduction"))
        set_("min_wrist_margin", as_float(self.min_wrist_margin, "min_wrist_margin"))
        if not 0 <= self.min_wrist_margin <= 1:
            raise ValueError(f"min_wrist_margin must be between 0 and 1 (|sin θ5|), got {self.min_wrist_margin:g}")
        if not isinstance(self.arc_length, bool):
            raise TypeError(f"arc_length must be True or False, got {self.arc_length!r}")


@dataclass(frozen=True)
class GAConfig:
    """The genetic algorithm's settings; the defaults are the seed's Table 3 (docs/paper.md readings 8, 10)."""

    population: int = 100
    generations: int = 200
    crossover: float = 0.89
    mutation: float = 0.05
    tournament: int = 2
    elite: int = 1
    bounds: float = 0.5517
    seed: int = 0
    early_stop: int = 0  # stop after this many generations without improvement; 0 = never
    mutation_operator: str = "gaussian"  # or "uniform" (reset the gene uniformly within the bounds)
    mutation_sigma: float = 0.1  # gaussian: standard deviation as a fraction of bounds
    threads: int = 0  # 0 = OMP_NUM_THREADS if set, else one per core (omp_get_max_threads)
    objective: str = "paper"  # or "executable": coverage, then whole-arm clearance, then joint length (issue 5)
    # executable only: False = stop as soon as the best path is executable and clear (the roadmap seeds
    # the GA, issue 11); True = run every generation to improve it further.
    refine: bool = False

    def __post_init__(self):
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731 (frozen)
        for name in ("population", "generations", "tournament", "elite", "seed", "early_stop", "threads"):
            set_(name, as_int(getattr(self, name), name))
        for name in ("crossover", "mutation", "bounds", "mutation_sigma"):
            set_(name, as_float(getattr(self, name), name))
        # The core holds these in C ints: a larger value would not even reach its own checks.
        for name in ("population", "generations", "tournament", "elite", "early_stop", "threads"):
            if getattr(self, name) > INT_MAX:
                raise ValueError(f"{name} must be at most {INT_MAX}, got {show(getattr(self, name))}")
        if self.population < 2:
            raise ValueError(f"population must be at least 2, got {show(self.population)}")
        if self.generations < 1:
            raise ValueError(f"generations must be at least 1, got {show(self.generations)}")
        for name in ("crossover", "mutation"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} is a probability and must be in [0, 1], got {getattr(self, name):g}")
        if not 1 <= self.tournament <= self.population:
            raise ValueError(
                f"tournament must be between 1 and population ({self.population}), got {show(self.tournament)}"
            )
        if not 0 <= self.elite < self.population:
            raise ValueError(
                f"elite must be between 0 and population - 1 ({self.population - 1}), got {show(self.elite)}"
            )
        if self.bounds <= 0:
            raise ValueError(f"bounds must be positive, got {self.bounds:g}")
        # The GA draws genes as -bounds + 2 * bounds * U (ga.hpp): beyond half the largest float that
        # overflows to inf, and the run would end in an error about control points instead of bounds.
        if not math.isfinite(2.0 * self.bounds):
            raise ValueError(f"bounds must be at most {sys.float_info.max / 2:g}, got {self.bounds:g}")
        if self.mutation_sigma <= 0:
            raise ValueError(f"mutation_sigma must be positive, got {self.mutation_sigma:g}")
        if not 0 <= self.seed < 2**64:
            raise ValueError(f"seed must be in [0, 2**64), got {show(self.seed)}")
        if self.early_stop < 0:
            raise ValueError(f"early_stop must be at least 0 (0 = off), got {show(self.early_stop)}")
        if not 0 <= self.threads <= MAX_THREADS:
            raise ValueError(
                f"threads must be between 0 (the default: OMP_NUM_THREADS, else one per core) and {MAX_THREADS}, got {show(self.threads)}"
            )
        if not isinstance(self.refine, bool):
            raise TypeError(f"refine must be True or False, got {show(self.refine)} ({type(self.refine).__name__})")
        for name, allowed in (("mutation_operator", ("gaussian", "uniform")), ("objective", ("paper", "executable"))):
            value = getattr(self, name)
            if not isinstance(value, str):
                raise TypeError(
                    f"{name} must be a string ({' or '.join(map(repr, allowed))}), got {show(value)} "
                    f"({type(value).__name__})"
                )
            if value not in allowed:
                raise ValueError(f"{name} must be {' or '.join(map(repr, allowed))}, got {show(value)}")
