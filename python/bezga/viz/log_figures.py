"""Every figure a single log supports, drawn from the log alone (``bezga plot LOG.mcap --out DIR``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..io.log import read_log_bundle
from ..survey import Survey
from . import common
from .common import is_drawn, status_title, wrap
from .configurations import plot_availability, plot_fitness_and_availability
from .joints import plot_joint_angles
from .paths import plot_line_3d, plot_path_3d
from .scene3d import control_polygon, draw_clearance, draw_no_path, frame_3d, obstacle_extent


def plot_log(log_path, out_dir) -> list[Path]:
    """Every figure a single log supports, drawn from the log alone (``bezga plot LOG.mcap --out DIR``).

    Every title carries the result's status; for an infeasible result the line and availability
    figures are titled as what they show, the straight line, and the others draw no path.
    """
    bundle = read_log_bundle(log_path)
    result, scenario = bundle.result, bundle.scenario
    out_dir = Path(out_dir)
    stem = Path(log_path).name.removesuffix(".mcap")
    source = f"log {Path(log_path).name}"  # the run is said once, from the result, not again from the file name
    run = f"order {result.order}" + (" (interrupted)" if result.interrupted else "") + status_title(result)
    what = "end-effector path" if is_drawn(result) else "the straight line A → B (no path is the answer)"
    survey = Survey(points=result.path, available8=result.available8, available=result.available)
    written = [plot_line_3d(survey, out_dir / f"{stem}-line.png", wrap(f"{what}, {run} ({source})", 120))]
    if result.generations_run > 0:
        written.append(
            plot_fitness_and_availability(
                result,
                out_dir / f"{stem}-fitness-availability.png",
                wrap(f"fitness and available configurations, {run} ({source})", 120),
            )
        )
    else:
        along = "the path" if is_drawn(result) else "the straight line"
        written.append(
            plot_availability(
                result.available,
                out_dir / f"{stem}-availability.png",
                wrap(f"arm configurations along {along}, {run} ({source})", 120),
            )
        )
    written.append(
        plot_path_3d(
            {f"order {result.order}": result},
            out_dir / f"{stem}-path.png",
            scenario.obstacles,
            scenario.safe_distance,
            f"path, control polygon and control points ({source})",
        )
    )
    if scenario.obstacles:
        fig = Figure(figsize=(9.5, 8), layout="constrained")
        ax = fig.add_subplot(projection="3d")
        extent = obstacle_extent(scenario.obstacles, scenario.safe_distance)
        if is_drawn(result):
            draw_clearance(ax, result, scenario.obstacles, scenario.safe_distance)
            extent += [np.asarray(result.path, float), control_polygon(result)]
        else:
            draw_no_path(ax, result, scenario.obstacles, scenario.safe_distance)
        frame_3d(ax, *extent)
        ax.legend(loc="upper left", fontsize=8)
        ax.set_title(wrap(f"the path near the obstacles, {run} ({source})", 90))
        written.append(common.save(fig, out_dir / f"{stem}-obstacles.png"))
    written.append(
        plot_joint_angles(
            {f"order {result.order}": result},
            out_dir / f"{stem}-joints.png",
            wrap(f"joint angles, {run} ({source})", 120),
        )
    )
    return written
