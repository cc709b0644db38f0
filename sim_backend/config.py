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

from pathlib import Path
from typing import Any

from pydantic import field_validator, model_validator

from placebot.calibration.held_board import BOARD_OBJECT
from placebot.errors import choices
from placebot.io.toml_file import read_toml
from placebot.motion.collision.cell import READY_JOINTS_DEG, CellLayout
from placebot.perception.config import CameraConfig
from placebot.physics.config import StabilityConfig
from placebot.service.config import AreaSettings, DaemonConfig, config_from_dict
from placebot.service.errors import ServiceConfigError
from placebot.shapes.registry import all_names
from placebot.validation.config_model import ConfigModel, Field, Float, Str
from sim_backend.errors import SimConfigError

MIN_JOINT_STATE_RATE_HZ = 100.0  # docs/protocol.md: joint state at 100 Hz or more
MIN_STATE_RATE_HZ = 10.0  # gripper state, and trajectory status while moving: 10 Hz or more
SIM_SECTION = "sim"


class SimConfig(ConfigModel):
    """The ``[sim]`` table.

    Clocks: ``realtime_factor`` (>= 0; see the module doc), ``physics_rate_hz`` [Hz] the fixed
    physics step (240 to 2000 Hz; 480 Hz is the rate the stability labels were made at),
    ``joint_state_rate_hz`` [Hz] (>= 100), ``gripper_state_rate_hz`` and ``status_rate_hz``
    [Hz] (>= 10: the gripper state, and the trajectory status while moving).

    The scene: ``object`` (the held object, a database name), ``grasp`` (the grasp it is held
    in at start-up, one of the object's grasps, ``placebot shapes grasps OBJECT``; empty: its
    own), ``area`` (a configured ``[areas.NAME]``), ``initial_joints_deg`` (6 joint angles [deg], by default the ready pose of ``[cell]``); the
    table the robot stands on is the ``[cell]`` section's (``cell``: its top is the base's z = 0
    plane).

    The controller: the gripper's plates move at ``gripper_speed_m_s`` [m/s] (the change of
    the opening); a trajectory fails when a joint lags its target by more than
    ``max_following_error_rad`` [rad] (a collision, a stall); it is done once every joint is
    within ``goal_tolerance_rad`` [rad] of the last waypoint, and fails when that takes longer
    than ``goal_timeout_s`` [s].

    The ground truth's judgement of a released object follows the rules of the stability labels,
    the ``[physics]`` section (``stability``, a :class:`StabilityConfig`): it has settled when
    its speed stayed below ``settle_speed_m_s`` [m/s] (``[physics] settle_speed_m_s``) and its
    angular speed below ``settle_angular_speed_rad_s`` [rad/s] for ``settle_window_s`` [s]
    (``[physics] settle_window_s``), at least ``settle_min_s`` [s] after the release
    (``[physics] min_time_s``), or at ``settle_max_s`` [s]; it is stable when its centre of
    mass moved at most ``stable_translation_m`` [m] (``[physics] translation_tol_m``) and it
    turned at most ``stable_rotation_deg`` [deg] (``[physics] rotation_tol_deg``) from where
    the gripper released it.
    """

    config_error = SimConfigError

    realtime_factor: Float = Field(1.0, ge=0, le=1000)
    physics_rate_hz: Float = Field(480.0, ge=240, le=2000)
    joint_state_rate_hz: Float = Field(200.0, ge=MIN_JOINT_STATE_RATE_HZ, le=1000)
    gripper_state_rate_hz: Float = Field(20.0, ge=MIN_STATE_RATE_HZ, le=1000)
    status_rate_hz: Float = Field(20.0, ge=MIN_STATE_RATE_HZ, le=1000)
    object: Str = "martini"
    grasp: Str = ""
    area: Str = Field("stemware-holder", min_length=1)
    initial_joints_deg: tuple[Float, ...] = Field(READY_JOINTS_DEG, min_length=6, max_length=6)
    gripper_speed_m_s: Float = Field(0.05, gt=0)
    max_following_error_rad: Float = Field(0.05, gt=0)
    goal_tolerance_rad: Float = Field(0.001, gt=0)
    goal_timeout_s: Float = Field(1.0, gt=0)
    settle_angular_speed_rad_s: Float = Field(0.2, gt=0)
    settle_max_s: Float = Field(5.0, gt=0)
    cell: CellLayout = Field(default_factory=CellLayout, exclude=True)
    stability: StabilityConfig = Field(default_factory=StabilityConfig, exclude=True)

    @field_validator("object")
    @classmethod
    def _object(cls, v: str) -> str:
        valid = (*all_names("object"), BOARD_OBJECT)  # the board: the hand-eye calibration's held object
        if v not in valid:
            raise ValueError(f"SimConfig.object {v!r} is unknown; valid: {choices(valid)}")
        return v

    @model_validator(mode="after")
    def _consistent(self) -> SimConfig:
        if self.grasp:
            from placebot.shapes.registry import get_shape

            names = get_shape(self.object, "object").grasp_names
            if self.grasp not in names:
                raise ValueError(
                    f"SimConfig.grasp {self.grasp!r} is not a grasp of {self.object!r}; valid: "
                    f"{choices(names)} (empty: the object's own)"
                )
        if self.settle_min_s > self.settle_max_s:
            raise ValueError(
                f"SimConfig.settle_min_s ({self.settle_min_s}, [physics] min_time_s) must not exceed "
                f"settle_max_s ({self.settle_max_s})"
            )
        return self

    @property
    def time_step_s(self) -> float:
        """The physics step [s]."""
        return 1.0 / self.physics_rate_hz

    @property
    def table_size_m(self) -> tuple[float, ...]:
        return self.cell.table_size_m

    @property
    def table_center_m(self) -> tuple[float, ...]:
        return self.cell.table_center_m

    @property
    def table_height_m(self) -> float:
        return self.cell.table_height_m

    @property
    def settle_speed_m_s(self) -> float:
        return self.stability.settle_speed_m_s

    @property
    def settle_window_s(self) -> float:
        return self.stability.settle_window_s

    @property
    def settle_min_s(self) -> float:
        return self.stability.min_time_s

    @property
    def stable_translation_m(self) -> float:
        return self.stability.translation_tol_m

    @property
    def stable_rotation_deg(self) -> float:
        return self.stability.rotation_tol_deg


class SimSetup(ConfigModel):
    """Everything the cell reads from the file: its own ``sim`` table and the daemon's
    configuration (the Zenoh endpoints and prefix, the arm node's name, the areas, the cell's
    geometry and the stability thresholds)."""

    config_error = SimConfigError

    sim: SimConfig = Field(default_factory=SimConfig)
    daemon: DaemonConfig = Field(default_factory=DaemonConfig)

    __eq__ = object.__eq__
    __hash__ = object.__hash__

    def __init__(self, sim: SimConfig | None = None, daemon: DaemonConfig | None = None) -> None:
        daemon = daemon or DaemonConfig()
        super().__init__(sim=sim or SimConfig(cell=daemon.cell, stability=daemon.physics), daemon=daemon)

    @model_validator(mode="after")
    def _area_configured(self) -> SimSetup:
        if self.sim.area not in self.daemon.area_names:
            raise ValueError(
                f"sim.area {self.sim.area!r} is not a configured placing area; configured: "
                f"{choices(self.daemon.area_names)}"
            )
        return self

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

    @property
    def camera(self) -> CameraConfig:
        """The ``[camera]`` table (and ``[camera.sim]``: the simulated Bumblebee2)."""
        return self.daemon.camera

    def effective(self) -> dict[str, Any]:
        """The whole file as the cell and the daemon see it: every section with every key."""
        return self.daemon.effective() | {SIM_SECTION: self.sim.model_dump(mode="json")}

    def with_changes(self, **changes: Any) -> SimSetup:
        """A copy with some ``[sim]`` keys changed (e.g. ``object="mug"``), validated again."""
        unknown = sorted(set(changes) - set(SimConfig.keys()))
        if unknown:
            raise SimConfigError(f"unknown sim key(s) {choices(unknown)}; valid keys: {choices(SimConfig.keys())}")
        return SimSetup(self.sim.replace(**changes), self.daemon)


def sim_config_from_table(table: object, source: str = "[sim]") -> SimConfig:
    """A validated :class:`SimConfig` from a parsed ``[sim]`` table (the cell and the stability
    thresholds at their defaults: :func:`setup_from_dict` sets the file's)."""
    return SimConfig.from_table(table, source)


def setup_from_dict(doc: dict[str, Any], base_dir: Path | None = None, source: str = "a dictionary") -> SimSetup:
    """The setup from a parsed TOML document: ``[sim]`` for the cell, the rest for the daemon's
    configuration (validated as ``placebot serve`` validates it)."""
    rest = {k: v for k, v in doc.items() if k != SIM_SECTION}
    try:
        daemon = config_from_dict(rest, base_dir, source)
    except ServiceConfigError as exc:
        raise SimConfigError(str(exc)) from exc
    sim = sim_config_from_table(doc.get(SIM_SECTION, {}), f"[{SIM_SECTION}] of {source}")
    if "initial_joints_deg" not in doc.get(SIM_SECTION, {}):  # the cell's ready pose, by default
        sim = sim.replace(initial_joints_deg=daemon.cell.ready_joints_deg)
    return SimSetup(sim.replace(cell=daemon.cell, stability=daemon.physics), daemon)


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
