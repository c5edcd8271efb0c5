"""One query, planned: the function every engine runs (in process, in a worker process, as a Ray task).

A query's result depends only on the shared settings and its own cells, never on the engine or
the thread count (the GA is deterministic across threads by design), so every engine gives the
same rows. A bad value is that row's error, with the message naming the column; the batch goes on.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import numbers
import re
import threading
import time
from dataclasses import asdict, dataclass

from ..io.config import RunConfig
from ..obstacles import shape_identity
from ..redundant_robot import RedundantRobot
from ..robot import Robot
from ..scenario import Box, GAConfig, Scenario, check_obstacle_count
from .queries import AXES, NotText, Query

__all__ = [
    "BatchSettings",
    "REDUNDANCY_FIELDS",
    "RESULT_FIELDS",
    "SEVEN_JOINT_RESULT_FIELDS",
    "cancel_running",
    "plan_chunk",
    "plan_query",
]

RESULT_FIELDS = (
    "id",
    "status",
    "reason",
    "success",
    "fitness",
    "switches",
    "total_available",
    "min_clearance",
    "coverage",
    "one_branch",
    "arm_clearance",
    "order",
    "seed",
    "objective",
    "time_s",
    "control_points",
    "log",
    "error",
)
"""The columns of results.parquet, in order (types in bezga.batch.journal). ``status`` is the plan's own
(PlanResult.status: "executable", "infeasible", "not-found") or "error" for a query that could not be
planned; ``success`` is ``status == "executable"``."""

REDUNDANCY_FIELDS = ("redundancy_min", "redundancy_max", "largest_redundancy_step", "joint_step_limit")
"""A seven-joint arm's joint-7 profile (rad, bezga.report.redundancy): its range along the path, its largest
step between two points and the step limit it is held to (``bezga plan``'s summary.md columns)."""
SEVEN_JOINT_RESULT_FIELDS = (
    RESULT_FIELDS[: RESULT_FIELDS.index("order")] + REDUNDANCY_FIELDS + RESULT_FIELDS[RESULT_FIELDS.index("order") :]
)
"""The columns of a seven-joint arm's results.parquet: RESULT_FIELDS with the profile after ``arm_clearance``."""

ERROR = "error"
"""The status of a row whose query could not be planned (its message in ``error``)."""

LOG_BYTES = "_log_bytes"  # the MCAP log travels back in the row, so that it lands in DIR even from another node
_FILE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9._-]{0,199}")
_TRUE, _FALSE = ("true", "yes", "1"), ("false", "no", "0")


@dataclass(frozen=True)
class BatchSettings:
    """What every query shares: the robot, the scenario's defaults, the GA, the default order."""

    robot: Robot | RedundantRobot  # a seven-joint arm plans with joint 7 as its redundancy parameter
    scenario: Scenario  # start and goal come from each query; the rest are defaults or shared
    ga: GAConfig
    order: int | None  # the default order: the settings' one order, None when they list several
    threads: int = 1  # OpenMP threads per plan; the results do not depend on it

    @classmethod
    def from_config(cls, config: RunConfig, *, threads: int = 1) -> BatchSettings:
        order = config.orders[0] if len(config.orders) == 1 else None
        return cls(robot=config.robot, scenario=config.scenario, ga=config.ga, order=order, threads=threads)

    @property
    def fields(self) -> tuple[str, ...]:
        """The results' columns: RESULT_FIELDS, or SEVEN_JOINT_RESULT_FIELDS for a seven-joint arm."""
        return SEVEN_JOINT_RESULT_FIELDS if isinstance(self.robot, RedundantRobot) else RESULT_FIELDS

    def digest(self) -> str:
        """A hash of everything that can change a result (not the thread count)."""
        import bezga

        ga = asdict(self.ga)
        ga.pop("threads")
        text = json.dumps(
            {
                "robot": self.robot._table() if isinstance(self.robot, RedundantRobot) else self.robot.to_dict(),
                "scenario": _plain_scenario(self.scenario),
                "ga": ga,
                "order": self.order,
                "bezga": bezga.__version__,
                "columns": self.fields,
            },
            sort_keys=True,
        )
        return hashlib.sha256(text.encode()).hexdigest()


def _plain_scenario(scenario: Scenario) -> dict:
    """The scenario as plain values: asdict, with each shape beyond boxes as its shape_identity (a mesh's
    or a point cloud's arrays by their SHA-256). A box-only scenario is asdict's, as it always was."""
    shapes = [o for o in scenario.obstacles if not isinstance(o, Box)]
    if not shapes:
        return asdict(scenario)
    plain = asdict(dataclasses.replace(scenario, obstacles=tuple(o for o in scenario.obstacles if isinstance(o, Box))))
    plain["obstacles"] = list(plain["obstacles"]) + [shape_identity(s) for s in shapes]
    return plain


class Cancelled(BaseException):
    """A plan stopped by cancel_running: its row is not a result, so it is neither journaled nor an error row."""


_running: set = set()  # the planners of this process planning now (the thread engine's workers)
_running_lock = threading.Lock()


def cancel_running() -> None:
    """Stop every plan running in this process now (a second Ctrl-C): their queries run again next time."""
    with _running_lock:
        for planner in _running:
            planner.cancel()


def plan_chunk(settings: BatchSettings, queries: list[Query]) -> list[dict]:
    """``plan_query`` over a few queries: the unit of work sent to a worker."""
    return [plan_query(settings, q) for q in queries]


def plan_query(settings: BatchSettings, query: Query) -> dict:
    """The result row of one query: the plan's status and reason; a failure is a row with status "error"
    and the message."""
    t0 = time.perf_counter()
    row = dict.fromkeys(settings.fields)
    row["id"] = query.id
    try:
        _check_text(query.cells)
        scenario, ga, order, want_log = resolve(settings, query)
        row.update(order=order, seed=ga.seed, objective=ga.objective)
        _plan_into(row, settings.robot, scenario, ga, order, want_log, query)
    except (ValueError, TypeError) as exc:  # bad input: the message names the field
        row["status"], row["error"] = ERROR, _short(str(exc))
    except Exception as exc:  # noqa: BLE001 (anything else ends this row, not the batch)
        row["status"], row["error"] = ERROR, _short(f"{type(exc).__name__}: {exc}")
    if row["status"] == ERROR:
        for name in settings.fields:
            if name not in ("id", "status", "error", "order", "seed", "objective"):
                row[name] = None
        for name, value in _given(settings, query).items():  # what the row asked for, whatever failed
            if row.get(name) is None:
                row[name] = value
        row.pop(LOG_BYTES, None)
    row["time_s"] = time.perf_counter() - t0
    return row


def _check_text(cells: dict) -> None:
    for column, value in cells.items():
        if isinstance(value, NotText):
            raise ValueError(value.problem(column))


def _given(settings: BatchSettings, query: Query) -> dict:
    """The order, seed and objective a failed row asked for, each read on its own (None if unreadable)."""
    cells, given = query.cells, {}
    fits = {"order": lambda v: 1 <= v <= 10, "seed": lambda v: 0 <= v < 2**64}  # the results' column types
    for name, default in (("order", settings.order), ("seed", settings.ga.seed), ("objective", settings.ga.objective)):
        value = cells.get(name)
        try:
            value = default if value is None else value if name == "objective" else _integer(value, name)
        except (ValueError, TypeError):
            value = None
        ok = isinstance(value, str) if name == "objective" else isinstance(value, int) and fits[name](value)
        given[name] = value if ok else None
    return given


def resolve(settings: BatchSettings, query: Query) -> tuple[Scenario, GAConfig, int, bool]:
    """The query's scenario, GA settings, order and log flag: its cells over the settings' defaults."""
    cells = query.cells
    start, goal = (_point(cells, name) for name in ("start", "goal"))
    given: dict[str, object] = {"start": start, "goal": goal}
    if cells.get("rpy") is not None:
        given["rpy"] = _numbers(cells["rpy"], "rpy", 3)
    if cells.get("goal_rpy") is not None:
        given["goal_rpy"] = _numbers(cells["goal_rpy"], "goal_rpy", 3)
    if cells.get("free_axis_rotation") is not None:
        given["free_axis_rotation"] = _numbers(cells["free_axis_rotation"], "free_axis_rotation", 2)
    if cells.get("tilt_tolerance") is not None:
        given["tilt_tolerance"] = _number(cells["tilt_tolerance"], "tilt_tolerance")
    if cells.get("obstacles") is not None:
        given["obstacles"] = _boxes(cells["obstacles"])
    scenario = dataclasses.replace(settings.scenario, **given)  # type: ignore[arg-type]  # the rest: the settings' values
    if cells.get("order") is not None:
        order = _integer(cells["order"], "order")
    elif settings.order is not None:
        order = settings.order
    else:
        raise ValueError(
            "order is missing, and the settings list several orders (give one in the settings' "
            "`orders` or an order per query)"
        )
    if not 1 <= order <= 10:
        raise ValueError(f"order must be between 1 and 10, got {order}")
    ga = settings.ga
    seed = ga.seed if cells.get("seed") is None else _integer(cells["seed"], "seed")
    objective = ga.objective if cells.get("objective") is None else cells["objective"]
    ga = dataclasses.replace(ga, seed=seed, objective=objective, threads=settings.threads)  # GAConfig's checks
    want_log = _flag(cells.get("log"), "log")
    if want_log:
        from ..io.log import check_loggable

        check_loggable(scenario.points)
    if want_log and not _FILE_NAME.fullmatch(str(query.id)):
        raise ValueError(
            f"log: id {query.id!r} cannot name a log file (letters, digits, '.', '_' and '-' only, "
            f"not first '.' or '-', at most 200)"
        )
    return scenario, ga, order, want_log


def _plan_into(
    row: dict, robot: Robot | RedundantRobot, scenario: Scenario, ga: GAConfig, order: int, want_log: bool, query: Query
) -> None:
    import bezga

    if isinstance(robot, RedundantRobot):
        _plan_seven_into(row, robot, scenario, ga, order, want_log, query)
        return
    planner = bezga.Planner(robot, scenario, ga)
    with _running_lock:
        _running.add(planner)
    try:
        result = planner.plan(order)
    finally:
        with _running_lock:
            _running.discard(planner)
    if result.interrupted:  # cancelled part way: not this query's result
        raise Cancelled
    _plan_fields(row, result)
    report = bezga.analyse_path(
        robot,
        result.path,
        rpy=scenario.rpy,
        goal_rpy=scenario.goal_rpy,
        orientations=result.orientations if result.has_own_orientations else None,
        obstacles=scenario.obstacles,
        safe_distance=scenario.safe_distance,
    )
    row.update(
        coverage=float(report.coverage), one_branch=bool(report.executable), arm_clearance=float(report.arm_clearance)
    )
    if want_log:
        row["log"] = f"logs/{query.id}.mcap"
        row[LOG_BYTES] = _log_bytes(result, robot, scenario, ga, query)


def _plan_fields(row: dict, result) -> None:
    """The columns read off a six-joint PlanResult (a seven-joint arm's: its sub-arm plan's)."""
    clearance = result.min_clearance
    row.update(
        status=result.status,
        reason=result.reason,
        success=result.status == "executable",
        fitness=float(result.best_fitness),
        switches=int(result.switches),
        total_available=int(result.total_available),
        min_clearance=float(clearance.min()) if len(clearance) else None,
        control_points=result.control_points.tolist(),
    )


def _plan_seven_into(
    row: dict, robot: RedundantRobot, scenario: Scenario, ga: GAConfig, order: int, want_log: bool, query: Query
) -> None:
    """A seven-joint arm's row, as ``bezga plan`` plans it (RedundantRobot.plan): the seven-joint status and
    reason (joint 7's own step checked), the sub-arm plan's measures, its analysis along the planned
    orientations and joint 7's profile."""
    from .. import _core
    from ..commands.plan_seven import seven_extra, seven_logged_plan
    from ..redundant_plan import plan_redundant
    from ..report.redundancy import redundancy_profile

    stop = _SevenJointStop(_core.CancelFlag())
    with _running_lock:
        _running.add(stop)
    try:
        result = plan_redundant(robot, scenario, ga, order, cancel=stop.flag)
    finally:
        with _running_lock:
            _running.discard(stop)
    if result.plan.interrupted:  # cancelled part way: not this query's result
        raise Cancelled
    _plan_fields(row, result.plan)
    profile = redundancy_profile(result)
    analysis = result.analysis
    row.update(
        status=result.status,
        reason=result.reason,
        success=result.status == "executable",
        coverage=float(analysis.coverage),
        one_branch=bool(analysis.executable),
        arm_clearance=float(analysis.arm_clearance),
        redundancy_min=profile.low,
        redundancy_max=profile.high,
        largest_redundancy_step=profile.largest_step,
        joint_step_limit=profile.step_limit,
    )
    if want_log:
        extra = seven_extra(result, robot, str(query.id))
        extra.update(experiment="batch", batch_id=query.id, batch_row=query.index)
        row["log"] = f"logs/{query.id}.mcap"
        row[LOG_BYTES] = _log_bytes(seven_logged_plan(result), result.sub_arm, result.plan.scenario, ga, query, extra)


class _SevenJointStop:
    """What cancel_running stops of a seven-joint plan: its cancel flag."""

    def __init__(self, flag):
        self.flag = flag

    def cancel(self) -> None:
        self.flag.set()


def _log_bytes(result, robot, scenario, ga, query: Query, extra: dict | None = None) -> bytes:
    from ..io.log import encode_log

    return encode_log(
        result,
        robot=robot,
        scenario=scenario,
        ga=ga,
        extra=extra if extra is not None else {"experiment": "batch", "batch_id": query.id, "batch_row": query.index},
    )


# -- cells --------------------------------------------------------------------------------------


def _point(cells: dict, name: str) -> tuple[float, ...]:
    if name in cells:
        if cells[name] is None:
            raise ValueError(f"{name} is missing (three numbers, metres)")
        return _numbers(cells[name], name, 3)
    return tuple(_number(cells[f"{name}_{axis}"], f"{name}_{axis}") for axis in AXES)


def _numbers(value, name: str, count: int) -> tuple[float, ...]:
    """Three numbers from a list cell (Parquet) or a JSON array string (CSV)."""
    if isinstance(value, str):
        try:
            value = json.loads(value)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{name} must be a JSON array of {count} numbers, got {value!r} ({exc.msg})") from None
    if not isinstance(value, (list, tuple)) or len(value) != count:
        raise ValueError(f"{name} must be {count} numbers, got {value!r}")
    return tuple(_number(x, f"{name}[{i}]") for i, x in enumerate(value))


def _number(value, name: str) -> float:
    if value is None:
        raise ValueError(f"{name} is missing (a number)")
    if isinstance(value, str):  # a CSV column with one non-number in it is read as text
        try:
            value = float(value)
        except ValueError:
            raise ValueError(f"{name} must be a number, got {value!r}") from None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number, got {value!r} ({type(value).__name__})")
    value = float(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def _integer(value, name: str) -> int:
    if isinstance(value, str):
        try:
            value = int(value.strip())
        except ValueError:
            raise ValueError(f"{name} must be an integer, got {value!r}") from None
    if isinstance(value, float) and value.is_integer() and abs(value) <= 2**53:  # exact: e.g. pandas' ints with NaN
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    return int(value)


def _flag(value, name: str) -> bool:
    if value is None:
        return False
    if isinstance(value, bool):
        return value
    if isinstance(value, numbers.Integral) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.strip().lower() in _TRUE + _FALSE:
        return value.strip().lower() in _TRUE
    raise ValueError(f"{name} must be true or false, got {value!r}")


def _boxes(value) -> tuple[Box, ...]:
    if isinstance(value, str):
        try:
            value = json.loads(value)
        except json.JSONDecodeError as exc:
            raise ValueError(
                f"obstacles must be a JSON array [[xmin, ymin, zmin, xmax, ymax, zmax], ...], got {value!r} ({exc.msg})"
            ) from None
    if not isinstance(value, (list, tuple)):
        raise ValueError(f"obstacles must be a list of [xmin, ymin, zmin, xmax, ymax, zmax], got {value!r}")
    check_obstacle_count(len(value))
    boxes = []
    for i, item in enumerate(value):
        corners = _numbers(item, f"obstacles[{i}]", 6)
        try:
            boxes.append(Box(min=(corners[0], corners[1], corners[2]), max=(corners[3], corners[4], corners[5])))
        except ValueError as exc:
            raise ValueError(f"obstacles[{i}]: {str(exc).removeprefix('box: ')}") from None
    return tuple(boxes)


def _short(message: str, limit: int = 400) -> str:
    """A message for a table cell: pybind11's "incompatible arguments" lists every array it got."""
    return message if len(message) <= limit else message[: limit - 3] + "..."
