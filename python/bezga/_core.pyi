"""Types of bezga._core, the C++ core's bindings (cpp/bindings/).

First drafted by pybind11-stubgen from the built module, then typed by hand where the draft says
only ``tuple``, ``dict`` or ``list``. tests/python/test_boundary.py fails when the module exports a
name this stub lacks, or this stub names one the module lacks.
"""

from __future__ import annotations

import collections.abc
import typing

import numpy
import numpy.typing

__all__: list[str] = [
    "BRANCHES",
    "Box",
    "CONFIGURATIONS",
    "CancelFlag",
    "DEFAULT_CONTROLLER_RATE",
    "DEFAULT_MIN_WRIST_MARGIN",
    "DEFAULT_ROADMAP_RESOLUTION",
    "ELBOW_SINGULAR",
    "GAConfig",
    "LIMIT_TOLERANCE",
    "MAX_CONTROLLER_RATE",
    "MAX_OBSTACLE_COORDINATE",
    "MAX_POINTS",
    "MAX_THREADS",
    "OBJECTIVES",
    "PlanResult",
    "Planner",
    "ROTATION_TOLERANCE",
    "RedundantArm",
    "Robot",
    "SHOULDER_SINGULAR",
    "STATUSES",
    "Scenario",
    "WRIST_SINGULAR",
    "analyse_path",
    "build_roadmap_grid",
    "arm_capsules",
    "arm_clearance",
    "cubic_spline",
    "default_max_joint_step",
    "default_roadmap_resolution",
    "plan_memory_bytes",
    "resolve_threads",
    "roadmap",
    "rpy_to_rotation",
    "simd_variant",
    "joint7_turn_interval",
    "plan_redundant",
    "time_parameterize",
    "time_parameterize_redundant",
]

class RedundantArm:
    def __init__(
        self,
        alpha: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        a: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        d: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        lower: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        upper: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        offset: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        name: str,
        signs: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
    ) -> None: ...
    @staticmethod
    def preset(name: str) -> RedundantArm: ...
    @staticmethod
    def preset_names() -> list[str]: ...
    @staticmethod
    def from_urdf(path: str, base_link: str = "", tip_link: str = "") -> RedundantArm: ...
    @staticmethod
    def from_urdf_string(text: str, base_dir: str = "", base_link: str = "", tip_link: str = "") -> RedundantArm: ...
    def fk(
        self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], all_frames: bool = False
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    def ik(
        self,
        poses: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        redundancy: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        references: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
    ) -> tuple[typing.Any, ...]: ...
    def redundancy_of(
        self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    def within_limits(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[7, 1]"]) -> bool: ...
    def sub_arm(self) -> Robot: ...
    def sub_arm_turn(self) -> float: ...
    def with_base(self, base: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]) -> RedundantArm: ...
    def with_tool(self, tool: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]) -> RedundantArm: ...
    def with_mount_and_flange(
        self,
        mount: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"],
        flange: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"],
    ) -> RedundantArm: ...
    def with_joint_speed_limits(
        self,
        velocity: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        acceleration: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
    ) -> RedundantArm: ...
    @property
    def name(self) -> str: ...
    @property
    def ik_method(self) -> str: ...
    @property
    def redundancy_kind(self) -> str: ...
    @property
    def held_joint(self) -> int: ...
    @property
    def alpha(self) -> list[float]: ...
    @property
    def a(self) -> list[float]: ...
    @property
    def d(self) -> list[float]: ...
    @property
    def offset(self) -> list[float]: ...
    @property
    def lower(self) -> list[float]: ...
    @property
    def upper(self) -> list[float]: ...
    @property
    def signs(self) -> list[float]: ...
    @property
    def max_velocity(self) -> list[float]: ...
    @property
    def max_acceleration(self) -> list[float]: ...
    @property
    def base(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]: ...
    @property
    def tool(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]: ...
    @property
    def mount(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]: ...
    @property
    def flange(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]: ...

class Robot:
    @staticmethod
    def from_opw(
        lengths: collections.abc.Mapping[str, typing.SupportsFloat | typing.SupportsIndex],
        offsets: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        signs: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        lower: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        upper: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        name: str = "custom",
    ) -> Robot: ...
    @staticmethod
    def from_urdf(
        path: str,
        base_link: str = "",
        tip_link: str = "",
        package_dirs: collections.abc.Sequence[str] = ...,
        missing_meshes: str = "error",
    ) -> Robot: ...
    @staticmethod
    def from_urdf_string(
        text: str,
        base_dir: str = "",
        base_link: str = "",
        tip_link: str = "",
        package_dirs: collections.abc.Sequence[str] = [],
        missing_meshes: str = "error",
    ) -> Robot: ...
    @staticmethod
    def last_urdf_log_lines() -> list[str]: ...
    @staticmethod
    def preset(name: str) -> Robot: ...
    @staticmethod
    def preset_names() -> list[str]: ...
    def __init__(
        self,
        alpha: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        a: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        d: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        lower: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        upper: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        offset: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        name: str = "custom",
        signs: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex] | None = None,
    ) -> None: ...
    def fk(
        self,
        q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        all_frames: bool = False,
        out: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]] | None = None,
    ) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]: ...
    def frames(
        self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"]
    ) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]]: ...
    def ik(
        self,
        poses: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        reference: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None,
        out: tuple[numpy.ndarray, ...] | None = None,
    ) -> tuple[numpy.ndarray, numpy.ndarray, numpy.ndarray, numpy.ndarray]: ...
    def ik_solutions(
        self, pose: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]
    ) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]: ...
    def nearest_alternative(
        self,
        q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"],
        reference: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"],
    ) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]: ...
    def reach_excess(
        self,
        rotation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"],
        position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"],
    ) -> float: ...
    def validity(
        self,
        rotation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"],
        points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    ) -> numpy.typing.NDArray[numpy.bool]: ...
    def with_base(self, base: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]) -> Robot: ...
    def with_joint_speed_limits(
        self,
        velocity: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
        acceleration: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
    ) -> Robot: ...
    def with_link_capsules(
        self,
        capsules: collections.abc.Sequence[
            tuple[
                typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"],
                typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"],
                typing.SupportsFloat | typing.SupportsIndex,
            ]
            | None
        ],
    ) -> Robot: ...
    def with_link_radii(
        self, radii: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]
    ) -> Robot: ...
    def with_mount_and_flange(
        self,
        mount: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"],
        flange: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"],
    ) -> Robot: ...
    def with_tool(self, tool: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]) -> Robot: ...
    def with_tool_mesh(
        self,
        vertices: numpy.typing.ArrayLike | None,
        triangles: numpy.typing.ArrayLike | None,
    ) -> Robot: ...
    @property
    def warnings(self) -> list[str]: ...
    def with_warnings(self, warnings: collections.abc.Sequence[str]) -> Robot: ...
    @property
    def link_meshes(
        self,
    ) -> list[tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int64]] | None]: ...
    @property
    def tool_mesh(self) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int64]] | None: ...
    @property
    def fitted_capsules(
        self,
    ) -> list[
        list[
            tuple[
                typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"],
                typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"],
                float,
            ]
        ]
    ]: ...
    @property
    def link_capsule_margins(self) -> list[dict[str, float] | None]: ...
    def within_limits(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"]) -> bool: ...
    @property
    def a(self) -> list[float]: ...
    @property
    def alpha(self) -> list[float]: ...
    @property
    def base(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]: ...
    @property
    def d(self) -> list[float]: ...
    @property
    def flange(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]: ...
    @property
    def link_capsules(
        self,
    ) -> list[
        tuple[
            typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"],
            typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"],
            float,
        ]
        | None
    ]: ...
    @property
    def link_radii(self) -> list[float]: ...
    @property
    def ik_method(self) -> str: ...
    @property
    def lower(self) -> list[float]: ...
    @property
    def max_acceleration(self) -> list[float]: ...
    @property
    def max_velocity(self) -> list[float]: ...
    @property
    def mount(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]: ...
    @property
    def name(self) -> str: ...
    @property
    def offset(self) -> list[float]: ...
    @property
    def signs(self) -> list[float]: ...
    @property
    def tool(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]: ...
    @property
    def upper(self) -> list[float]: ...

class PlanResult:
    """
    One plan's result as the core made it; bezga.PlanResult reads it field by field.
    """
    @property
    def available(self) -> numpy.typing.NDArray[numpy.bool_]: ...
    @property
    def available8(self) -> numpy.typing.NDArray[numpy.bool_]: ...
    @property
    def best_branch(self) -> int: ...
    @property
    def best_fitness(self) -> float: ...
    @property
    def best_generation(self) -> int: ...
    @property
    def clearance(self) -> float: ...
    @property
    def clearance_box(self) -> int: ...
    @property
    def clearance_index(self) -> int: ...
    @property
    def clearance_link(self) -> int: ...
    @property
    def control_points(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def coverage(self) -> float: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def feasible(self) -> bool: ...
    @property
    def fitness_history(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def gaps(self) -> int: ...
    @property
    def generations_run(self) -> int: ...
    @property
    def interrupted(self) -> bool: ...
    @property
    def joint_angles(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def mean_fitness_history(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def min_clearance(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def min_wrist_margin(self) -> float: ...
    @property
    def near_obstacle(self) -> numpy.typing.NDArray[numpy.bool_]: ...
    @property
    def objective(self) -> str: ...
    @property
    def order(self) -> int: ...
    @property
    def path(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def orientations(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def freedom(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def freedom_control_points(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def fraction(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def fraction_control_points(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def points_near_obstacles(self) -> int: ...
    @property
    def reason(self) -> str: ...
    @property
    def roadmap_time(self) -> float: ...
    @property
    def route(self) -> numpy.typing.NDArray[numpy.int64]: ...
    @property
    def route_configuration(self) -> numpy.typing.NDArray[numpy.int64]: ...
    @property
    def seed(self) -> int: ...
    @property
    def segments(self) -> int: ...
    @property
    def status(self) -> str: ...
    @property
    def switches(self) -> int: ...
    @property
    def threads(self) -> int: ...
    @property
    def tool_clearance(self) -> float: ...
    @property
    def capsule_clearance(self) -> float: ...
    @property
    def self_collision_index(self) -> int: ...
    @property
    def self_collision_first(self) -> int: ...
    @property
    def self_collision_second(self) -> int: ...
    @property
    def total_available(self) -> int: ...
    @property
    def verdict_code(self) -> str: ...
    @property
    def wall_time(self) -> float: ...
    @property
    def warnings(self) -> tuple[str, ...]: ...
    @property
    def within_precision(self) -> bool: ...
    @property
    def wrist_margin(self) -> float: ...
    @property
    def wrist_margin_index(self) -> int: ...

class Sphere:
    def __init__(
        self, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], radius: typing.SupportsFloat
    ) -> None: ...
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]: ...
    @property
    def radius(self) -> float: ...

class Cylinder:
    def __init__(
        self,
        pose: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"],
        radius: typing.SupportsFloat,
        length: typing.SupportsFloat,
    ) -> None: ...
    @property
    def pose(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]: ...
    @property
    def radius(self) -> float: ...
    @property
    def length(self) -> float: ...

class MeshObstacle:
    def __init__(
        self,
        vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32],
        name: str = "",
    ) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def vertices(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def triangles(self) -> numpy.typing.NDArray[numpy.int32]: ...

class PointCloud:
    def __init__(
        self,
        points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        radius: typing.SupportsFloat,
        name: str = "",
    ) -> None: ...
    @property
    def points(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def radius(self) -> float: ...
    @property
    def name(self) -> str: ...

class Cell:
    def __init__(
        self,
        shapes: collections.abc.Sequence[Sphere | Cylinder | MeshObstacle | PointCloud],
        resolution: typing.SupportsFloat = 0.02,
        cap: typing.SupportsFloat = 0.6192820323027551,
    ) -> None: ...
    @property
    def resolution(self) -> float: ...
    @property
    def cap(self) -> float: ...
    @property
    def bound_slack(self) -> float: ...
    @property
    def grid_size(self) -> list[int]: ...
    @property
    def triangle_count(self) -> int: ...
    @property
    def point_count(self) -> int: ...
    @property
    def shape_count(self) -> int: ...
    def shape_label(self, arg0: typing.SupportsInt) -> str: ...
    def point_bound(
        self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    def point_distance(
        self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int32]]: ...
    def arm_clearance(
        self, robot: Robot, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    def arm_clearance_bound(
        self, robot: Robot, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
    ) -> numpy.typing.NDArray[numpy.float64]: ...

def mesh_obstacle_from_file(
    path: str,
    pose: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"],
    scale: typing.SupportsFloat,
    name: str,
) -> MeshObstacle: ...
def cell_cap(safe_distance: typing.SupportsFloat, resolution: typing.SupportsFloat = 0.02) -> float: ...
def read_point_cloud_file(path: str) -> numpy.typing.NDArray[numpy.float64]: ...
def shape_label(shape: Sphere | Cylinder | MeshObstacle | PointCloud, index: typing.SupportsInt) -> str: ...
def validate_shape(shape: Sphere | Cylinder | MeshObstacle | PointCloud, what: str) -> None: ...

class Box:
    def __init__(
        self,
        min: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"],
        max: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"],
    ) -> None: ...
    def validate(self) -> None:
        """
        ValueError naming the corner unless every coordinate is finite, at most MAX_OBSTACLE_COORDINATE in magnitude, and min <= max on every axis.
        """
    @property
    def max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]: ...
    @max.setter
    def max(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None: ...
    @property
    def min(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]: ...
    @min.setter
    def min(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None: ...

class Scenario:
    arc_length: bool
    cell: Cell | None
    def __init__(self) -> None: ...
    def has_orientation_freedom(self) -> bool: ...
    @property
    def tilt_tolerance(self) -> float: ...
    @tilt_tolerance.setter
    def tilt_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    def validate(self) -> None:
        """
        ValueError naming the field (scenario.points, ...) unless the scenario is valid; the checks that need no robot (Planner checks start and goal against the robot).
        """
    @property
    def goal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]: ...
    @goal.setter
    def goal(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None: ...
    @property
    def goal_rpy(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"] | None: ...
    @goal_rpy.setter
    def goal_rpy(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] | None) -> None: ...
    @property
    def free_axis_rotation(self) -> typing.Annotated[list[float], "FixedSize(2)"] | None: ...
    @free_axis_rotation.setter
    def free_axis_rotation(
        self,
        arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(2)"]
        | None,
    ) -> None: ...
    @property
    def min_wrist_margin(self) -> float: ...
    @min_wrist_margin.setter
    def min_wrist_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def obstacles(self) -> list[Box]: ...
    @obstacles.setter
    def obstacles(self, arg0: collections.abc.Sequence[Box]) -> None: ...
    @property
    def points(self) -> int: ...
    @points.setter
    def points(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def reduction(self) -> float: ...
    @reduction.setter
    def reduction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def rpy(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]: ...
    @rpy.setter
    def rpy(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None: ...
    @property
    def safe_distance(self) -> float: ...
    @safe_distance.setter
    def safe_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def start(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]: ...
    @start.setter
    def start(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None: ...

class GAConfig:
    mutation_operator: str
    objective: str
    refine: bool
    def __init__(self) -> None: ...
    def validate(self) -> None:
        """
        ValueError naming the field (ga.population, ...).
        """
    @property
    def bounds(self) -> float: ...
    @bounds.setter
    def bounds(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def crossover(self) -> float: ...
    @crossover.setter
    def crossover(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def early_stop(self) -> int: ...
    @early_stop.setter
    def early_stop(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def elite(self) -> int: ...
    @elite.setter
    def elite(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def generations(self) -> int: ...
    @generations.setter
    def generations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def mutation(self) -> float: ...
    @mutation.setter
    def mutation(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def mutation_sigma(self) -> float: ...
    @mutation_sigma.setter
    def mutation_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def population(self) -> int: ...
    @population.setter
    def population(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def seed(self) -> int: ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def threads(self) -> int: ...
    @threads.setter
    def threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def tournament(self) -> int: ...
    @tournament.setter
    def tournament(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...

class CancelFlag:
    def __init__(self) -> None: ...
    def clear(self) -> None: ...
    def is_set(self) -> bool: ...
    def set(self) -> None: ...

class Planner:
    def __init__(self, robot: Robot, scenario: Scenario, config: GAConfig) -> None: ...
    def evaluate(
        self, control_points: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"]
    ) -> PlanResult: ...
    def plan(
        self,
        order: typing.SupportsInt | typing.SupportsIndex,
        segments: typing.SupportsInt | typing.SupportsIndex,
        progress: collections.abc.Callable[[int, float, float], bool | None] | None,
        cancel: CancelFlag,
    ) -> tuple[PlanResult, BaseException | None]: ...
    def straight_line(self) -> PlanResult: ...
    def plan_without_roadmap(self, order: typing.SupportsInt | typing.SupportsIndex) -> PlanResult: ...

def analyse_path(
    robot: Robot,
    points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    start_rotation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"],
    goal_rotation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"],
    boxes: collections.abc.Sequence[Box],
    max_joint_step: typing.SupportsFloat | typing.SupportsIndex,
    wrist_crossing: bool,
    position_precision: typing.SupportsFloat | typing.SupportsIndex,
    orientation_precision: typing.SupportsFloat | typing.SupportsIndex,
    cell: Cell | None = None,
    clearance_per_point: bool = True,
    certified_clearance: typing.SupportsFloat | typing.SupportsIndex = 0.0,
    certify_between_samples: bool = True,
) -> dict[str, typing.Any]: ...
def analyse_path_along(
    robot: Robot,
    points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    rotations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    boxes: collections.abc.Sequence[Box],
    max_joint_step: typing.SupportsFloat | typing.SupportsIndex,
    wrist_crossing: bool,
    position_precision: typing.SupportsFloat | typing.SupportsIndex,
    orientation_precision: typing.SupportsFloat | typing.SupportsIndex,
    cell: Cell | None = None,
    clearance_per_point: bool = True,
    certified_clearance: typing.SupportsFloat | typing.SupportsIndex = 0.0,
    certify_between_samples: bool = True,
) -> dict[str, typing.Any]: ...
def arm_capsules(
    robot: Robot, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int32]]:
    """The capsules arm_clearance checks, in the world: ends (N, k, 2, 3), radius (k,), link (k,) 0..5."""

def arm_clearance(
    robot: Robot, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], boxes: collections.abc.Sequence[Box]
) -> numpy.typing.NDArray[numpy.float64]: ...
def robot_allowed_collisions(robot: Robot) -> numpy.typing.NDArray[numpy.bool_]: ...
def robot_checked_pairs(robot: Robot) -> list[tuple[int, int]]: ...
def robot_clearance(
    robot: Robot,
    q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    boxes: collections.abc.Sequence[Box],
    cell: Cell | None = None,
) -> numpy.typing.NDArray[numpy.float64]: ...
def robot_link_names(robot: Robot) -> tuple[list[str], list[list[str]]]: ...
def robot_part_clearances(
    robot: Robot, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], boxes: collections.abc.Sequence[Box]
) -> numpy.typing.NDArray[numpy.float64]: ...
def robot_self_collision(
    robot: Robot, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]
) -> numpy.typing.NDArray[numpy.bool_]: ...
def robot_self_contact(robot: Robot, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[int, int]: ...
def robot_with_allowed_collisions(
    robot: Robot, allowed: typing.Annotated[numpy.typing.ArrayLike, numpy.bool_]
) -> Robot: ...
def robot_with_link_names(
    robot: Robot, base: collections.abc.Sequence[str], moving: collections.abc.Sequence[collections.abc.Sequence[str]]
) -> Robot: ...
def robot_with_mesh_arrays(
    robot: Robot,
    links: collections.abc.Sequence[tuple[typing.Any, typing.Any] | None],
    tool: tuple[typing.Any, typing.Any] | None,
) -> Robot: ...
def robot_with_srdf(robot: Robot, path: str) -> Robot: ...
def sample_allowed_collisions(
    robot: Robot, samples: typing.SupportsInt | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex
) -> numpy.typing.NDArray[numpy.bool_]: ...
def build_roadmap_grid(
    robot: Robot,
    rotation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"],
    resolution: typing.SupportsFloat | typing.SupportsIndex,
) -> dict[str, typing.Any]: ...
def cubic_spline(
    s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    at: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
) -> tuple[numpy.ndarray, numpy.ndarray, numpy.ndarray]: ...
def default_max_joint_step(points: typing.SupportsInt | typing.SupportsIndex) -> float: ...
def default_roadmap_resolution(robot: Robot) -> float: ...
def plan_memory_bytes(
    population: typing.SupportsInt | typing.SupportsIndex,
    order: typing.SupportsInt | typing.SupportsIndex,
    points: typing.SupportsInt | typing.SupportsIndex,
    threads: typing.SupportsInt | typing.SupportsIndex,
) -> int: ...
def resolve_threads(threads: typing.SupportsInt | typing.SupportsIndex) -> int:
    """
    The GA threads a run uses: threads, or OpenMP's default (OMP_NUM_THREADS) for 0, at most 1024.
    """

def roadmap(
    robot: Robot,
    scenario: Scenario,
    resolution: typing.SupportsFloat | typing.SupportsIndex,
    rate: typing.SupportsFloat | typing.SupportsIndex,
    max_rounds: typing.SupportsInt | typing.SupportsIndex,
    use_cache: bool,
    cross_singularity: bool = True,
) -> dict[str, typing.Any]: ...
def read_mesh_file(
    path: str, scale: typing.SupportsFloat | typing.SupportsIndex = 1.0
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int64]]: ...
def rpy_to_rotation(
    roll: typing.SupportsFloat | typing.SupportsIndex,
    pitch: typing.SupportsFloat | typing.SupportsIndex,
    yaw: typing.SupportsFloat | typing.SupportsIndex,
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]: ...
def simd_variant() -> str:
    """
    The instruction set the batch IK kernel runs on this machine.
    """

def time_parameterize(
    robot: Robot,
    q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None,
    max_velocity: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
    max_acceleration: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
    max_tool_speed: typing.SupportsFloat | typing.SupportsIndex,
    rate: typing.SupportsFloat | typing.SupportsIndex,
) -> dict[str, typing.Any]: ...
def joint7_turn_interval(
    lower: typing.SupportsFloat | typing.SupportsIndex,
    upper: typing.SupportsFloat | typing.SupportsIndex,
    turn: typing.SupportsFloat | typing.SupportsIndex,
) -> tuple: ...
def plan_redundant(
    arm: RedundantArm,
    scenario: Scenario,
    config: GAConfig,
    order: typing.SupportsInt | typing.SupportsIndex,
    segments: typing.SupportsInt | typing.SupportsIndex,
    progress: typing.Any,
    cancel: CancelFlag,
) -> tuple: ...
def time_parameterize_redundant(
    robot: RedundantArm,
    q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None,
    max_velocity: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
    max_acceleration: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
    max_tool_speed: typing.SupportsFloat | typing.SupportsIndex,
    rate: typing.SupportsFloat | typing.SupportsIndex,
) -> dict[str, typing.Any]: ...

ARM_PARTS: int = 7
BRANCHES: list[str] = [
    "front-up-noflip",
    "front-up-flip",
    "front-down-noflip",
    "front-down-flip",
    "back-up-noflip",
    "back-up-flip",
    "back-down-noflip",
    "back-down-flip",
]
CONFIGURATIONS: list[str] = ["front-up", "front-down", "back-up", "back-down"]
DEFAULT_ALLOWED_COLLISION_SAMPLES: int = 2000
DEFAULT_CONTROLLER_RATE: float = 250.0
DEFAULT_MIN_WRIST_MARGIN: float = 0.0005
DEFAULT_ROADMAP_RESOLUTION: float = 0.03
ELBOW_SINGULAR: int = 4
LIMIT_TOLERANCE: float = 1e-12
MAX_CONTROLLER_RATE: float = 100000.0
MAX_OBSTACLE_COORDINATE: float = 1000000.0
MAX_POINTS: int = 10000000
MAX_THREADS: int = 1024
OBJECTIVES: tuple[str, ...] = ("paper", "executable")
ROTATION_TOLERANCE: float = 1e-06
SHOULDER_SINGULAR: int = 2
STATUSES: tuple[str, ...] = ("executable", "infeasible", "not-found")
THICK_LINK_RADIUS: float = 0.5
TOOL_PART: int = 6
WRIST_SINGULAR: int = 1
__version__: str = "0.1.0"
