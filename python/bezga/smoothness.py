"""How smoothly a path's route moves the joints: the largest step of each joint between neighbouring
points on the same configuration, and the steps too large to be motion (jumps)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .result import PlanResult

__all__ = ["JUMP_RAD", "Smoothness", "smoothness"]

JUMP_RAD = 0.5
"""A step of a joint between neighbouring points (same configuration) above this is a jump, not motion."""


@dataclass(frozen=True)
class Smoothness:
    """Joint steps between neighbouring points on the same configuration of a path's route."""

    max_step: np.ndarray  # (6,) rad; NaN when no two neighbouring points share a configuration
    jumps: np.ndarray  # (6,) int: steps above JUMP_RAD
    max_motion: np.ndarray  # (6,) rad: the largest step that is not a jump

    @property
    def paper_test(self) -> float:
        """The seed paper's check: the largest step of θ1..θ3."""
        return _nanmax(self.max_step[:3])

    @property
    def paper_test_motion(self) -> float:
        """The seed paper's check with the jumps left out."""
        return _nanmax(self.max_motion[:3])


def smoothness(result: PlanResult) -> Smoothness:
    """Largest |Δθ_j| and jump counts along ``result``'s route; steps across a switch or a gap are left out."""
    q = np.asarray(result.joint_angles, dtype=np.float64)
    if len(q) < 2:
        return Smoothness(np.full(6, np.nan), np.zeros(6, dtype=int), np.full(6, np.nan))
    steps = np.abs(np.diff(q, axis=0))
    configuration = np.asarray(result.route_configuration)
    same = (configuration[1:] == configuration[:-1]) & (configuration[1:] >= 0)
    steps = np.where(same[:, None] & np.isfinite(steps), steps, -np.inf)
    best = steps.max(axis=0)
    motion = np.where(steps <= JUMP_RAD, steps, -np.inf).max(axis=0)
    return Smoothness(
        np.where(np.isfinite(best), best, np.nan),
        (steps > JUMP_RAD).sum(axis=0),
        np.where(np.isfinite(motion), motion, np.nan),
    )


def _nanmax(values) -> float:
    v = np.asarray(values, dtype=float)
    v = v[~np.isnan(v)]
    return float(v.max()) if v.size else math.nan
