"""The planning problem and the GA's settings, as plain frozen dataclasses.

Defaults are the seed's (Table 3, section 4); ``validate()`` runs the core's own checks so that
Python and C++ users get the same messages.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ._arrays import as_float, as_int, as_vector


@dataclass(frozen=True)
class Box:
    """An axis-aligned box obstacle, corners in metres."""

    min: tuple[float, float, float]
    max: tuple[float, float, float]

    def __post_init__(self):
        object.__setattr__(self, "min", as_vector(self.min, "box.min", 3))
        object.__setattr__(self, "max", as_vector(self.max, "box.max", 3))
        for axis, lo, hi in zip("xyz", self.min, self.max):
            if lo > hi:
                raise ValueError(f"box: {axis} min {lo:g} is above max {hi:g}")


@dataclass(frozen=True)
class Scenario:
    """From ``start`` to ``goal`` at a fixed orientation rpy = (roll, pitch, yaw), ``points`` samples."""

    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    points: int = 1000
    obstacles: tuple[Box, ...] = ()
    safe_distance: float = 0.05
    reduction: float = -1.0
    arc_length: bool = False

    def __post_init__(self):
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731 (frozen)
        set_("start", as_vector(self.start, "start", 3))
        set_("goal", as_vector(self.goal, "goal", 3))
        set_("rpy", as_vector(self.rpy, "rpy", 3))
        set_("points", as_int(self.points, "points"))
        if self.points < 2:
            raise ValueError(f"points must be at least 2, got {self.points}")
        if isinstance(self.obstacles, Box):
            raise TypeError("obstacles must be a sequence of bezga.Box, got a single Box (wrap it in a list)")
        try:
            obstacles = tuple(self.obstacles)
        except TypeError:
            raise TypeError(f"obstacles must be a sequence of bezga.Box, got {type(self.obstacles).__name__}") from None
        for i, box in enumerate(obstacles):
            if not isinstance(box, Box):
                raise TypeError(f"obstacles[{i}] must be a bezga.Box, got {type(box).__name__}")
        set_("obstacles", obstacles)
        set_("safe_distance", as_float(self.safe_distance, "safe_distance"))
        if self.safe_distance < 0:
            raise ValueError(f"safe_distance must be at least 0, got {self.safe_distance:g}")
        set_("reduction", as_float(self.reduction, "reduction"))
        if not isinstance(self.arc_length, bool):
            raise TypeError(f"arc_length must be True or False, got {self.arc_length!r}")


@dataclass(frozen=True)
class GAConfig:
    """The genetic algorithm's settings; the defaults are the seed's Table 3 (PAPER-NOTES notes 8, 10)."""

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
    threads: int = 0  # 0 = OpenMP's default
    objective: str = "paper"

    def __post_init__(self):
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731 (frozen)
        for name in ("population", "generations", "tournament", "elite", "seed", "early_stop", "threads"):
            set_(name, as_int(getattr(self, name), name))
        for name in ("crossover", "mutation", "bounds", "mutation_sigma"):
            set_(name, as_float(getattr(self, name), name))
        if self.population < 2:
            raise ValueError(f"population must be at least 2, got {self.population}")
        if self.generations < 1:
            raise ValueError(f"generations must be at least 1, got {self.generations}")
        for name in ("crossover", "mutation"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} is a probability and must be in [0, 1], got {getattr(self, name):g}")
        if not 1 <= self.tournament <= self.population:
            raise ValueError(f"tournament must be between 1 and population ({self.population}), got {self.tournament}")
        if not 0 <= self.elite < self.population:
            raise ValueError(f"elite must be between 0 and population - 1 ({self.population - 1}), got {self.elite}")
        if self.bounds <= 0:
            raise ValueError(f"bounds must be positive, got {self.bounds:g}")
        if self.mutation_sigma <= 0:
            raise ValueError(f"mutation_sigma must be positive, got {self.mutation_sigma:g}")
        if not 0 <= self.seed < 2**64:
            raise ValueError(f"seed must be in [0, 2**64), got {self.seed}")
        if self.early_stop < 0:
            raise ValueError(f"early_stop must be at least 0 (0 = off), got {self.early_stop}")
        if self.threads < 0:
            raise ValueError(f"threads must be at least 0 (0 = OpenMP's default), got {self.threads}")
        if self.mutation_operator not in ("gaussian", "uniform"):
            raise ValueError(f"mutation_operator must be 'gaussian' or 'uniform', got {self.mutation_operator!r}")
        if self.objective not in ("paper",):
            raise ValueError(f"objective must be 'paper', got {self.objective!r}")
