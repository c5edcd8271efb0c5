"""The robot model: a 6-joint D-H chain with joint limits, closed-form FK and IK."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core
from ._arrays import as_bool_array, as_float_array, as_vector, show
from ._files import TomlFileError, read_toml
from .scenario import as_boxes

BRANCHES: tuple[str, ...] = tuple(_core.BRANCHES)
"""The eight IK branches, in the order of every ``(…, 8)`` axis: index = 4*shoulder + 2*elbow + wrist."""

CONFIGURATIONS: tuple[str, ...] = tuple(_core.CONFIGURATIONS)
"""The paper's four arm configurations C1..C4: branches (0, 1), (2, 3), (4, 5), (6, 7)."""

WRIST_SINGULAR = _core.WRIST_SINGULAR
SHOULDER_SINGULAR = _core.SHOULDER_SINGULAR
ELBOW_SINGULAR = _core.ELBOW_SINGULAR

_ROBOT_KEYS = {"name", "unit", "dh", "limits", "link_radii"}
_DH_KEYS = {"alpha", "a", "d", "offset"}
_LIMIT_KEYS = {"lower", "upper"}


@dataclass(frozen=True)
class IKSolutions:
    """Everything the closed form says about a batch of poses (leading axis N, or none)."""

    q: np.ndarray  # (…, 8, 6) radians; NaN where a branch is out of reach
    valid: np.ndarray  # (…, 8) reachable and within limits
    reachable: np.ndarray  # (…, 8)
    singular: np.ndarray  # (…, 8) uint8 flags: WRIST_SINGULAR | SHOULDER_SINGULAR | ELBOW_SINGULAR


class Robot:
    """A 6-DOF arm with a spherical wrist, standard (Spong) D-H: A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i).

    θ_i = q_i + offset_i. Metres and radians. Limits are inclusive.
    """

    __slots__ = ("_core",)

    def __init__(self, core: _core.Robot):
        self._core = core

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_dh(cls, alpha, a, d, lower, upper, offsets=None, name: str = "custom", link_radii=None) -> Robot:
        """A robot from six-entry sequences; raises ValueError naming the offending parameter.

        ``link_radii`` (m, six values >= 0) size the link capsules of whole-arm clearance checks;
        None = all 0 (the links as lines).
        """
        fields = {"alpha": alpha, "a": a, "d": d, "lower": lower, "upper": upper,
                  "offset": [0.0] * 6 if offsets is None else offsets}
        values = {key: as_vector(value, f"robot.{key}", 6) for key, value in fields.items()}
        _check_name(name, "robot.name")
        robot = cls(_core.Robot(values["alpha"], values["a"], values["d"], values["lower"], values["upper"],
                                values["offset"], name))
        return robot if link_radii is None else robot.with_link_radii(link_radii)

    @classmethod
    def preset(cls, name: str) -> Robot:
        """``"paper"`` (the seed's Table 2, limits [-π, π]) or ``"paper-limited"`` (PAPER-NOTES note 4)."""
        _check_name(name, "preset name")
        return cls(_core.Robot.preset(name))

    @staticmethod
    def preset_names() -> list[str]:
        return list(_core.Robot.preset_names())

    @classmethod
    def from_dict(cls, table: dict, where: str = "robot") -> Robot:
        """A robot from a TOML-style table (see examples/robots/paper-limited.toml)."""
        errors = robot_table_errors(table, where)
        if errors:
            raise ValueError("; ".join(errors))
        scale = math.pi / 180.0 if table.get("unit", "rad") == "deg" else 1.0
        dh, limits = table["dh"], table["limits"]
        try:
            return cls.from_dh(dh["alpha"] if scale == 1.0 else [x * scale for x in dh["alpha"]], dh["a"], dh["d"],
                               [x * scale for x in limits["lower"]], [x * scale for x in limits["upper"]],
                               None if "offset" not in dh else [x * scale for x in dh["offset"]],
                               name=table.get("name", "custom"), link_radii=table.get("link_radii"))
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None

    @classmethod
    def from_toml(cls, path) -> Robot:
        """A robot from a TOML file; FileNotFoundError if there is none, ValueError naming the file otherwise."""
        if not isinstance(path, (str, os.PathLike)):
            raise TypeError(f"path must be a str or os.PathLike, got {type(path).__name__}")
        path = Path(path)
        try:
            table = read_toml(path)
        except TomlFileError as exc:
            raise ValueError(f"{path}: {exc}") from None
        except ValueError as exc:  # open(): "embedded null byte"
            raise ValueError(f"path {str(path)!r} is not a file name: {exc}") from None
        return cls.from_dict(table, where=str(path))

    def to_dict(self) -> dict:
        """The TOML table that rebuilds this robot (radians)."""
        return {"name": self.name, "unit": "rad",
                "dh": {"alpha": self.alpha, "a": self.a, "d": self.d, "offset": self.offset},
                "limits": {"lower": self.lower, "upper": self.upper}, "link_radii": self.link_radii}

    def __reduce__(self):
        return (_robot_from_dict, (self.to_dict(),))

    def __eq__(self, other) -> bool:
        return isinstance(other, Robot) and self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(repr(self.to_dict()))

    def __repr__(self) -> str:
        return f"Robot(name={self.name!r})"

    # -- parameters -----------------------------------------------------------------------
    name = property(lambda self: self._core.name)
    alpha = property(lambda self: list(self._core.alpha))
    a = property(lambda self: list(self._core.a))
    d = property(lambda self: list(self._core.d))
    offset = property(lambda self: list(self._core.offset))
    lower = property(lambda self: list(self._core.lower))
    upper = property(lambda self: list(self._core.upper))

    @property
    def link_radii(self) -> list[float]:
        """Radii (m) of the six link capsules used by whole-arm clearance (0 = a line)."""
        return list(self._core.link_radii)

    def with_link_radii(self, radii) -> Robot:
        """A copy with these link radii (six finite values >= 0, metres)."""
        return Robot(self._core.with_link_radii(list(as_vector(radii, "robot.link_radii", 6))))

    def arm_clearance(self, q, obstacles=()):
        """Whole-arm clearance (m): the link capsules against the boxes, min over links and boxes.

        q (6,) gives a float, (N, 6) gives (N,). Negative = a link penetrates a box; inf without
        boxes. Closed form (exact to rounding; the tests check it against FCL).
        """
        array, batched = as_float_array(q, "q", (6,))
        boxes = [_core.Box(b.min, b.max) for b in as_boxes(obstacles)]
        out = _core.arm_clearance(self._core, array, boxes)
        return out if batched else float(out[0])

    # -- kinematics -----------------------------------------------------------------------
    def fk(self, q) -> np.ndarray:
        """Tool pose(s): q of shape (6,) gives (4, 4); (N, 6) gives (N, 4, 4)."""
        array, batched = as_float_array(q, "q", (6,))
        poses = self._core.fk(array)
        return poses if batched else poses[0]

    def ik_details(self, T, reference=None) -> IKSolutions:
        """All eight branches of pose(s) T, with reachability and singularity flags.

        With ``reference`` (6,), each joint is the 2π alternative within limits nearest it and
        free angles at singular poses are taken from it; without, free angles are 0 and every
        angle is wrapped into (-π, π].
        """
        poses, batched = as_float_array(T, "T", (4, 4))
        ref = None if reference is None else as_float_array(reference, "reference", (6,), allow_batch=False)[0][0]
        q, valid, reachable, singular = self._core.ik(poses, ref)
        if not batched:
            q, valid, reachable, singular = q[0], valid[0], reachable[0], singular[0]
        return IKSolutions(q, valid, reachable, singular)

    def ik(self, T, reference=None) -> tuple[np.ndarray, np.ndarray]:
        """``q, valid``: (8, 6) and (8,) for a (4, 4) pose; (N, 8, 6) and (N, 8) for (N, 4, 4)."""
        s = self.ik_details(T, reference)
        return s.q, s.valid

    @staticmethod
    def arm_configurations(valid) -> np.ndarray:
        """Fold eight-branch validity (…, 8) into the paper's four configurations (…, 4)."""
        v = as_bool_array(valid, "valid")
        if v.ndim == 0 or v.shape[-1] != 8:
            raise ValueError(f"valid must have a last axis of 8 branches, got shape {v.shape}")
        return v.reshape(*v.shape[:-1], 4, 2).any(axis=-1)

    def validity(self, points, rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Eight-branch validity (N, 8) of tool positions (N, 3) at one orientation: the batch kernel."""
        array, _ = as_float_array(points, "points", (3,))
        return self._core.validity(rotation_from_rpy(rpy), array)

    def within_limits(self, q) -> bool:
        return bool(self._core.within_limits(as_vector(q, "q", 6)))

    def nearest_alternative(self, q, reference) -> np.ndarray:
        """q with each joint moved by 2πk to the alternative within limits nearest ``reference``."""
        return np.asarray(self._core.nearest_alternative(as_vector(q, "q", 6), as_vector(reference, "reference", 6)))

    def frames(self, q) -> np.ndarray:
        """The seven frames base, 1..6 of one configuration, (7, 4, 4)."""
        return np.asarray(self._core.frames(as_vector(q, "q", 6)))

    def reach_excess(self, position, rpy=(0.0, 0.0, 0.0)) -> float:
        """How far (m) the wrist centre of this tool position lies outside the arm's reach (0 inside)."""
        return float(self._core.reach_excess(rotation_from_rpy(rpy), as_vector(position, "position", 3)))


def rotation_from_rpy(rpy) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) for rpy = (roll, pitch, yaw), the seed's equation (3)."""
    roll, pitch, yaw = as_vector(rpy, "rpy", 3)
    return np.asarray(_core.rpy_to_rotation(roll, pitch, yaw))


def robot_table_errors(table, where: str = "robot") -> list[str]:
    """Every problem with a robot table, each naming its key path."""
    if not isinstance(table, dict):
        return [f"{where} must be a table, got {type(table).__name__}"]
    errors = [f"{where}.{key}: unknown key (known: {', '.join(sorted(_ROBOT_KEYS))})"
              for key in table if key not in _ROBOT_KEYS]
    unit = table.get("unit", "rad")
    if not isinstance(unit, str) or unit not in ("rad", "deg"):
        errors.append(f"{where}.unit: must be 'rad' or 'deg', got {show(unit)}")
    if "name" in table and not isinstance(table["name"], str):
        errors.append(f"{where}.name: must be a string, got {show(table['name'])}")
    if "link_radii" in table:
        radii = table["link_radii"]
        if (not isinstance(radii, list) or len(radii) != 6 or not all(map(_finite_number, radii))
                or any(r < 0 for r in radii)):
            errors.append(f"{where}.link_radii: must be six finite numbers >= 0 (metres), got {show(radii)}")
    for section, keys, required in (("dh", _DH_KEYS, {"alpha", "a", "d"}), ("limits", _LIMIT_KEYS, _LIMIT_KEYS)):
        sub = table.get(section)
        if not isinstance(sub, dict):
            errors.append(f"{where}.{section}: missing table with {', '.join(sorted(required))}")
            continue
        errors += [f"{where}.{section}.{key}: unknown key (known: {', '.join(sorted(keys))})" for key in sub if key not in keys]
        for key in sorted(keys):
            if key not in sub:
                if key in required:
                    errors.append(f"{where}.{section}.{key}: missing (six numbers)")
                continue
            value = sub[key]
            if not isinstance(value, list) or len(value) != 6 or not all(map(_finite_number, value)):
                errors.append(f"{where}.{section}.{key}: must be six finite numbers, got {show(value)}")
    return errors


def _finite_number(x) -> bool:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return False
    try:
        return math.isfinite(x)
    except OverflowError:  # an int beyond the float range
        return False


def _check_name(name, what: str) -> None:
    """A name must be a str the core can take: pybind11 passes it as UTF-8, which a lone surrogate is not."""
    if not isinstance(name, str):
        raise TypeError(f"{what} must be a string, got {type(name).__name__}")
    try:
        name.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise ValueError(f"{what} must be valid Unicode text, got {show(name)} ({exc.reason} at {exc.start})") from None


def _robot_from_dict(table: dict) -> Robot:
    return Robot.from_dict(table)
