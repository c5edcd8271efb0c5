"""``bezga survey``: the configurations along a straight line, and their figures."""

from __future__ import annotations

from pathlib import Path

from ..io.config import SEED_GOAL, SEED_POINTS, SEED_START
from ..io.files import make_folder
from ..report.text import vector
from ..robot import Robot
from ..survey import Survey, straight_line, survey

__all__ = ["run_survey"]


def run_survey(
    robot: Robot, start=SEED_START, goal=SEED_GOAL, *, points: int = SEED_POINTS, rpy=(0.0, 0.0, 0.0), out=None
) -> tuple[Survey, list[Path]]:
    """The straight line's survey (section 4.1) and, with ``out``, its figures (like Figures 3 and 4)."""
    line = survey(robot, straight_line(start, goal, points), rpy)
    figures: list[Path] = []
    if out is not None:
        from ..viz import plots

        out = make_folder(out)
        title = f"A{vector(start)} → B{vector(goal)}, {robot.name}"
        figures = [out / "survey-line.png", out / "survey-configurations.png"]
        plots.plot_line_3d(line, figures[0], f"{title}: {line.total} configurations")
        plots.plot_availability(line.available, figures[1], f"Configurations, {title}")
    return line, figures
