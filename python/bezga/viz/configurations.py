"""The arm's configurations along a path and the GA's fitness per generation (Figures 4, 5, 6b-8b, 10, 12, 14)."""

from __future__ import annotations

from itertools import cycle
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..result import PlanResult
from ..robot import CONFIGURATIONS
from . import common
from .common import CONFIGURATION_COLOURS, MISSING_COLOUR, SERIES_COLOURS


def plot_availability(available, out, title: str = "Arm configurations along the path") -> Path:
    """Figures 4, 6b-8b: one row per configuration C1..C4 across the point index, filled where available."""
    fig = Figure(figsize=(11, 4.4), layout="constrained")
    ax = fig.add_subplot()
    _draw_availability(ax, available)
    ax.set_title(title)
    return common.save(fig, out)


def plot_fitness(histories: dict[str, PlanResult], out, title: str = "Fitness per generation") -> Path:
    """Figure 5: best (solid) and mean (dashed) fitness per generation for each run, best generation marked."""
    fig = Figure(figsize=(10, 5.5), layout="constrained")
    ax = fig.add_subplot()
    _draw_fitness(ax, histories)
    ax.set_title(title)
    return common.save(fig, out)


def plot_fitness_and_availability(result: PlanResult, out, title: str = "Fitness and available configurations") -> Path:
    """Figures 10, 12, 14: fitness history (a, left) and availability along the path (b, right)."""
    fig = Figure(figsize=(16, 5), layout="constrained")
    left, right = fig.subplots(1, 2, width_ratios=(1, 1.4))
    _draw_fitness(left, {f"order {result.order}": result})
    left.set_title("(a) fitness per generation")
    _draw_availability(right, result.available)
    right.set_title("(b) arm configurations along the path")
    fig.suptitle(title)
    return common.save(fig, out)


def _draw_availability(ax, available) -> None:
    a = np.asarray(available)
    if a.ndim != 2 or a.shape[1] != 4:
        raise ValueError(f"available must have shape (n, 4), got {a.shape}")
    a = a.astype(bool)
    n = len(a)
    count = lambda k: f"{k} point" + ("" if k == 1 else "s")  # noqa: E731
    rows = [
        (f"C{k + 1} {CONFIGURATIONS[k]}: {count(int(a[:, k].sum()))}", a[:, k], CONFIGURATION_COLOURS[k])
        for k in range(4)
    ]
    missing = ~np.asarray(a.any(axis=1))
    rows.append((f"none: {count(int(missing.sum()))}", missing, MISSING_COLOUR))
    for row, (label, mask, colour) in enumerate(rows):
        spans = [(first - 0.5, length) for first, length in _spans(mask)]
        ax.broken_barh(spans, (len(rows) - 1 - row - 0.38, 0.76), facecolors=colour, label=label)
    ax.set_yticks([len(rows) - 1 - row for row in range(len(rows))], [f"C{k + 1}" for k in range(4)] + ["none"])
    ax.set_ylim(-0.6, len(rows) - 0.4)
    ax.set_xlim(-0.5, max(n, 1) - 0.5)
    ax.set_xlabel(f"point index along the path, 0-based (0 = A, {n - 1} = B)")
    ax.set_ylabel("arm configuration")
    ax.grid(True, axis="x", alpha=0.3)
    ax.legend(
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=8,
        title=f"available: {int(a.sum())} of {4 * n}",
        title_fontsize=8,
    )


def _spans(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs of True in a 1-D mask as (first point, 0-based; length)."""
    edges = np.diff(np.concatenate(([0], np.asarray(mask, np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(int(a), int(b - a)) for a, b in zip(starts, ends)]


def _draw_fitness(ax, histories: dict[str, PlanResult]) -> None:
    for (label, result), colour in zip(histories.items(), cycle(SERIES_COLOURS)):
        best = np.asarray(result.fitness_history, float)
        mean = np.asarray(result.mean_fitness_history, float)
        state = ", interrupted" if result.interrupted else ""
        ax.plot(
            np.arange(1, len(best) + 1),
            best,
            "-",
            color=colour,
            lw=2,
            label=f"{label}: best {result.best_fitness:g} at generation {result.best_generation}{state}",
        )
        ax.plot(np.arange(1, len(mean) + 1), mean, "--", color=colour, lw=1.2)
        if result.best_generation >= 1:
            ax.plot(result.best_generation, result.best_fitness, "o", ms=9, mfc="none", mec=colour, mew=2)
    key = [
        Line2D([], [], color="black", lw=2, label="best of the population (solid)"),
        Line2D([], [], color="black", lw=1.2, ls="--", label="population mean (dashed)"),
        Line2D([], [], color="black", marker="o", mfc="none", ls="", label="first generation at the final best"),
    ]
    handles, labels = ax.get_legend_handles_labels()
    ax.legend(handles + key, labels + [k.get_label() for k in key], loc="lower right", fontsize=8)
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness: Σ SAC_i / route points (eq. 7)")
    ax.grid(True, alpha=0.3)
