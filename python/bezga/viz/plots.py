"""The seed paper's figures 3-17 as PNG files, from a survey, plan results, or a log alone.

Each function draws one figure, writes it to ``out`` and returns the path. Figures are built on
``matplotlib.figure.Figure`` and rendered by the Agg canvas without pyplot: nothing needs a display,
the caller's backend (a notebook's, say) is left alone, and no figure stays open afterwards.

The figures live by family: ``paths`` (3D), ``configurations`` (availability and fitness),
``joints`` (joint angles), ``log_figures`` (``bezga plot``); ``common`` holds what they share.
This module gathers their public names.
"""

from __future__ import annotations

from ..obstacle_distance import distance_to_box
from .common import (
    AVAILABLE_COLOUR,
    BOX_COLOUR,
    CONFIGURATION_COLOURS,
    DPI,
    MISSING_COLOUR,
    OBJECTIVE_MARKERS,
    OBJECTIVE_STYLES,
    SERIES_COLOURS,
    status_note,
)
from .configurations import plot_availability, plot_fitness, plot_fitness_and_availability
from .joints import plot_branch_joint_angles, plot_joint_angles
from .log_figures import plot_log
from .paths import control_point_labels, plot_avoidance, plot_line_3d, plot_path_3d, plot_path_pairs

__all__ = [
    "AVAILABLE_COLOUR",
    "BOX_COLOUR",
    "CONFIGURATION_COLOURS",
    "DPI",
    "MISSING_COLOUR",
    "OBJECTIVE_MARKERS",
    "OBJECTIVE_STYLES",
    "SERIES_COLOURS",
    "control_point_labels",
    "distance_to_box",
    "plot_availability",
    "plot_avoidance",
    "plot_branch_joint_angles",
    "plot_fitness",
    "plot_fitness_and_availability",
    "plot_joint_angles",
    "plot_line_3d",
    "plot_log",
    "plot_path_3d",
    "plot_path_pairs",
    "status_note",
]
