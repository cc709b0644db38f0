"""The daemon's configuration: one TOML file (``config/placebot.toml`` documents every key),
read with :mod:`tomllib` into typed, validated dataclasses.

Every key has a safe default, so an empty file (or no file) is a daemon that listens on
``tcp/127.0.0.1:7447`` only, with multicast scouting off, ranks and verifies but moves no arm
(``arm.driver = "none"``), and knows the seven placing areas at 0.5 m in front of the robot's
base on the table it stands on. An unknown section or key is an error that lists the valid
ones, as is a value of the wrong type or out of range. Relative paths are relative to the
folder of the configuration file.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import ValidationInfo, field_validator, model_validator

from placebot.errors import PlacebotError, choices
from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import make_pose, rot_x, rot_y, rot_z, validate_pose
from placebot.io.toml_file import read_toml
from placebot.motion.collision.cell import READY_JOINTS_DEG, CellLayout
from placebot.motion.planning.config import PlaceConfig
from placebot.perception.config import CameraConfig, PerceptionConfig
from placebot.physics.config import StabilityConfig
from placebot.security.config import SecurityConfig
from placebot.service.errors import ServiceConfigError
from placebot.shapes.registry import MESH_SUFFIXES, all_names
from placebot.validation.config_model import Bool, ConfigModel, Field, Float, Int, Str

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
SHIPPED_MODEL = Path(__file__).resolve().parents[1] / "models" / "shared_all.npz"
ENDPOINT_PROTOCOLS: tuple[str, ...] = ("tcp", "udp", "tls", "quic", "ws", "unixsock-stream")
ZENOH_MODES: tuple[str, ...] = ("peer", "client")
DEFAULT_AREA_POSITION_M = (0.5, 0.0, 0.0)
_KEY_RE = re.compile(r"^[A-Za-z0-9_\-]+(/[A-Za-z0-9_\-]+)*$")
_HOSTPORT_RE = re.compile(r"^(\[[0-9a-fA-F:]+\]|[A-Za-z0-9.\-]+):([0-9]{1,5})$")


def check_key_prefix(value: object, what: str) -> str:
    """A Zenoh key expression without wildcards: chunks of letters, digits, ``-`` and ``_``."""
    if not isinstance(value, str) or not _KEY_RE.match(value):
        raise ServiceConfigError(
            f"{what} must be a key expression like 'placebot' or 'lab/cell-1' (letters, digits, "
            f"'-', '_', chunks separated by '/', no wildcards), got {value!r}"
        )
    return value


def check_endpoint(value: object, what: str) -> str:
    """A Zenoh locator ``<protocol>/<address>``; tcp, udp, tls, quic, ws need ``host:port``."""
    if not isinstance(value, str) or "/" not in value:
        raise ServiceConfigError(f"{what} must be an endpoint like {DEFAULT_ENDPOINT!r}, got {value!r}")
    proto, addr = value.split("/", 1)
    if proto not in ENDPOINT_PROTOCOLS:
        raise ServiceConfigError(
            f"{what} {value!r} has the unknown protocol {proto!r}; valid: {choices(ENDPOINT_PROTOCOLS)}"
        )
    if proto != "unixsock-stream":
        m = _HOSTPORT_RE.match(addr.split("#", 1)[0])
        if m is None or not 0 <= int(m.group(2)) <= 65535:
            raise ServiceConfigError(f"{what} {value!r} needs an address 'host:port' with a port in [0, 65535]")
    elif not addr:
        raise ServiceConfigError(f"{what} {value!r} needs a socket path")
    return value


class ZenohSettings(ConfigModel):
    """The daemon's Zenoh session: where it listens and connects, and its key prefix."""

    config_error = ServiceConfigError

    mode: Literal["peer", "client"] = "peer"
    listen: tuple[Str, ...] = (DEFAULT_ENDPOINT,)
    connect: tuple[Str, ...] = ()
    multicast_scouting: Bool = False
    prefix: Str = "placebot"

    @field_validator("listen", "connect", mode="before")
    @classmethod
    def _endpoint_list(cls, v: Any, info: ValidationInfo) -> Any:
        if not isinstance(v, (list, tuple)):
            raise ValueError(f"must be a list of endpoints, got {v!r}")
        return [check_endpoint(e, f"ZenohSettings.{info.field_name}[{i}]") for i, e in enumerate(v)]

    @field_validator("prefix", mode="before")
    @classmethod
    def _prefix(cls, v: Any) -> Any:
        return check_key_prefix(v, "ZenohSettings.prefix")


class ServiceSettings(ConfigModel):
    """The request queue and the daemon's own clocks.

    ``queue_size`` requests wait behind the one being served (more get ``busy``);
    ``max_request_bytes`` [bytes] bounds a request's payload; the status is published every
    ``status_period_s`` [s] and on every change; on SIGTERM the request in flight has
    ``shutdown_grace_s`` [s] to finish its stage before it is answered ``shutting_down``.
    """

    config_error = ServiceConfigError

    queue_size: Int = Field(4, ge=1, le=1000)
    max_request_bytes: Int = Field(65536, ge=256, le=16 * 1024 * 1024)
    status_period_s: Float = Field(1.0, gt=0)
    shutdown_grace_s: Float = Field(5.0, gt=0)


class RankingSettings(ConfigModel):
    """The model and the candidates: ``model`` is a file from ``placebot train`` ("" is the
    shipped model); candidates are drawn with ``seed``; a request ranks ``default_top_k``
    unless it asks for up to ``max_top_k``; the scored candidates of up to ``cache_pairs``
    (object, area) pairs are kept, and those of ``preload`` ("object:area") are scored at
    start-up, before the daemon reports ready."""

    config_error = ServiceConfigError

    model: Str = ""
    seed: Int = Field(0, ge=0, le=2**32 - 1)
    default_top_k: Int = Field(5, ge=1)
    max_top_k: Int = Field(20, ge=1, le=1000)
    cache_pairs: Int = Field(16, ge=1, le=1000)
    preload: tuple[Str, ...] = ()

    @model_validator(mode="after")
    def _default_within_max(self) -> RankingSettings:
        if self.default_top_k > self.max_top_k:
            raise ValueError(
                f"RankingSettings.default_top_k must be an integer in [1, {self.max_top_k}], got {self.default_top_k!r}"
            )
        return self

    def model_path(self, base_dir: Path | None = None) -> Path:
        """The model file: the shipped one for "", else ``model`` (relative to ``base_dir``)."""
        if not self.model:
            return SHIPPED_MODEL
        p = Path(self.model).expanduser()
        return p if p.is_absolute() or base_dir is None else base_dir / p


class VerifySettings(ConfigModel):
    """Whether a request that does not say verifies its top placements in PyBullet; and, for
    requests that execute, how many are verified at a time, in rank order, before the
    verified ones of that batch are planned (``batch``; 0: verify all ``top_k`` first). The
    motion starts as soon as one placement is verified and planned, and the placements after
    it are left unverified (``"verify": null`` in the reply).

    ``cache``: keep every placement's verification with the pair's scored candidates, so that
    a later request does not simulate the same candidate again (it works in the area's frame,
    so the area's pose does not matter; simulated in other company the rest pose could differ
    by about 1e-7 m, see ``placebot.physics.stability``, far below the judgement's thresholds).
    ``preload_top_k``: the pairs of ``ranking.preload`` also have their best this many
    candidates verified before READY (0: none)."""

    config_error = ServiceConfigError

    default: Bool = True
    batch: Int = Field(2, ge=0, le=100)
    cache: Bool = True
    preload_top_k: Int = Field(10, ge=0, le=20)


class ArmSettings(ConfigModel):
    """The arm node: ``driver`` ``"none"`` (no arm: ``execute`` requests get ``no_arm``) or a
    registered arm type (``"zenoh"``: the node at ``{zenoh.prefix}/{node}``, with its gripper).

    ``joint_state_timeout_s`` [s]: older joint state means a lost arm; ``command_timeout_s``
    [s]: the node must accept a trajectory within it; ``trajectory_margin_s`` [s]: a
    trajectory may run this much past its duration; ``goal_tolerance_rad`` [rad]: a finished
    trajectory ends this close to its last waypoint; ``gripper_timeout_s`` [s]: a gripper
    command must finish within it.
    """

    config_error = ServiceConfigError

    driver: Str = "none"
    node: Str = "arm"
    joint_state_timeout_s: Float = Field(0.5, gt=0)
    command_timeout_s: Float = Field(2.0, gt=0)
    trajectory_margin_s: Float = Field(5.0, gt=0)
    goal_tolerance_rad: Float = Field(0.01, gt=0)
    gripper_timeout_s: Float = Field(5.0, gt=0)

    @field_validator("driver")
    @classmethod
    def _driver(cls, v: str) -> str:
        from placebot.devices.registry import device_types

        valid = ("none",) + device_types("arm")
        if v not in valid:
            raise ValueError(f"must be one of {choices(valid)}, got {v!r}")
        return v

    @field_validator("node", mode="before")
    @classmethod
    def _node(cls, v: Any) -> Any:
        return check_key_prefix(v, "ArmSettings.node")


class PlanningSettings(ConfigModel):
    """The place-motion planner: ``"none"`` (``execute`` requests get ``planning_unavailable``),
    a registered planner name, or ``"module:attribute"`` naming a :class:`Planner` factory
    (called with the ``[motion]`` section, its ``cell`` the ``[cell]`` section); up to
    ``max_attempts`` verified placements are tried, best first, before ``planning_failed``. A
    request that plans without executing plans from the arm's joints when its node is alive,
    else from ``start_joints_deg`` [deg] (by default the cell's ready pose, ``[cell]
    ready_joints_deg``)."""

    config_error = ServiceConfigError

    planner: Str = Field("viper-s850", min_length=1)
    max_attempts: Int = Field(5, ge=1, le=100)
    start_joints_deg: tuple[Float, ...] = Field(READY_JOINTS_DEG, min_length=6, max_length=6)


class ClientSettings(ConfigModel):
    """``placebot place``: it connects to ``connect`` (empty: the daemon's ``zenoh.listen``)
    and waits ``timeout_s`` [s] for the reply."""

    config_error = ServiceConfigError

    connect: tuple[Str, ...] = ()
    timeout_s: Float = Field(60.0, gt=0)

    @field_validator("connect", mode="before")
    @classmethod
    def _endpoint_list(cls, v: Any) -> Any:
        if not isinstance(v, (list, tuple)):
            raise ValueError(f"must be a list of endpoints, got {v!r}")
        return [check_endpoint(e, f"ClientSettings.connect[{i}]") for i, e in enumerate(v)]


class AreaSettings(ConfigModel):
    """One placing area the daemon serves: its request name, its shape (a database area name
    or a mesh file) and its pose in the robot's base frame ``T_base_area`` (4,4)."""

    config_error = ServiceConfigError

    name: str
    shape: str
    T_base_area: np.ndarray
    pose_source: Literal["config", "camera"] = "config"
    """``config``: ``T_base_area`` is where it is; ``camera``: it is looked for there (placebot.perception)."""

    __eq__ = object.__eq__
    __hash__ = object.__hash__

    @model_validator(mode="before")
    @classmethod
    def _check(cls, d: Any) -> Any:
        name, shape = d.get("name"), d.get("shape")
        if not isinstance(name, str) or not _KEY_RE.match(name) or "/" in name:
            raise ValueError(f"area name must be letters, digits, '-' or '_', got {name!r}")
        if not isinstance(shape, str) or not shape:
            raise ValueError(f"areas.{name}.shape must be an area name or a mesh file, got {shape!r}")
        if Path(shape).suffix.lower() in MESH_SUFFIXES:
            if not Path(shape).is_file():
                raise ValueError(f"areas.{name}.shape: mesh file {shape!r} does not exist")
        elif shape not in all_names("area"):
            raise ValueError(
                f"areas.{name}.shape {shape!r} is unknown; valid: {choices(all_names('area'))}, "
                f"or a mesh file ({', '.join(MESH_SUFFIXES)})"
            )
        try:
            T = validate_pose(d.get("T_base_area"), f"areas.{name}.T_base_area")
        except PoseError as exc:
            raise ValueError(str(exc)) from None
        return {**d, "T_base_area": T}

    def to_toml(self) -> dict[str, Any]:
        """The ``[areas.NAME]`` table: its shape and ``T_base_area`` (row-major)."""
        return {"shape": self.shape, "T_base_area": self.T_base_area.tolist(), "pose_source": self.pose_source}


def pose_from_xyz_rpy(position_m: object, rpy_deg: object, what: str) -> np.ndarray:
    """``T`` from a position [m] and fixed-axis roll, pitch, yaw [deg]: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    vals = []
    for name, v in (("position_m", position_m), ("rpy_deg", rpy_deg)):
        if (
            not isinstance(v, (list, tuple))
            or len(v) != 3
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
        ):
            raise ServiceConfigError(f"{what}.{name} must be a list of 3 numbers, got {v!r}")
        if not all(math.isfinite(x) for x in v):
            raise ServiceConfigError(f"{what}.{name} has non-finite entries (NaN or inf): {list(v)!r}")
        vals.append(np.asarray(v, dtype=float))
    r, p, y = np.radians(vals[1])
    return make_pose(rot_z(y) @ rot_y(p) @ rot_x(r), vals[0])


DEFAULT_AREA_POSES: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "rack-1": ((0.5, 0.0, 0.0), (0.0, 0.0, 0.0)),
    "rack-2": ((0.5, 0.0, 0.0), (0.0, 0.0, 0.0)),
    "rack-3": ((0.5, 0.0, 0.0), (0.0, 0.0, 0.0)),
    "flat": ((0.5, 0.0, 0.03), (0.0, 0.0, 0.0)),
    "pen-holder": ((0.5, 0.0, 0.0), (0.0, 0.0, 0.0)),
    "hook": ((0.6, 0.0, 0.3), (0.0, 0.0, 180.0)),
    "stemware-holder": ((0.5, 0.0, 0.0), (0.0, 0.0, 180.0)),
}
"""position_m, rpy_deg of each database area in the base frame: 0.5 m in front of the base,
standing on the table the base stands on (z = 0; the flat area's frame is its top face, 3 cm
up); the hook on a wall 0.6 m ahead, its rod 0.3 m above the table, pointing at the robot;
the stemware holder turned so that a glass held by its stem is reached with the tool
pointing away from the base (turned the other way, the wrist runs into joint 5's limit)."""


def default_areas() -> tuple[AreaSettings, ...]:
    """Every database area at its :data:`DEFAULT_AREA_POSES` pose."""
    out = []
    for n in all_names("area"):  # the database's areas, then the library's
        t, rpy = DEFAULT_AREA_POSES.get(n, (DEFAULT_AREA_POSITION_M, (0.0, 0.0, 0.0)))
        out.append(AreaSettings(name=n, shape=n, T_base_area=pose_from_xyz_rpy(list(t), list(rpy), f"areas.{n}")))
    return tuple(out)


class DaemonConfig(ConfigModel):
    """Everything ``placebot serve`` and ``placebot place`` read from the TOML file: one field
    per section (the simulated cell's ``[sim]`` is in ``sim_backend.config``)."""

    config_error = ServiceConfigError

    zenoh: ZenohSettings = Field(default_factory=ZenohSettings)
    service: ServiceSettings = Field(default_factory=ServiceSettings)
    ranking: RankingSettings = Field(default_factory=RankingSettings)
    verify: VerifySettings = Field(default_factory=VerifySettings)
    arm: ArmSettings = Field(default_factory=ArmSettings)
    planning: PlanningSettings = Field(default_factory=PlanningSettings)
    client: ClientSettings = Field(default_factory=ClientSettings)
    physics: StabilityConfig = Field(default_factory=StabilityConfig)
    motion: PlaceConfig = Field(default_factory=PlaceConfig)
    cell: CellLayout = Field(default_factory=CellLayout)
    security: SecurityConfig = Field(default_factory=SecurityConfig)  # placebot/security/config.py
    camera: CameraConfig = Field(default_factory=CameraConfig)
    perception: PerceptionConfig = Field(default_factory=PerceptionConfig)
    areas: tuple[AreaSettings, ...] = Field(default_factory=default_areas)
    base_dir: Path | None = Field(None, exclude=True)  # the folder of the file, for relative paths
    source: str = Field("built-in defaults", exclude=True)

    __eq__ = object.__eq__
    __hash__ = object.__hash__

    @model_validator(mode="after")
    def _consistent(self) -> DaemonConfig:
        names = [a.name for a in self.areas]
        if not names:
            raise ValueError("the configuration has no placing areas; add at least one [areas.NAME] table")
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"areas named twice: {choices(dup)}")
        for p in self.ranking.preload:
            o, sep, a = p.partition(":")
            if not sep or o not in all_names("object") or a not in names:
                raise ValueError(
                    f"ranking.preload entry {p!r} must be 'object:area' with an object of "
                    f"{choices(all_names('object'))} and a configured area of {choices(names)}"
                )
        model = self.ranking.model_path(self.base_dir)
        if not model.is_file():
            raise ValueError(
                f"ranking.model {str(model)!r} does not exist; give a model file from "
                "'placebot train', or \"\" for the shipped model"
            )
        return self

    def effective(self) -> dict[str, Any]:
        """Every section with every key, defaults included, as a TOML-ready document (the
        areas by ``T_base_area``)."""
        doc: dict[str, Any] = {name: getattr(self, name).model_dump(mode="json") for name in SECTIONS}
        doc["areas"] = {a.name: a.to_toml() for a in self.areas}
        return doc

    @property
    def place_config(self) -> PlaceConfig:
        """The planner's section, ``[motion]``, with the cell of ``[cell]``."""
        return self.motion.replace(cell=self.cell)

    def area(self, name: str) -> AreaSettings:
        for a in self.areas:
            if a.name == name:
                return a
        raise ServiceConfigError(f"unknown area {name!r}; configured: {choices(self.area_names)}")

    @property
    def area_names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.areas)

    @property
    def model_path(self) -> Path:
        return self.ranking.model_path(self.base_dir)


SECTIONS: dict[str, type[ConfigModel]] = {
    name: info.annotation
    for name, info in DaemonConfig.model_fields.items()
    if isinstance(info.annotation, type) and issubclass(info.annotation, ConfigModel)
}
"""The TOML sections of the daemon, by name: each the model of its section. A new section is
one field of :class:`DaemonConfig` (a :class:`ConfigModel` from the package it configures)."""
_AREA_KEYS = ("shape", "position_m", "rpy_deg", "T_base_area", "pose_source")


def _section(cls: type[ConfigModel], name: str, table: object) -> Any:
    """Section ``[name]`` (nested sections as sub-tables, e.g. ``[motion.limits]``)."""
    if isinstance(table, dict):
        table = {
            k: _section(cls.model_fields[k].annotation, f"{name}.{k}", v)  # type: ignore[arg-type]
            if k in cls.model_fields and _is_section(cls.model_fields[k].annotation) and isinstance(v, dict)
            else v
            for k, v in table.items()
        }
    try:
        return cls.from_table(table, f"[{name}]")
    except ServiceConfigError:
        raise
    except PlacebotError as exc:  # a section of another package: its own error class
        raise ServiceConfigError(f"[{name}] {exc}") from exc


def _is_section(tp: object) -> bool:
    return isinstance(tp, type) and issubclass(tp, ConfigModel)


def _area(name: str, table: object, base_dir: Path | None) -> AreaSettings:
    if not isinstance(table, dict):
        raise ServiceConfigError(f"[areas.{name}] must be a table, got {table!r}")
    unknown = sorted(set(table) - set(_AREA_KEYS))
    if unknown:
        raise ServiceConfigError(
            f"unknown key(s) {choices(unknown)} in [areas.{name}]; valid keys: {choices(_AREA_KEYS)}"
        )
    if "T_base_area" in table:
        if "position_m" in table or "rpy_deg" in table:
            raise ServiceConfigError(f"[areas.{name}] gives both T_base_area and position_m/rpy_deg; give one of them")
        T = table["T_base_area"]
    else:
        T = pose_from_xyz_rpy(
            table.get("position_m", list(DEFAULT_AREA_POSITION_M)), table.get("rpy_deg", [0, 0, 0]), f"areas.{name}"
        )
    shape = table.get("shape", name)
    if isinstance(shape, str) and Path(shape).suffix.lower() in MESH_SUFFIXES and base_dir is not None:
        shape = str(base_dir / Path(shape).expanduser())  # an absolute path stays as it is
    return AreaSettings(name=name, shape=shape, T_base_area=T, pose_source=table.get("pose_source", "config"))


def config_from_dict(d: dict[str, Any], base_dir: Path | None = None, source: str = "a dictionary") -> DaemonConfig:
    """A validated :class:`DaemonConfig` from the tables of a parsed TOML document."""
    # [sim] belongs to the simulated cell (sim_backend/config.py), [viper] and [bumblebee2] to the drivers
    valid = list(SECTIONS) + ["areas", "sim", "viper", "bumblebee2"]
    unknown = sorted(set(d) - set(valid))
    if unknown:
        raise ServiceConfigError(f"unknown section(s) {choices(unknown)} in {source}; valid sections: {choices(valid)}")
    kwargs: dict[str, Any] = {}
    errors: list[str] = []
    for name, cls in SECTIONS.items():
        if name in d:
            try:
                kwargs[name] = _section(cls, name, d[name])
            except ServiceConfigError as exc:
                errors.append(str(exc))
    if errors:  # every bad section, not only the first
        raise ServiceConfigError("; ".join(errors))
    if "security" in kwargs:  # its paths are relative to the file's folder
        kwargs["security"] = kwargs["security"].relative_to(base_dir)
    if "start_joints_deg" not in d.get("planning", {}) and "cell" in kwargs:  # the ready pose, by default
        kwargs["planning"] = kwargs.get("planning", PlanningSettings()).replace(
            start_joints_deg=kwargs["cell"].ready_joints_deg
        )
    if "areas" in d:
        if not isinstance(d["areas"], dict):
            raise ServiceConfigError(f"[areas] must be a table of [areas.NAME] tables, got {d['areas']!r}")
        kwargs["areas"] = tuple(_area(n, t, base_dir) for n, t in d["areas"].items())
    return DaemonConfig(**kwargs, base_dir=base_dir, source=source)


def load_config(path: str | Path | None) -> DaemonConfig:
    """Read and validate the TOML file at ``path``; the built-in defaults for None."""
    if path is None:
        return DaemonConfig()
    p = Path(path)
    doc = read_toml(p, ServiceConfigError)
    try:
        return config_from_dict(doc, p.resolve().parent, str(p))
    except ServiceConfigError as exc:
        raise ServiceConfigError(f"{p}: {exc}") from exc
