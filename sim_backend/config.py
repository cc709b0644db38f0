"""The simulated cell's configuration: the ``[sim]`` table of the daemon's TOML file.

The cell reads the same file as ``placebot serve``: the ``[zenoh]`` table tells it where the
daemon listens (the node connects there) and the key prefix, ``[arm] node`` its key
(``{prefix}/{node}``), and ``[areas.NAME]`` the placing area's shape and pose in the robot's
base frame; its own settings are in ``[sim]``, every one with a safe default, so no file (or
a file without ``[sim]``) is a cell that holds a martini glass over the configured
``stemware-holder`` in real time. An unknown key of ``[sim]`` is an error that lists the
valid ones, as is a value of the wrong type or out of range.

Units are in the key names: ``_hz`` [Hz], ``_m`` [m], ``_s`` [s], ``_deg`` [deg], ``_rad``
[rad], ``_m_s`` [m/s], ``_rad_s`` [rad/s].

``realtime_factor``: sim seconds per wall second; 1.0 is real time, 2.0 twice as fast, 0 as
fast as the machine steps while anything moves (a trajectory, the gripper, a released object
settling); while nothing moves, time passes at real time even then, so an idle cell does not
spin a core. Time stamps (``stamp_s`` of the joint state, the gripper state, the trajectory
status and the ground truth) are sim time since the node started. Joint and gripper states
are published at their rates in wall time, whatever the factor. The daemon watches
trajectories in wall time: below 1.0 a trajectory takes longer than its duration, so raise
``arm.trajectory_margin_s`` accordingly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from placebot.calibration.held_board import BOARD_OBJECT
from placebot.errors import choices
from placebot.io.toml_file import read_toml
from placebot.perception.config import CameraConfig, camera_config
from placebot.perception.errors import PerceptionConfigError
from placebot.service.config import AreaSettings, DaemonConfig, config_from_dict
from placebot.service.errors import ServiceConfigError
from placebot.shapes.registry import OBJECT_NAMES
from placebot.validation import check_nonnegative, check_positive
from sim_backend.errors import SimConfigError

READY_JOINTS_DEG: tuple[float, ...] = (0.0, -90.0, 180.0, 0.0, 90.0, 0.0)
"""The ready pose [deg] (``placebot.motion.robot_model.VIPER_S850_READY_Q``): upper arm
vertical, forearm forward, the tool pointing down, the flange at (0.48, 0, 0.71) m."""

MIN_JOINT_STATE_RATE_HZ = 100.0  # docs/protocol.md: joint state at 100 Hz or more
MIN_STATE_RATE_HZ = 10.0  # gripper state, and trajectory status while moving: 10 Hz or more
SIM_SECTION = "sim"


def _numbers(obj: object, name: str, n: int) -> tuple[float, ...]:
    v = getattr(obj, name)
    if (
        not isinstance(v, (list, tuple))
        or len(v) != n
        or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
    ):
        raise SimConfigError(f"{type(obj).__name__}.{name} must be a list of {n} numbers, got {v!r}")
    if not all(math.isfinite(x) for x in v):
        raise SimConfigError(f"{type(obj).__name__}.{name} has non-finite entries (NaN or inf): {list(v)!r}")
    return tuple(float(x) for x in v)


def _rate(obj: object, name: str, minimum_hz: float, maximum_hz: float) -> None:
    v = getattr(obj, name)
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and minimum_hz <= v <= maximum_hz
    if not ok:
        raise SimConfigError(
            f"{type(obj).__name__}.{name} must be a rate in [{minimum_hz:g}, {maximum_hz:g}] Hz, got {v!r}"
        )


@dataclass(frozen=True)
class SimConfig:
    """The ``[sim]`` table.

    Clocks: ``realtime_factor`` (>= 0; see the module doc), ``physics_rate_hz`` [Hz] the fixed
    physics step (240 to 2000 Hz; 480 Hz is the rate the stability labels were made at),
    ``joint_state_rate_hz`` [Hz] (>= 100), ``gripper_state_rate_hz`` and ``status_rate_hz``
    [Hz] (>= 10: the gripper state, and the trajectory status while moving).

    The scene: ``object`` (the held object, a database name), ``grasp`` (the grasp it is held
    in at start-up, one of the object's grasps, ``placebot shapes grasps OBJECT``; empty: its
    own), ``area`` (a configured ``[areas.NAME]``), ``initial_joints_deg`` (6 joint angles [deg], the ready pose by
    default), the table the robot stands on (its top is the base's z = 0 plane;
    ``table_size_m`` x and y [m], ``table_center_m`` its centre's x and y in the base frame
    [m], ``table_height_m`` [m] down to the floor).

    The controller: the gripper's plates move at ``gripper_speed_m_s`` [m/s] (the change of
    the opening); a trajectory fails when a joint lags its target by more than
    ``max_following_error_rad`` [rad] (a collision, a stall); it is done once every joint is
    within ``goal_tolerance_rad`` [rad] of the last waypoint, and fails when that takes longer
    than ``goal_timeout_s`` [s].

    The ground truth's judgement of a released object (the rules of the stability labels,
    ``placebot.physics.config.StabilityConfig``): it has settled when its speed stayed below
    ``settle_speed_m_s`` [m/s] and its angular speed below ``settle_angular_speed_rad_s``
    [rad/s] for ``settle_window_s`` [s], at least ``settle_min_s`` [s] after the release, or
    at ``settle_max_s`` [s]; it is stable when its centre of mass moved at most
    ``stable_translation_m`` [m] and it turned at most ``stable_rotation_deg`` [deg] from where
    the gripper released it.
    """

    realtime_factor: float = 1.0
    physics_rate_hz: float = 480.0
    joint_state_rate_hz: float = 200.0
    gripper_state_rate_hz: float = 20.0
    status_rate_hz: float = 20.0
    object: str = "martini"
    grasp: str = ""
    area: str = "stemware-holder"
    initial_joints_deg: tuple[float, ...] = READY_JOINTS_DEG
    table_size_m: tuple[float, ...] = (1.2, 1.0)
    table_center_m: tuple[float, ...] = (0.3, 0.0)
    table_height_m: float = 0.75
    gripper_speed_m_s: float = 0.05
    max_following_error_rad: float = 0.05
    goal_tolerance_rad: float = 0.001
    goal_timeout_s: float = 1.0
    settle_speed_m_s: float = 0.01
    settle_angular_speed_rad_s: float = 0.2
    settle_window_s: float = 0.25
    settle_min_s: float = 0.3
    settle_max_s: float = 5.0
    stable_translation_m: float = 0.03
    stable_rotation_deg: float = 20.0

    def __post_init__(self) -> None:
        check_nonnegative(self, "realtime_factor", error=SimConfigError)
        if self.realtime_factor > 1000:
            raise SimConfigError(
                f"SimConfig.realtime_factor must be in [0, 1000] (0: as fast as possible), got {self.realtime_factor!r}"
            )
        _rate(self, "physics_rate_hz", 240.0, 2000.0)
        _rate(self, "joint_state_rate_hz", MIN_JOINT_STATE_RATE_HZ, 1000.0)
        _rate(self, "gripper_state_rate_hz", MIN_STATE_RATE_HZ, 1000.0)
        _rate(self, "status_rate_hz", MIN_STATE_RATE_HZ, 1000.0)
        if not isinstance(self.object, str) or self.object not in (*OBJECT_NAMES, BOARD_OBJECT):
            valid = choices((*OBJECT_NAMES, BOARD_OBJECT))
            raise SimConfigError(f"SimConfig.object {self.object!r} is unknown; valid: {valid}")
        if not isinstance(self.grasp, str):
            raise SimConfigError(
                f"SimConfig.grasp must be a grasp's name (empty: the object's own), got {self.grasp!r}"
            )
        if self.grasp:
            from placebot.shapes.registry import get_shape

            names = get_shape(self.object, "object").grasp_names
            if self.grasp not in names:
                raise SimConfigError(
                    f"SimConfig.grasp {self.grasp!r} is not a grasp of {self.object!r}; valid: "
                    f"{choices(names)} (empty: the object's own)"
                )
        if not isinstance(self.area, str) or not self.area:
            raise SimConfigError(f"SimConfig.area must be the name of a configured [areas.NAME], got {self.area!r}")
        object.__setattr__(self, "initial_joints_deg", _numbers(self, "initial_joints_deg", 6))
        object.__setattr__(self, "table_size_m", _numbers(self, "table_size_m", 2))
        object.__setattr__(self, "table_center_m", _numbers(self, "table_center_m", 2))
        if min(self.table_size_m) <= 0:
            raise SimConfigError(
                f"SimConfig.table_size_m must be two positive lengths [m], got {list(self.table_size_m)!r}"
            )
        check_positive(
            self, "table_height_m", "stable_translation_m", error=SimConfigError, what="a positive number of metres"
        )
        check_positive(
            self, "gripper_speed_m_s", "settle_speed_m_s", error=SimConfigError, what="a positive speed [m/s]"
        )
        check_positive(
            self,
            "max_following_error_rad",
            "goal_tolerance_rad",
            error=SimConfigError,
            what="a positive number of radians",
        )
        check_positive(
            self, "settle_angular_speed_rad_s", error=SimConfigError, what="a positive angular speed [rad/s]"
        )
        check_positive(
            self,
            "goal_timeout_s",
            "settle_window_s",
            "settle_min_s",
            "settle_max_s",
            error=SimConfigError,
            what="a positive number of seconds",
        )
        check_positive(self, "stable_rotation_deg", error=SimConfigError, what="a positive number of degrees")
        if self.settle_min_s > self.settle_max_s:
            raise SimConfigError(
                f"SimConfig.settle_min_s ({self.settle_min_s}) must not exceed settle_max_s ({self.settle_max_s})"
            )

    @property
    def time_step_s(self) -> float:
        """The physics step [s]."""
        return 1.0 / self.physics_rate_hz


@dataclass(frozen=True, eq=False)
class SimSetup:
    """Everything the cell reads from the file: its own ``sim`` table and the daemon's
    configuration (the Zenoh endpoints and prefix, the arm node's name, the areas)."""

    sim: SimConfig = field(default_factory=SimConfig)
    daemon: DaemonConfig = field(default_factory=DaemonConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)

    def __post_init__(self) -> None:
        if self.sim.area not in self.daemon.area_names:
            raise SimConfigError(
                f"sim.area {self.sim.area!r} is not a configured placing area; configured: "
                f"{choices(self.daemon.area_names)}"
            )

    @property
    def area(self) -> AreaSettings:
        """The placing area in the cell: its name, shape and ``T_base_area``."""
        return self.daemon.area(self.sim.area)

    @property
    def prefix(self) -> str:
        return self.daemon.zenoh.prefix

    @property
    def node(self) -> str:
        return self.daemon.arm.node

    def with_changes(self, **changes: Any) -> SimSetup:
        """A copy with some ``[sim]`` keys changed (e.g. ``object="mug"``), validated again."""
        unknown = sorted(set(changes) - {f.name for f in fields(SimConfig)})
        if unknown:
            raise SimConfigError(
                f"unknown sim key(s) {choices(unknown)}; valid keys: {choices(f.name for f in fields(SimConfig))}"
            )
        return SimSetup(replace(self.sim, **changes), self.daemon, self.camera)


def sim_config_from_table(table: object, source: str = "[sim]") -> SimConfig:
    """A validated :class:`SimConfig` from a parsed ``[sim]`` table."""
    if not isinstance(table, dict):
        raise SimConfigError(f"{source} must be a table, got {table!r}")
    valid = [f.name for f in fields(SimConfig)]
    unknown = sorted(set(table) - set(valid))
    if unknown:
        raise SimConfigError(f"unknown key(s) {choices(unknown)} in {source}; valid keys: {choices(valid)}")
    return SimConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in table.items()})


def setup_from_dict(doc: dict[str, Any], base_dir: Path | None = None, source: str = "a dictionary") -> SimSetup:
    """The setup from a parsed TOML document: ``[sim]`` for the cell, the rest for the daemon's
    configuration (validated as ``placebot serve`` validates it)."""
    rest = {k: v for k, v in doc.items() if k != SIM_SECTION}
    try:
        daemon = config_from_dict(rest, base_dir, source)
    except ServiceConfigError as exc:
        raise SimConfigError(str(exc)) from exc
    sim = sim_config_from_table(doc.get(SIM_SECTION, {}), f"[{SIM_SECTION}] of {source}")
    try:
        camera = camera_config(doc.get("camera"))
    except PerceptionConfigError as exc:
        raise SimConfigError(str(exc)) from exc
    return SimSetup(sim, daemon, camera)


def load_sim_setup(path: str | Path | None) -> SimSetup:
    """Read the TOML file at ``path`` (the daemon's); the built-in defaults for None."""
    if path is None:
        return SimSetup()
    p = Path(path)
    doc = read_toml(p, SimConfigError)
    try:
        return setup_from_dict(doc, p.resolve().parent, str(p))
    except SimConfigError as exc:
        raise SimConfigError(f"{p}: {exc}") from exc
