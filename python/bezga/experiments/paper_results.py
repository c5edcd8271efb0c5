"""The seed paper's own numbers (its Tables 4 and 5, section 4.1's straight line, Figure 15b's largest
step) and what ``bezga paper`` did, as data: the seed's experiments (bezga.experiments.paper) fill these
in and bezga.experiments.summary formats them. A leaf module, so the two need not import each other."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..executable import ExecutableReport
from ..io.config import SEED_GOAL, SEED_START
from ..result import PlanResult
from ..robot import Robot
from ..scenario import Box, GAConfig
from ..survey import Survey

__all__ = [
    "SEED_ROBOTS",
    "SEED_SMOOTHNESS_RAD",
    "SEED_STRAIGHT_INTERVALS",
    "SEED_STRAIGHT_LINE",
    "SEED_STRAIGHT_NONE",
    "SEED_TABLE4",
    "SEED_TABLE5",
    "ExecutableCase",
    "ObstacleCase",
    "PaperRun",
    "PresetRun",
    "SeedRow",
]

SEED_ROBOTS = ("paper", "paper-limited")
"""The presets of the seed's arm: only their numbers are compared with the seed's."""


@dataclass(frozen=True)
class SeedRow:
    """One column of the seed's Table 4 or 5."""

    fitness: float
    generation: int
    control_points: tuple[tuple[float, float, float], ...]
    total: int
    obstacle: str = ""  # as printed in Table 5


SEED_TABLE4 = {
    2: SeedRow(832, 32, ((0.0611, -0.5386, 0.5517),), 1663),
    3: SeedRow(747.5, 73, ((0.3299, 0.3317, 0.4009), (0.5517, 0.5517, 0.5517)), 1494),
    4: SeedRow(695, 27, ((-0.2425, 0.2177, 0.2307), (0.2627, 0.5517, 0.5517), (0.5517, 0.5517, 0.5517)), 1389),
}
SEED_TABLE5 = {
    2: SeedRow(633.5, 2, ((0.0435, -0.2958, -0.0544),), 1266, "(0, 0.1, -0.3, -0.2, 0.5, 0.6)"),
    3: SeedRow(
        535.5, 25, ((-0.2650, 0.0424, 0.0436), (0.3937, 0.4334, 0.5517)), 1070, "(0.2, 0.3, 0.3, 0.4, 0.5, 0.6)"
    ),
    4: SeedRow(
        663.5,
        47,
        ((-0.2862, 0.0347, 0.0660), (0.3929, 0.4779, 0.5517), (0.5517, 0.5517, 0.5517)),
        1338,
        "(-0.1, 0, 0.3, 0.4, 0.4, 0.5)",
    ),
}
SEED_STRAIGHT_LINE = 847
"""Available configurations on the seed's straight line (section 4.1), out of 4 x 1000."""
# C1..C4 of the seed's Figure 4 and its points with none, shifted to 0-based point numbers: the seed's
# 1-based "(1-281)" is "(0-280)" here, as every point number bezga prints (POINTS_NOTE).
SEED_STRAIGHT_INTERVALS = ("(0-280), (308-679), (933-999)", "none", "(850-999)", "none")
SEED_STRAIGHT_NONE = "(281-307), (680-849)"
SEED_SMOOTHNESS_RAD = 0.0011  # Figure 15b: the largest |Δθ| (θ1, fourth order, obstacle)


@dataclass
class ObstacleCase:
    """One of Table 5's cases: the box, the no-obstacle path scored against it, and the new path."""

    order: int
    box: Box
    before: PlanResult = field(repr=False)
    after: PlanResult = field(repr=False)


@dataclass
class ExecutableCase:
    """One case of 4.2 or 4.3 planned again with the executable objective; both paths analysed."""

    label: str  # "order 3", "order 3 + box"
    order: int
    box: Box | None
    seed: PlanResult = field(repr=False)  # the seed objective's path (4.2 or 4.3)
    seed_report: ExecutableReport = field(repr=False)
    executable: PlanResult = field(repr=False)  # the executable objective's path
    executable_report: ExecutableReport = field(repr=False)
    executable_seed_fitness: float = float("nan")  # fitness (7) of the executable objective's path


@dataclass
class PresetRun:
    """Sections 4.1-4.4 under one robot preset, and the executable-path comparison."""

    preset: str
    robot: Robot
    survey: Survey = field(repr=False)
    straight: PlanResult = field(repr=False)
    free: dict[int, PlanResult] = field(default_factory=dict, repr=False)
    obstacle: dict[int, ObstacleCase] = field(default_factory=dict, repr=False)
    straight_report: ExecutableReport | None = field(default=None, repr=False)
    executable: list[ExecutableCase] = field(default_factory=list, repr=False)
    figures: list[Path] = field(default_factory=list)
    logs: list[Path] = field(default_factory=list)


@dataclass
class PaperRun:
    """Everything ``bezga paper`` did."""

    out: Path
    quick: bool
    ga: GAConfig
    points: int
    presets: list[PresetRun]
    summary: Path
    wall_time: float
    version: str
    date: str
    start: tuple[float, float, float] = SEED_START
    goal: tuple[float, float, float] = SEED_GOAL
    orders: tuple[int, ...] = (2, 3, 4)
    safe_distance: float = 0.05
    reduction: float = -1.0
