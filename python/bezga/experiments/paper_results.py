"""What ``bezga paper`` did, as data: the seed's experiments (bezga.experiments.paper) fill these in and
bezga.experiments.summary formats them. A leaf module, so the two need not import each other."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..executable import ExecutableReport
from ..io.config import SEED_GOAL, SEED_START
from ..result import PlanResult
from ..robot import Robot
from ..scenario import Box, GAConfig
from ..survey import Survey

__all__ = ["ExecutableCase", "ObstacleCase", "PaperRun", "PresetRun"]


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
