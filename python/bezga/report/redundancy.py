"""A seven-joint plan's redundancy profile (joint 7 along the path, docs/redundant-arms.md) as every output
gives it: ``bezga plan``'s printed line and summary.md, and ``bezga batch``'s result columns."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RedundancyProfile", "redundancy_profile"]


@dataclass(frozen=True)
class RedundancyProfile:
    """Joint 7 along a seven-joint plan (rad): its first and last values and its range (None when the
    plan has no finite profile), its largest step between two points and the step limit it is held to."""

    first: float | None
    last: float | None
    low: float | None
    high: float | None
    largest_step: float
    step_limit: float

    def range_text(self) -> str:
        """ "[low, high]" to 4 decimals, or "—" without a profile (summary.md's column)."""
        return "—" if self.low is None else f"[{self.low:.4f}, {self.high:.4f}]"

    def text(self) -> str:
        """The printed line's part: "joint 7 from a to b rad, within [low, high], largest step s rad"."""
        if self.low is None:
            return "no joint-7 profile"
        return (
            f"joint 7 from {self.first:.4f} to {self.last:.4f} rad, within {self.range_text()}, "
            f"largest step {self.largest_step:.4g} rad"
        )


def redundancy_profile(result) -> RedundancyProfile:
    """The profile of a ``bezga.RedundantPlanResult``."""
    q7 = np.asarray(result.redundancy, dtype=float)
    steps = (float(result.largest_redundancy_step), float(result.max_joint_step))
    if not len(q7) or not np.all(np.isfinite(q7)):
        return RedundancyProfile(None, None, None, None, *steps)
    return RedundancyProfile(float(q7[0]), float(q7[-1]), float(q7.min()), float(q7.max()), *steps)
