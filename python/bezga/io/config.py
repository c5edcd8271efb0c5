"""Run files: one TOML file describes a planning run (robot, scenario, GA settings, orders, output).

    orders = [2, 3, 4]             # Bézier orders to plan, each in [2, 10]
    segments = "auto"              # "auto" (default) or 1..256: a C2 chain of that many segments
                                   # (the executable objective; see bezga.Planner.plan)
    output = "results/run"         # folder for logs, figures and summary.md (relative to this file's folder)

    [robot]                        # either a preset ...
    preset = "paper-limited"       # "paper" (the seed's Table 2, the default), "paper-limited", or an
                                   # industrial arm (bezga.Robot.preset_names(), e.g. "kuka-kr6-r700-sixx")
    # ... or a file in the format of examples/robots/paper-limited.toml (relative to this file):
    # file = "robots/paper-limited.toml"
    # ... or the full table: name, unit ("rad" | "deg"), [robot.dh] alpha/a/d/offset, [robot.limits] lower/upper
    # ... or the OPW form: [robot.opw] a1, a2, b, c1, c2, c3, c4, offsets, sign_corrections and [robot.limits]
    # ... or a URDF file (relative to this file): urdf = "robots/kuka-kr6-r700-sixx.urdf", base_link, tip_link
    # with any of them: base / tool = {xyz = [...], rpy = [...]}, max_velocity, max_acceleration, link_radii
    # A seven-joint arm: preset = "iiwa14" | "iiwa7" (bezga.RedundantRobot.preset_names()), or a URDF
    # whose chain has seven joints (urdf = "robots/non-spherical/panda.urdf", base_link, tip_link);
    # planned with joint 7 as the path's redundancy parameter (RedundantRobot.plan, docs/redundant-arms.md).

    [scenario]                     # defaults: the seed's section 4.1
    start = [-0.1, 0.2, 0.7]
    goal = [0.3, -0.1, 0.4]
    rpy = [0.0, 0.0, 0.0]          # (roll, pitch, yaw), radians: R = Rz(yaw) Ry(pitch) Rx(roll)
    points = 1000
    arc_length = false
    safe_distance = 0.05
    reduction = -1.0
    min_wrist_margin = 0.0005      # |sin θ5| an executable result keeps at least (docs/executable.md)
    free_axis_rotation = [-3.14159, 3.14159]  # radians: the tool may turn about its own z axis within
                                   # [lo, hi] (left out: fixed, the rotation rpy gives)
    tilt_tolerance = 0.0           # radians: the tool's z axis may tilt this far from its nominal direction
    [[scenario.obstacles]]
    min = [0.2, 0.3, 0.3]
    max = [0.4, 0.5, 0.6]

    [ga]                           # every bezga.GAConfig field; defaults: the seed's Table 3
    population = 100
    generations = 200
    ...

Every problem in a file is reported at once, one line each, with its key path::

    run.toml: ga.population: must be at least 2, got 1
    run.toml: scenario.colour: unknown key (known: arc_length, goal, ...)

Every path a run file gives (``robot.file``, ``robot.urdf``, ``robot.opw``, ``output``) is relative to the
folder of the run file, whatever the working directory; an absolute path is taken as it is.

The rules themselves are the dataclasses' own (bezga.Scenario, GAConfig, Box, Robot): this module
only walks the file, feeds each value to them and prefixes their messages with the key path.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from ..redundant_robot import RedundantRobot
from ..robot import Robot, robot_table_errors
from ..scenario import Box, GAConfig, Scenario, check_obstacle_count
from .files import InputFileError, TomlFileError, check_utf8_name, printable, read_toml

__all__ = ["ConfigError", "RunConfig", "SEED_GOAL", "SEED_POINTS", "SEED_START", "load_config", "parse_config"]

SEED_START = (-0.1, 0.2, 0.7)
"""The seed's point A (section 4.1), metres."""
SEED_GOAL = (0.3, -0.1, 0.4)
"""The seed's point B (section 4.1), metres."""
SEED_POINTS = 1000
"""Points on each of the seed paper's paths."""

DEFAULT_ORDERS = (2, 3, 4)
DEFAULT_OUTPUT = "results/run"
DEFAULT_PRESET = "paper"
MIN_ORDER, MAX_ORDER = 2, 10  # order 1 (the straight line) has no control point to choose; the core stops at 10

PATH_RULE = "(a run file's paths are relative to the run file's folder)"

_TOP_KEYS = ("robot", "scenario", "ga", "orders", "segments", "output")
_SCENARIO_KEYS = tuple(f.name for f in dataclasses.fields(Scenario))
_GA_KEYS = tuple(f.name for f in dataclasses.fields(GAConfig))
_BOX_KEYS = ("min", "max")


class ConfigError(ValueError):
    """Everything wrong with one run file; ``problems`` holds one key-path message per problem (a
    problem of a command-line option, "--seed: ...", is not the file's and carries no file name)."""

    def __init__(self, problems: list[str], source: str = "<config>"):
        self.problems = list(problems)
        self.source = source
        super().__init__("\n".join(p if p.startswith("--") else f"{source}: {p}" for p in self.problems))


@dataclass(frozen=True)
class RunConfig:
    """A validated run file."""

    robot: Robot | RedundantRobot  # a RedundantRobot: a seven-joint arm, planned by RedundantRobot.plan
    scenario: Scenario
    ga: GAConfig
    orders: tuple[int, ...] = DEFAULT_ORDERS
    output: Path = Path(DEFAULT_OUTPUT)
    segments: int | str = "auto"  # Planner.plan's segments
    source: str | None = None  # the file it came from, if any


def load_config(path, overrides: dict | None = None, *, check_reach: bool = True) -> RunConfig:
    """Read and validate a run file; raises FileNotFoundError, or ConfigError listing every problem.

    ``overrides`` maps a command-line option to the key it replaces and its value, e.g.
    ``{"--seed": ("ga.seed", 7), "--order": ("orders", [3])}``: each value is checked by the same
    rules as the file's, and a problem with it is reported under the option's name. ``check_reach``
    as parse_config.
    """
    path = Path(path)
    try:
        check_utf8_name(path, "run file")
        table = read_toml(path)
    except InputFileError as exc:
        raise ConfigError([str(exc).removeprefix(printable(str(path)) + ": ")], printable(str(path))) from None
    except TomlFileError as exc:
        raise ConfigError([str(exc)], str(path)) from None
    if overrides and isinstance(table, dict):
        table = _with_overrides(table, overrides)
    try:
        return parse_config(table, str(path), base_dir=path.parent, check_reach=check_reach)
    except ConfigError as exc:
        if not overrides:
            raise
        raise ConfigError([_option_problem(p, overrides) for p in exc.problems], exc.source) from None


def _with_overrides(table: dict, overrides: dict) -> dict:
    """A copy of ``table`` with each override's key set (sections created as needed)."""
    table = {key: dict(value) if isinstance(value, dict) else value for key, value in table.items()}
    for key, value in overrides.values():
        *sections, name = key.split(".")
        where = table
        for section in sections:
            if not isinstance(where.get(section), dict):
                where[section] = {}
            where = where[section]
        where[name] = value
    return table


def _option_problem(problem: str, overrides: dict) -> str:
    """ "ga.seed: must be ..." -> "--seed: must be ..." when --seed gave ga.seed."""
    for option, (key, _) in overrides.items():
        for sep in (": ", "["):
            if problem.startswith(key + sep):
                rest = problem[len(key) :]
                return f"{option}: {rest.partition(': ')[2] if sep == '[' else rest[2:]}"
    return problem


def parse_config(table: dict, source: str = "<config>", *, base_dir=None, check_reach: bool = True) -> RunConfig:
    """Validate a parsed TOML table. ``base_dir`` is the run file's folder: every path the file gives
    (``robot.file``, ``robot.urdf``, ``robot.opw``, ``output``) is relative to it (default: the working
    directory). Every problem that can be checked is reported at once, reach included: a start or
    goal out of the arm's reach is listed with the file's other problems (``check_reach=False``: not
    checked, for settings whose start and goal are only defaults, as bezga batch's)."""
    if not isinstance(table, dict):
        raise ConfigError([f"must be a table, got {type(table).__name__}"], source)
    errors: list[str] = _unknown_keys(table, "", _TOP_KEYS)
    base = Path(base_dir) if base_dir is not None else Path()

    robot = _parse_robot(table.get("robot", {"preset": DEFAULT_PRESET}), base, errors)
    scenario = _parse_scenario(table.get("scenario", {}), errors, base)
    ga = _parse_dataclass(GAConfig, {}, table.get("ga", {}), "ga", _GA_KEYS, errors)
    orders = _parse_orders(table.get("orders", list(DEFAULT_ORDERS)), errors)
    segments = _parse_segments(table.get("segments", "auto"), ga, errors)
    if isinstance(segments, int) and segments > 1 and any(order < 3 for order in orders):
        errors.append(
            f"segments: a chain of {segments} segments is built of cubic or higher segments, so every order "
            f"must be at least 3, got orders {list(orders)}"
        )

    output = table.get("output", DEFAULT_OUTPUT)
    if not isinstance(output, str) or not output.strip():
        errors.append(
            f"output: must be a non-empty string (a folder, relative to the run file's folder), got {output!r}"
        )
    elif "\0" in output:
        errors.append(f"output: a folder name must not contain a NUL character, got {output!r}")
    if check_reach and robot is not None and scenario is not None:
        errors += _reach_problems(robot, scenario)

    if errors:
        raise ConfigError(errors, source)
    assert robot is not None and scenario is not None  # a table that gave none gave an error
    return RunConfig(
        robot=robot, scenario=scenario, ga=ga, orders=orders, output=base / output, segments=segments, source=source
    )


def _reach_problems(robot, scenario: Scenario) -> list[str]:
    """The core's checks of a scenario against the arm (start and goal within reach and limits)."""
    from ..planner import Planner
    from ..redundant_plan import check_redundant_plan

    try:
        if isinstance(robot, RedundantRobot):
            check_redundant_plan(robot, scenario)
        else:
            Planner(robot, scenario)
    except (ValueError, TypeError) as exc:
        return [f"scenario: {line}" for line in str(exc).splitlines() if line.strip()]
    return []


# -- sections ----------------------------------------------------------------------------------


def _parse_robot(table, base: Path, errors: list[str]) -> Robot | RedundantRobot | None:
    if not isinstance(table, dict):
        errors.append(f"robot: must be a table, got {_type(table)}")
        return None
    for key in ("preset", "file"):
        if key in table:
            others = sorted(k for k in table if k != key)
            if others:
                errors += [
                    f"robot.{k}: not allowed with robot.{key} (use one of: preset, file, or a full table)"
                    for k in others
                ]
                return None
            value = table[key]
            if not isinstance(value, str):
                errors.append(f"robot.{key}: must be a string, got {_type(value)}")
                return None
            try:
                if key == "preset" and value in RedundantRobot.preset_names():
                    return RedundantRobot.preset(value)
                if key == "preset":
                    return Robot.preset(value)
                return Robot.from_toml(base / value)
            except FileNotFoundError:
                errors.append(f"robot.file: no such file: {base / value} {PATH_RULE}")
            except (ValueError, TypeError) as exc:
                errors.append(f"robot.{key}: {exc}")
            return None
    problems = robot_table_errors(table, "robot")
    if problems:
        errors += problems
        return None
    try:
        return Robot.from_dict(table, "robot", base_dir=base)
    except ValueError as exc:
        if "urdf" in table and SEVEN_JOINT_URDF in str(exc):
            return _seven_joint_urdf(table, base, errors)
        _robot_problem(exc, errors)
        return None
    except TypeError as exc:
        _robot_problem(exc, errors)
        return None


# What the core's URDF import says of a chain of seven joints (urdf_chain.cpp).
SEVEN_JOINT_URDF = "a seven-joint (redundant) arm"
SEVEN_JOINT_URDF_KEYS = ("urdf", "base_link", "tip_link")


def _seven_joint_urdf(table: dict, base: Path, errors: list[str]) -> RedundantRobot | None:
    """A run file's seven-joint URDF: urdf, base_link and tip_link, no other key."""
    others = sorted(k for k in table if k not in SEVEN_JOINT_URDF_KEYS)
    if others:
        errors += [
            f"robot.{k}: not allowed with a seven-joint URDF (allowed: {', '.join(SEVEN_JOINT_URDF_KEYS)})"
            for k in others
        ]
        return None
    try:
        return RedundantRobot.from_urdf(base / table["urdf"], table.get("base_link"), table.get("tip_link"))
    except (ValueError, TypeError, FileNotFoundError) as exc:
        errors.append(f"robot.urdf: {exc}")
        return None


def _robot_problem(exc: Exception, errors: list[str]) -> None:
    """A robot table's error from the core (its own checks, e.g. lower above upper), named by its key path."""
    message = str(exc).removeprefix("robot: ")
    for key, section in (
        ("lower", "limits"),
        ("upper", "limits"),
        ("alpha", "dh"),
        ("a", "dh"),
        ("d", "dh"),
        ("offset", "dh"),
    ):
        message = message.replace(f"robot.{key}[", f"robot.{section}.{key}[")
    head, sep, rest = message.partition(" ")
    message = f"{head}: {rest}" if sep and head.startswith("robot.") and not head.endswith(":") else message
    errors.append(f"{message} {PATH_RULE}" if "no such file" in message else message)


def _parse_scenario(table, errors: list[str], base: Path = Path()) -> Scenario | None:
    if not isinstance(table, dict):
        errors.append(f"scenario: must be a table, got {_type(table)}")
        return None
    values = dict(table)
    n_before = len(errors)
    boxes = _parse_obstacles(values.pop("obstacles"), errors, base) if "obstacles" in values else []
    scenario = _parse_dataclass(
        Scenario, {"start": SEED_START, "goal": SEED_GOAL}, values, "scenario", _SCENARIO_KEYS, errors
    )
    if scenario is None or boxes is None or len(errors) > n_before:
        return None
    return dataclasses.replace(scenario, obstacles=tuple(boxes))


def _parse_obstacles(value, errors: list[str], base: Path = Path()) -> list | None:
    if not isinstance(value, list):
        errors.append(
            f"scenario.obstacles: must be an array of tables ([[scenario.obstacles]] with min and max), "
            f"got {_type(value)}"
        )
        return None
    try:
        check_obstacle_count(len(value), "scenario.obstacles")  # before any box is built
    except ValueError as exc:
        errors.append(str(exc))
        return None
    boxes, ok = [], True
    for i, item in enumerate(value):
        where = f"scenario.obstacles[{i}]"
        if not isinstance(item, dict):
            errors.append(f"{where}: must be a table with min and max, got {_type(item)}")
            ok = False
            continue
        if item.get("kind", "box") != "box":
            shapes = _parse_shape(item, where, base, errors)
            boxes += shapes or []
            ok = ok and shapes is not None
            continue
        problems = _unknown_keys({k: v for k, v in item.items() if k != "kind"}, where, _BOX_KEYS)
        corners = {}
        for key in _BOX_KEYS:
            if key not in item:
                problems.append(f"{where}.{key}: missing (three numbers, metres)")
                continue
            try:  # the corner alone, through Box's own checks
                corners[key] = Box(min=item[key], max=item[key]).min
            except (ValueError, TypeError) as exc:
                problems.append(_prefix(f"{where}.{key}", exc, ("box.min", "box.max", "box")))
        if not problems:
            try:
                boxes.append(Box(min=corners["min"], max=corners["max"]))
            except (ValueError, TypeError) as exc:
                problems.append(_prefix(where, exc, ("box",)))
        errors += problems
        ok = ok and not problems
    return boxes if ok else None


_SHAPE_KEYS = {
    "sphere": ("center", "radius"),
    "cylinder": ("center", "axis", "radius", "length"),
    "mesh": ("file", "xyz", "rpy", "scale"),
    "point_cloud": ("file", "points", "radius"),
    "moveit_scene": ("file",),
}
_REQUIRED = {
    "sphere": ("center", "radius"),
    "cylinder": ("center", "radius", "length"),
    "mesh": ("file",),
    "point_cloud": ("radius",),
    "moveit_scene": ("file",),
}


def _parse_shape(item: dict, where: str, base: Path, errors: list[str]) -> list | None:
    """One [[scenario.obstacles]] table of a kind other than "box": the obstacles it gives, or None
    (its problems appended to errors)."""
    import numpy as np

    from ..obstacles import Cylinder, Mesh, PointCloud, Sphere, obstacles_from_moveit_scene
    from ..robot import rotation_from_rpy

    kind = item["kind"]
    if kind not in _SHAPE_KEYS:
        known = ", ".join(("box", *_SHAPE_KEYS))
        errors.append(f"{where}.kind: must be one of {known}, got {kind!r}")
        return None
    rest = {k: v for k, v in item.items() if k != "kind"}
    problems = _unknown_keys(rest, where, _SHAPE_KEYS[kind])
    problems += [f"{where}.{key}: missing" for key in _REQUIRED[kind] if key not in rest]
    if kind == "point_cloud" and ("file" in rest) == ("points" in rest):
        problems.append(f"{where}: a point_cloud needs either file or points")
    if problems:
        errors += problems
        return None

    def path(key: str) -> str:
        value = rest[key]
        if not isinstance(value, str) or not value:
            raise ValueError(f"{key}: must be a file path, got {value!r}")
        return str(base / value)

    try:
        if kind == "sphere":
            return [Sphere(center=rest["center"], radius=rest["radius"])]
        if kind == "cylinder":
            return [
                Cylinder(
                    center=rest["center"],
                    axis=rest.get("axis", (0, 0, 1)),
                    radius=rest["radius"],
                    length=rest["length"],
                )
            ]
        if kind == "mesh":
            pose = np.eye(4)
            pose[:3, :3] = rotation_from_rpy(rest.get("rpy", (0.0, 0.0, 0.0)))
            pose[:3, 3] = rest.get("xyz", (0.0, 0.0, 0.0))
            return [Mesh(path("file"), pose=pose, scale=rest.get("scale", 1.0))]
        if kind == "point_cloud":
            points = path("file") if "file" in rest else rest["points"]
            return [PointCloud(points, radius=rest["radius"])]
        return list(obstacles_from_moveit_scene(path("file")))
    except (ValueError, TypeError, OSError) as exc:
        errors.append(f"{where}: {exc} {PATH_RULE}" if isinstance(exc, OSError) else f"{where}: {exc}")
        return None


def _parse_segments(value, ga, errors: list[str]) -> int | str:
    """ "auto" or a count 1..256; a chain (> 1) only with the executable objective."""
    from ..planner import MAX_SEGMENTS

    if value == "auto":
        return value
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_SEGMENTS:
        errors.append(f'segments: must be "auto" or an integer between 1 and {MAX_SEGMENTS}, got {value!r}')
        return "auto"
    if value > 1 and ga is not None and getattr(ga, "objective", "paper") != "executable":
        errors.append(
            f'segments: a chain of {value} segments needs ga.objective = "executable" (it follows the roadmap), '
            f"got objective {getattr(ga, 'objective', 'paper')!r}"
        )
    return value


def _parse_orders(value, errors: list[str]) -> tuple[int, ...]:
    if not isinstance(value, list) or not value:
        errors.append(f"orders: must be a non-empty array of integers, got {value!r}")
        return ()
    good = True
    for i, order in enumerate(value):
        if isinstance(order, bool) or not isinstance(order, int):
            errors.append(f"orders[{i}]: must be an integer, got {_type(order)} {order!r}")
            good = False
        elif not MIN_ORDER <= order <= MAX_ORDER:
            errors.append(
                f"orders[{i}]: a Bézier order must be in [{MIN_ORDER}, {MAX_ORDER}], got {order}"
                + (" (the straight line, order 1, is always analysed)" if order == 1 else "")
            )
            good = False
    if good and len(set(value)) != len(value):
        errors.append(f"orders: each order once, got {value!r}")
    return tuple(value)


def _parse_dataclass(cls, base: dict, table, where: str, keys: tuple[str, ...], errors: list[str]):
    """Build ``cls(**base, **table)``, reporting each bad field on its own line.

    Each field is first checked alone (the others at their defaults), so one bad value does not
    hide another; rules that tie fields together (tournament <= population) are checked last.
    """
    if not isinstance(table, dict):
        errors.append(f"{where}: must be a table, got {_type(table)}")
        return None
    problems = _unknown_keys(table, where, keys)
    good = {}
    for key, value in table.items():
        if key not in keys:
            continue
        try:
            cls(**{**base, key: value})
        except (ValueError, TypeError) as exc:
            problems.append(_prefix(f"{where}.{key}", exc, (key,)))
        else:
            good[key] = value
    if problems:
        errors += problems
        return None
    try:
        return cls(**{**base, **good})
    except (ValueError, TypeError) as exc:
        field = next((k for k in sorted(keys, key=len, reverse=True) if str(exc).startswith(k + " ")), None)
        errors.append(_prefix(f"{where}.{field}" if field else where, exc, (field,) if field else ()))
        return None


# -- helpers -------------------------------------------------------------------------------------


def _unknown_keys(table: dict, where: str, known) -> list[str]:
    prefix = f"{where}." if where else ""
    return [f"{prefix}{key}: unknown key (known: {', '.join(sorted(known))})" for key in table if key not in known]


def _prefix(path: str, exc: Exception, names) -> str:
    """``path: message``, dropping the name the dataclass put in front of its own message."""
    message = str(exc)
    for name in names:
        for sep in (": ", " "):
            if name and message.startswith(name + sep):
                message = message[len(name) + len(sep) :]
                break
        else:
            continue
        break
    return f"{path}: {message}"


def _type(value) -> str:
    return {
        dict: "a table",
        list: "an array",
        str: "a string",
        bool: "a boolean",
        int: "an integer",
        float: "a number",
    }.get(type(value), type(value).__name__)
