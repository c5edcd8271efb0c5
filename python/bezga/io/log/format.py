"""What a bezga log is made of: its channels and their pinned schemas, the format version, and the
size budget that both the writer and the reader hold a log to."""

from __future__ import annotations

import math
from importlib import resources
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from ...scenario import GAConfig, Scenario

FORMAT = "2"
"""The log format written: format 1 logs said ``status`` for what is now ``run``, and are read as such."""
FRAME = "base"
"""The frame every scene entity of ``/scene`` is drawn in."""
CHANNELS: dict[str, str] = {  # topic -> schema name, in the order written
    "/config": "bezga.Config",
    "/scene": "foxglove.SceneUpdate",
    "/generation": "bezga.Generation",
    "/result": "bezga.Result",
}
TRAJECTORY_CHANNELS: dict[str, str] = {  # topic -> schema name, written after CHANNELS when a log has a trajectory
    "/trajectory": "bezga.Trajectory",
    "/arm/links": "foxglove.SceneUpdate",
    "/arm/transforms": "foxglove.FrameTransforms",
    "/arm/joints": "foxglove.JointStates",
}
TRAJECTORY_ARRAYS = ("t", "q", "qd", "qdd", "tool_speed", "s")
"""The sample arrays of ``/trajectory``, each as ``{"dtype", "shape", "values"}`` (codec.encode_array)."""
ARM_FRAMES = ("link1", "link2", "link3", "link4", "link5", "link6", "tool")
"""Child frames of ``/arm/transforms``, in chain order; the first one's parent is ``base``."""
SEVEN_JOINT_ARM_FRAMES = ARM_FRAMES[:-1] + ("link7", "tool")
"""The same for a seven-joint arm's trajectory (``RedundantRobot.frames``: frame i = link<i>)."""

LOG_BUDGET_BYTES = 256 * 2**20
"""The most a log may hold, file and decompressed records alike: the reader refuses more (a
decompression bomb) and the writer refuses a run whose log would not fit (``max_logged_points``)."""
LOG_BYTES_PER_POINT = 700
"""An upper estimate of a log's bytes per path point (the /result arrays and the /scene line, as JSON)."""
TRAJECTORY_BYTES_PER_SAMPLE = 600
"""An upper estimate of the /trajectory message's bytes per sample (21 floats as JSON text)."""
ARM_BYTES_PER_SAMPLE = 3400
"""An upper estimate of /arm/transforms and /arm/joints per sample (seven transforms, six joints)."""
SEVEN_JOINT_ARM_BYTES_PER_SAMPLE = 3900
"""The same for a seven-joint arm (eight transforms, seven joints)."""
CONFIG_MAX_BYTES = 8 * 2**20
"""The largest /config message read (a robot table, a scenario of at most MAX_OBSTACLES boxes, GA settings)."""
TRAJECTORY_MAX_BYTES = LOG_BUDGET_BYTES // 2
"""The longest /trajectory message read: what the writer allows its samples (TRAJECTORY_BYTES_PER_SAMPLE each)."""


def schema_text(name: str) -> bytes:
    """The pinned JSON schema ``name`` (e.g. ``"foxglove.SceneUpdate"``), as shipped in the package."""
    return (resources.files(__package__) / "schemas" / f"{name}.json").read_bytes()


def max_logged_points() -> int:
    """The most path points a logged run may have: what fits in LOG_BUDGET_BYTES."""
    return (LOG_BUDGET_BYTES - 2**20) // LOG_BYTES_PER_POINT


def check_loggable(points: int, what: str = "scenario.points") -> None:
    """Refuse, before any planning, a run whose log could not be written or read back."""
    if points > max_logged_points():
        raise ValueError(
            f"{what}: {points:,} points would make a log of about {points * LOG_BYTES_PER_POINT / 1e6:,.0f} MB, "
            f"more than the {LOG_BUDGET_BYTES / 2**20:.0f} MiB a bezga log may hold; "
            f"at most {max_logged_points():,} points are logged"
        )


def check_trajectory_loggable(samples: int, duration: float, rate: float) -> None:
    """Refuse a trajectory whose samples alone would take more than half of LOG_BUDGET_BYTES."""
    if samples * TRAJECTORY_BYTES_PER_SAMPLE > LOG_BUDGET_BYTES // 2:
        raise ValueError(
            f"trajectory: {samples:,} samples ({duration:g} s at {rate:g} Hz) would make "
            f"a log of over {samples * TRAJECTORY_BYTES_PER_SAMPLE / 1e6:,.0f} MB, more than the "
            f"{LOG_BUDGET_BYTES / 2**20:.0f} MiB a bezga log may hold; log it at a lower rate"
        )


def arm_stride(samples: int, joints: int = 6) -> int:
    """Every how many trajectory samples the arm channels are logged: 1 unless they would take more
    than half of LOG_BUDGET_BYTES (an arm of ``joints`` joints, 6 or 7)."""
    per_sample = ARM_BYTES_PER_SAMPLE if joints == 6 else SEVEN_JOINT_ARM_BYTES_PER_SAMPLE
    return max(1, math.ceil(samples * per_sample / (LOG_BUDGET_BYTES // 2)))


def result_max_bytes(scenario: Scenario, ga: GAConfig) -> int:
    """The longest /result message a run of these settings writes: LOG_BYTES_PER_POINT per point, two
    fitness values per generation, a clearance per box, and a fixed part."""
    return 2**20 + LOG_BYTES_PER_POINT * scenario.points + 64 * ga.generations + 64 * len(scenario.obstacles)
