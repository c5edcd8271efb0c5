"""Seven-joint arms (KUKA LBR iiwa, Franka Panda): FK and the IK at a chosen redundancy value.

The C++ class is ``RedundantArm`` (cpp/include/bezga/kinematics/redundant_arm.hpp, which states the
arm angle's reference plane and sign); docs/redundant-arms.md. ``RedundantRobot.plan`` plans one of the
joint kind (the Panda) with joint 7 as the path's redundancy parameter (redundant_plan.py); ``Planner``
and ``roadmap`` take six-joint robots and refuse one in words.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core
from ._arrays import as_float_array, as_real, as_vector, show
from .io.files import InputFileError, open_input
from .robot import _check_name, _log_urdf_lines, _rigid

JOINTS = 7

SEVEN_JOINT_PLANNING = (
    "a seven-joint arm is planned with RedundantRobot.plan(scenario, ga, order) (joint 7 as the path's "
    "redundancy parameter; its six-joint sub-arm is RedundantRobot.sub_arm())"
)


@dataclass(frozen=True)
class RedundantIKSolutions:
    """Everything the closed form says about a batch of poses (leading axis N, or none)."""

    q: np.ndarray  # (…, 8, 7) radians; NaN where a branch is out of reach
    valid: np.ndarray  # (…, 8) reachable and within limits
    reachable: np.ndarray  # (…, 8)
    singular: np.ndarray  # (…, 8) uint8 flags: WRIST_SINGULAR | SHOULDER_SINGULAR | ELBOW_SINGULAR
    branch: np.ndarray  # (…, 8) uint8: the branch index (4*shoulder + 2*elbow + wrist) of each row


class RedundantRobot:
    """A seven-revolute arm, standard (Spong) D-H with seven rows: A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i),
    θ_i = s_i q_i + offset_i. The redundancy is a parameter of the IK (``redundancy_kind``): the arm angle
    of an S-R-S arm (iiwa; radians, the elbow's turn about the shoulder-wrist line from the reference plane
    of joint 3 at 0), or one joint held at a value (``"joint"``: the Panda's joint 7). Field names as
    ``bezga.Robot``'s. pose = base · mount · A_1…A_7 · flange · tool.
    """

    __slots__ = ("_core",)

    def __init__(self, core: _core.RedundantArm):
        self._core = core

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_dh(cls, alpha, a, d, lower, upper, offsets=None, signs=None, name: str = "custom") -> RedundantRobot:
        """A seven-joint arm from seven-entry sequences; ValueError naming the parameter, or saying
        why the table is in no redundancy kind bezga solves."""
        fields = {"alpha": alpha, "a": a, "d": d, "lower": lower, "upper": upper}
        values = {key: list(as_vector(value, f"robot.{key}", JOINTS)) for key, value in fields.items()}
        offset = list(as_vector([0.0] * JOINTS if offsets is None else offsets, "robot.offset", JOINTS))
        sign = list(as_vector([1.0] * JOINTS if signs is None else signs, "robot.signs", JOINTS))
        _check_name(name, "robot.name")
        return cls(
            _core.RedundantArm(
                values["alpha"], values["a"], values["d"], values["lower"], values["upper"], offset, name, sign
            )
        )

    @classmethod
    def preset(cls, name: str) -> RedundantRobot:
        """``"iiwa14"`` (LBR iiwa 14 R820) or ``"iiwa7"`` (LBR iiwa 7 R800); sources in docs/robots.md."""
        _check_name(name, "preset name")
        return cls(_core.RedundantArm.preset(name))

    @staticmethod
    def preset_names() -> list[str]:
        return list(_core.RedundantArm.preset_names())

    @classmethod
    def from_urdf(cls, path, base_link: str | None = None, tip_link: str | None = None, tool=None) -> RedundantRobot:
        """A seven-revolute chain of a URDF file: ``base_link`` → ``tip_link`` (picked when there is one
        seven-joint chain; the frame link at its end when several links hang off joint 7), its limits and
        velocities. ``tool``: an optional 4x4 transform from the tip link. FileNotFoundError without a
        file; ValueError saying what the chain is otherwise (six joints: read it with ``bezga.Robot``)."""
        if not isinstance(path, (str, os.PathLike)):
            raise TypeError(f"path must be a str or os.PathLike, got {type(path).__name__}")
        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"no such URDF file: {path}")
        try:
            open_input(path, what="URDF file").close()
        except InputFileError as exc:
            raise ValueError(str(exc)) from None
        for value, what in ((base_link, "base_link"), (tip_link, "tip_link")):
            if value is not None:
                _check_name(value, what)
        try:
            robot = cls(_core.RedundantArm.from_urdf(str(path), base_link or "", tip_link or ""))
        finally:
            _log_urdf_lines()
        return robot if tool is None else robot.with_tool(tool)

    @classmethod
    def from_urdf_string(
        cls, text: str, base_link: str | None = None, tip_link: str | None = None, tool=None, base_dir=None
    ) -> RedundantRobot:
        """The same from a URDF's text (a ``robot_description``); messages name it "URDF string"."""
        if not isinstance(text, str):
            raise TypeError(f"text must be a str (the URDF's XML), got {type(text).__name__}")
        if "\0" in text:
            raise ValueError("URDF string: contains a NUL character")
        for value, what in ((base_link, "base_link"), (tip_link, "tip_link")):
            if value is not None:
                _check_name(value, what)
        folder = "" if base_dir is None else os.fspath(base_dir)
        try:
            robot = cls(_core.RedundantArm.from_urdf_string(text, folder, base_link or "", tip_link or ""))
        finally:
            _log_urdf_lines()
        return robot if tool is None else robot.with_tool(tool)

    # -- parameters -----------------------------------------------------------------------
    name = property(lambda self: self._core.name)
    ik_method = property(
        lambda self: self._core.ik_method,
        doc='"closed form: arm angle (S-R-S)" or "closed form: joint 7 held" (docs/redundant-arms.md).',
    )
    redundancy_kind = property(
        lambda self: self._core.redundancy_kind,
        doc='"arm_angle" (S-R-S arms: radians about the shoulder-wrist line) or "joint" (joint 7 held).',
    )
    alpha = property(lambda self: list(self._core.alpha))
    a = property(lambda self: list(self._core.a))
    d = property(lambda self: list(self._core.d))
    offset = property(lambda self: list(self._core.offset))
    lower = property(lambda self: list(self._core.lower))
    upper = property(lambda self: list(self._core.upper))
    signs = property(lambda self: list(self._core.signs), doc="Joint signs (±1): θ_i = s_i q_i + offset_i.")
    base = property(lambda self: np.asarray(self._core.base), doc="World pose of the robot's base (4, 4).")
    tool = property(lambda self: np.asarray(self._core.tool), doc="Tool (TCP) pose on the flange (4, 4).")
    mount = property(lambda self: np.asarray(self._core.mount))
    flange = property(lambda self: np.asarray(self._core.flange))

    @property
    def joint_limits(self) -> np.ndarray:
        """(7, 2): each joint's (lower, upper), radians."""
        return np.column_stack([self.lower, self.upper])

    @property
    def max_velocity(self) -> np.ndarray:
        """Maximum joint speeds (7,), rad/s."""
        return np.asarray(self._core.max_velocity, dtype=float)

    @property
    def max_acceleration(self) -> np.ndarray:
        """Maximum joint accelerations (7,), rad/s²."""
        return np.asarray(self._core.max_acceleration, dtype=float)

    def with_base(self, T) -> RedundantRobot:
        return RedundantRobot(self._core.with_base(_rigid(T, "robot.base")))

    def with_tool(self, T) -> RedundantRobot:
        return RedundantRobot(self._core.with_tool(_rigid(T, "robot.tool")))

    def with_joint_speed_limits(self, velocity, acceleration) -> RedundantRobot:
        return RedundantRobot(
            self._core.with_joint_speed_limits(
                list(as_vector(velocity, "robot.max_velocity", JOINTS)),
                list(as_vector(acceleration, "robot.max_acceleration", JOINTS)),
            )
        )

    # -- equality, pickling ----------------------------------------------------------------
    def _table(self) -> dict:
        return {
            "name": self.name,
            "alpha": self.alpha,
            "a": self.a,
            "d": self.d,
            "offset": self.offset,
            "lower": self.lower,
            "upper": self.upper,
            "signs": self.signs,
            "max_velocity": self.max_velocity.tolist(),
            "max_acceleration": self.max_acceleration.tolist(),
            "frames": {
                key: np.asarray(getattr(self._core, key)).tolist() for key in ("base", "tool", "mount", "flange")
            },
        }

    def __reduce__(self):
        return (_redundant_from_table, (self._table(),))

    def __eq__(self, other) -> bool:
        return isinstance(other, RedundantRobot) and self._table() == other._table()

    def __hash__(self) -> int:
        return hash(repr(self._table()))

    def __repr__(self) -> str:
        return f"RedundantRobot(name={self.name!r}, redundancy_kind={self.redundancy_kind!r})"

    # -- kinematics -----------------------------------------------------------------------
    def fk(self, q) -> np.ndarray:
        """Tool pose(s): q (7,) gives (4, 4); (N, 7) gives (N, 4, 4)."""
        array, batched = as_float_array(q, "q", (JOINTS,))
        poses = self._core.fk(array)
        return poses if batched else poses[0]

    def frames(self, q) -> np.ndarray:
        """The eight frames base, 1..7: (8, 4, 4) for q (7,), (N, 8, 4, 4) for (N, 7)."""
        array, batched = as_float_array(q, "q", (JOINTS,))
        frames = self._core.fk(array, all_frames=True)
        return frames if batched else frames[0]

    def redundancy(self, q):
        """The redundancy value of q: its arm angle (rad, in (-π, π]) or its held joint's angle. (7,) gives a
        float, (N, 7) gives (N,)."""
        array, batched = as_float_array(q, "q", (JOINTS,))
        out = self._core.redundancy_of(array)
        return out if batched else float(out[0])

    def ik_details(self, T, *, redundancy=None, reference=None) -> RedundantIKSolutions:
        """Every branch (at most 8) of pose(s) T at one redundancy value: give exactly one of
        ``redundancy`` (a number, or (N,) for N poses) or ``reference`` (7,) or (N, 7), whose redundancy
        value is used and whose nearest branch comes first (the rows sorted nearest it, ``branch`` says
        which each is). Without a reference every angle is wrapped into (-π, π] (or its 2π equivalent
        within the limits) and free angles at singular poses are 0; with one, each joint is the 2π
        alternative within limits nearest it and free angles come from it. N poses are one C++ call, on
        the SIMD kernels from 16 poses on (docs/redundant-arms.md, "Many poses at once")."""
        if (redundancy is None) == (reference is None):
            given = "both" if redundancy is not None else "neither"
            raise ValueError(f"give exactly one of redundancy= or reference=, got {given}")
        poses, batched = as_float_array(T, "T", (4, 4), check_finite=False)  # checked by the core
        n = poses.shape[0]
        values = refs = None
        if redundancy is not None:
            if np.ndim(redundancy) == 0:
                value = as_real(redundancy, "redundancy")
                if not np.isfinite(value):
                    raise ValueError(f"redundancy must be finite, got {show(redundancy)}")
                values = np.full(n, value)
            else:
                values, _ = as_float_array(redundancy, "redundancy", (), allow_batch=True)
                values = values.reshape(-1)
                if values.shape != (n,):
                    raise ValueError(f"redundancy must be a number or have shape ({n},), got {np.shape(redundancy)}")
        else:
            refs, ref_batched = as_float_array(reference, "reference", (JOINTS,))
            if not ref_batched:
                refs = np.repeat(refs, n, axis=0)
            elif refs.shape[0] != n:
                raise ValueError(f"reference must have shape (7,) or ({n}, 7), got {np.shape(reference)}")
        q, valid, reachable, singular, branch = self._core.ik(poses, values, refs)
        if not batched:
            q, valid, reachable, singular, branch = q[0], valid[0], reachable[0], singular[0], branch[0]
        return RedundantIKSolutions(q, valid, reachable, singular, branch)

    def ik(self, T, *, redundancy=None, reference=None) -> tuple[np.ndarray, np.ndarray]:
        """``q, valid``: (8, 7) and (8,) for a (4, 4) pose; (N, 8, 7) and (N, 8) for (N, 4, 4). Give
        ``redundancy=value`` or ``reference=q`` (``ik_details``)."""
        s = self.ik_details(T, redundancy=redundancy, reference=reference)
        return s.q, s.valid

    def within_limits(self, q) -> bool:
        return bool(self._core.within_limits(as_vector(q, "q", JOINTS)))

    # -- planning -------------------------------------------------------------------------
    def sub_arm(self):
        """The six-joint ``bezga.Robot`` of joints 1-6 with joint 7 held at 0 (link 7 and the flange its
        flange, this arm's base and tool): ``ik_method`` "closed form: joint 7 held (sub-arm of a
        seven-joint arm)". ValueError for the arm angle kind (no such solver yet) or a tool off joint 7's
        axis."""
        from .robot import Robot

        return Robot(self._core.sub_arm())

    @property
    def sub_arm_turn(self) -> float:
        """±1: ``fk(q1..q6, q7 = v) == sub_arm().fk(q1..q6) @ Rz(sub_arm_turn * v)``."""
        return float(self._core.sub_arm_turn())

    def plan(self, scenario, ga=None, order: int = 3, segments="auto", *, progress=None):
        """Plan the scenario with joint 7 as the path's redundancy parameter (bezga.RedundantPlanResult):
        the sub-arm's plan with the rotation about the tool axis free over joint 7's limits. The scenario
        must leave ``free_axis_rotation`` None (joint 7 is that freedom). docs/redundant-arms.md."""
        from .redundant_plan import plan_redundant

        return plan_redundant(self, scenario, ga, order, segments, progress=progress)


def _redundant_from_table(table: dict) -> RedundantRobot:
    robot = RedundantRobot.from_dh(
        table["alpha"],
        table["a"],
        table["d"],
        table["lower"],
        table["upper"],
        table["offset"],
        table["signs"],
        table["name"],
    )
    frames = table["frames"]
    core = robot._core.with_mount_and_flange(np.asarray(frames["mount"]), np.asarray(frames["flange"]))
    core = core.with_base(np.asarray(frames["base"])).with_tool(np.asarray(frames["tool"]))
    core = core.with_joint_speed_limits(table["max_velocity"], table["max_acceleration"])
    return RedundantRobot(core)


def not_a_six_joint_robot(robot) -> TypeError:
    """The error for a planner entry given something other than a bezga.Robot, in words for a seven-joint arm."""
    if isinstance(robot, RedundantRobot):
        return TypeError(
            f"robot must be a bezga.Robot (six joints), got a seven-joint RedundantRobot: {SEVEN_JOINT_PLANNING}"
        )
    return TypeError(f"robot must be a bezga.Robot, got {type(robot).__name__}")
