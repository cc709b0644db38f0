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
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from placebot.errors import choices
from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import make_pose, rot_x, rot_y, rot_z, validate_pose
from placebot.io.toml_file import read_toml
from placebot.service.errors import ServiceConfigError
from placebot.shapes.registry import AREA_NAMES, MESH_SUFFIXES, OBJECT_NAMES
from placebot.validation import check_int, check_positive

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
SHIPPED_MODEL = Path(__file__).resolve().parents[1] / "models" / "shared_all.npz"
ENDPOINT_PROTOCOLS: tuple[str, ...] = ("tcp", "udp", "tls", "quic", "ws", "unixsock-stream")
ZENOH_MODES: tuple[str, ...] = ("peer", "client")
DEFAULT_AREA_POSITION_M = (0.5, 0.0, 0.0)
_KEY_RE = re.compile(r"^[A-Za-z0-9_\-]+(/[A-Za-z0-9_\-]+)*$")
_HOSTPORT_RE = re.compile(r"^(\[[0-9a-fA-F:]+\]|[A-Za-z0-9.\-]+):([0-9]{1,5})$")


def _err(obj: object, name: str, what: str, value: object) -> ServiceConfigError:
    return ServiceConfigError(f"{type(obj).__name__}.{name} must be {what}, got {value!r}")


def _check_bool(obj: object, *names: str) -> None:
    for n in names:
        if not isinstance(getattr(obj, n), bool):
            raise _err(obj, n, "true or false", getattr(obj, n))


def _check_str(obj: object, *names: str) -> None:
    for n in names:
        if not isinstance(getattr(obj, n), str):
            raise _err(obj, n, "a string", getattr(obj, n))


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


def _check_endpoints(obj: object, name: str) -> None:
    v = getattr(obj, name)
    if not isinstance(v, tuple):
        raise _err(obj, name, "a list of endpoints", v)
    for i, e in enumerate(v):
        check_endpoint(e, f"{type(obj).__name__}.{name}[{i}]")


@dataclass(frozen=True)
class ZenohSettings:
    """The daemon's Zenoh session: where it listens and connects, and its key prefix."""

    mode: str = "peer"
    listen: tuple[str, ...] = (DEFAULT_ENDPOINT,)
    connect: tuple[str, ...] = ()
    multicast_scouting: bool = False
    prefix: str = "placebot"

    def __post_init__(self) -> None:
        if self.mode not in ZENOH_MODES:
            raise ServiceConfigError(f"ZenohSettings.mode must be one of {choices(ZENOH_MODES)}, got {self.mode!r}")
        _check_endpoints(self, "listen")
        _check_endpoints(self, "connect")
        _check_bool(self, "multicast_scouting")
        check_key_prefix(self.prefix, "ZenohSettings.prefix")


@dataclass(frozen=True)
class ServiceSettings:
    """The request queue and the daemon's own clocks.

    ``queue_size`` requests wait behind the one being served (more get ``busy``);
    ``max_request_bytes`` [bytes] bounds a request's payload; the status is published every
    ``status_period_s`` [s] and on every change; on SIGTERM the request in flight has
    ``shutdown_grace_s`` [s] to finish its stage before it is answered ``shutting_down``.
    """

    queue_size: int = 4
    max_request_bytes: int = 65536
    status_period_s: float = 1.0
    shutdown_grace_s: float = 5.0

    def __post_init__(self) -> None:
        check_int(self, "queue_size", 1, ServiceConfigError, maximum=1000)
        check_int(self, "max_request_bytes", 256, ServiceConfigError, maximum=16 * 1024 * 1024)
        check_positive(
            self, "status_period_s", "shutdown_grace_s", error=ServiceConfigError, what="a positive number of seconds"
        )


@dataclass(frozen=True)
class RankingSettings:
    """The model and the candidates: ``model`` is a file from ``placebot train`` ("" is the
    shipped model); candidates are drawn with ``seed``; a request ranks ``default_top_k``
    unless it asks for up to ``max_top_k``; the scored candidates of up to ``cache_pairs``
    (object, area) pairs are kept, and those of ``preload`` ("object:area") are scored at
    start-up, before the daemon reports ready."""

    model: str = ""
    seed: int = 0
    default_top_k: int = 5
    max_top_k: int = 20
    cache_pairs: int = 16
    preload: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        _check_str(self, "model")
        check_int(self, "seed", 0, ServiceConfigError, maximum=2**32 - 1)
        check_int(self, "max_top_k", 1, ServiceConfigError, maximum=1000)
        check_int(self, "default_top_k", 1, ServiceConfigError, maximum=self.max_top_k)
        check_int(self, "cache_pairs", 1, ServiceConfigError, maximum=1000)
        if not isinstance(self.preload, tuple) or not all(isinstance(p, str) for p in self.preload):
            raise _err(self, "preload", 'a list of "object:area" strings', self.preload)

    def model_path(self, base_dir: Path | None = None) -> Path:
        """The model file: the shipped one for "", else ``model`` (relative to ``base_dir``)."""
        if not self.model:
            return SHIPPED_MODEL
        p = Path(self.model).expanduser()
        return p if p.is_absolute() or base_dir is None else base_dir / p


@dataclass(frozen=True)
class VerifySettings:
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

    default: bool = True
    batch: int = 2
    cache: bool = True
    preload_top_k: int = 10

    def __post_init__(self) -> None:
        _check_bool(self, "default", "cache")
        if (
            isinstance(self.preload_top_k, bool)
            or not isinstance(self.preload_top_k, int)
            or not 0 <= self.preload_top_k <= 20
        ):
            raise _err(self, "preload_top_k", "an integer in [0, 20]", self.preload_top_k)
        if isinstance(self.batch, bool) or not isinstance(self.batch, int) or not 0 <= self.batch <= 100:
            raise _err(self, "batch", "an integer in [0, 100]", self.batch)


@dataclass(frozen=True)
class ArmSettings:
    """The arm node: ``driver`` ``"none"`` (no arm: ``execute`` requests get ``no_arm``) or a
    registered arm type (``"zenoh"``: the node at ``{zenoh.prefix}/{node}``, with its gripper).

    ``joint_state_timeout_s`` [s]: older joint state means a lost arm; ``command_timeout_s``
    [s]: the node must accept a trajectory within it; ``trajectory_margin_s`` [s]: a
    trajectory may run this much past its duration; ``goal_tolerance_rad`` [rad]: a finished
    trajectory ends this close to its last waypoint; ``gripper_timeout_s`` [s]: a gripper
    command must finish within it.
    """

    driver: str = "none"
    node: str = "arm"
    joint_state_timeout_s: float = 0.5
    command_timeout_s: float = 2.0
    trajectory_margin_s: float = 5.0
    goal_tolerance_rad: float = 0.01
    gripper_timeout_s: float = 5.0

    def __post_init__(self) -> None:
        from placebot.devices.registry import device_types

        valid = ("none",) + device_types("arm")
        if self.driver not in valid:
            raise ServiceConfigError(f"ArmSettings.driver must be one of {choices(valid)}, got {self.driver!r}")
        check_key_prefix(self.node, "ArmSettings.node")
        check_positive(
            self,
            "joint_state_timeout_s",
            "command_timeout_s",
            "trajectory_margin_s",
            "gripper_timeout_s",
            error=ServiceConfigError,
            what="a positive number of seconds",
        )
        check_positive(self, "goal_tolerance_rad", error=ServiceConfigError, what="a positive number of radians")


@dataclass(frozen=True)
class PlanningSettings:
    """The place-motion planner: ``"none"`` (``execute`` requests get ``planning_unavailable``),
    a registered planner name, or ``"module:attribute"`` naming a :class:`Planner` factory;
    up to ``max_attempts`` verified placements are tried, best first, before
    ``planning_failed``. A request that plans without executing plans from the arm's joints
    when its node is alive, else from ``start_joints_deg`` [deg] (the ready pose)."""

    planner: str = "viper-s850"
    max_attempts: int = 5
    start_joints_deg: tuple[float, ...] = (0.0, -90.0, 180.0, 0.0, 90.0, 0.0)

    def __post_init__(self) -> None:
        _check_str(self, "planner")
        if not self.planner:
            raise _err(self, "planner", '"none", a planner name or "module:attribute"', self.planner)
        check_int(self, "max_attempts", 1, ServiceConfigError, maximum=100)
        q = self.start_joints_deg
        if (
            not isinstance(q, (list, tuple))
            or len(q) != 6
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in q)
        ):
            raise _err(self, "start_joints_deg", "6 finite joint angles [deg]", q)
        object.__setattr__(self, "start_joints_deg", tuple(float(x) for x in q))


@dataclass(frozen=True)
class ClientSettings:
    """``placebot place``: it connects to ``connect`` (empty: the daemon's ``zenoh.listen``)
    and waits ``timeout_s`` [s] for the reply."""

    connect: tuple[str, ...] = ()
    timeout_s: float = 60.0

    def __post_init__(self) -> None:
        _check_endpoints(self, "connect")
        check_positive(self, "timeout_s", error=ServiceConfigError, what="a positive number of seconds")


@dataclass(frozen=True, eq=False)
class AreaSettings:
    """One placing area the daemon serves: its request name, its shape (a database area name
    or a mesh file) and its pose in the robot's base frame ``T_base_area`` (4,4)."""

    name: str
    shape: str
    T_base_area: np.ndarray

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _KEY_RE.match(self.name) or "/" in self.name:
            raise ServiceConfigError(f"area name must be letters, digits, '-' or '_', got {self.name!r}")
        if not isinstance(self.shape, str) or not self.shape:
            raise ServiceConfigError(f"areas.{self.name}.shape must be an area name or a mesh file, got {self.shape!r}")
        if Path(self.shape).suffix.lower() in MESH_SUFFIXES:
            if not Path(self.shape).is_file():
                raise ServiceConfigError(f"areas.{self.name}.shape: mesh file {self.shape!r} does not exist")
        elif self.shape not in AREA_NAMES:
            raise ServiceConfigError(
                f"areas.{self.name}.shape {self.shape!r} is unknown; valid: {choices(AREA_NAMES)}, "
                f"or a mesh file ({', '.join(MESH_SUFFIXES)})"
            )
        try:
            T = validate_pose(self.T_base_area, f"areas.{self.name}.T_base_area")
        except PoseError as exc:
            raise ServiceConfigError(str(exc)) from exc
        object.__setattr__(self, "T_base_area", T)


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
    for n in AREA_NAMES:
        t, rpy = DEFAULT_AREA_POSES.get(n, (DEFAULT_AREA_POSITION_M, (0.0, 0.0, 0.0)))
        out.append(AreaSettings(name=n, shape=n, T_base_area=pose_from_xyz_rpy(list(t), list(rpy), f"areas.{n}")))
    return tuple(out)


@dataclass(frozen=True, eq=False)
class DaemonConfig:
    """Everything ``placebot serve`` and ``placebot place`` read from the TOML file."""

    zenoh: ZenohSettings = field(default_factory=ZenohSettings)
    service: ServiceSettings = field(default_factory=ServiceSettings)
    ranking: RankingSettings = field(default_factory=RankingSettings)
    verify: VerifySettings = field(default_factory=VerifySettings)
    arm: ArmSettings = field(default_factory=ArmSettings)
    planning: PlanningSettings = field(default_factory=PlanningSettings)
    client: ClientSettings = field(default_factory=ClientSettings)
    areas: tuple[AreaSettings, ...] = field(default_factory=default_areas)
    base_dir: Path | None = None  # the folder of the file, for relative paths
    source: str = "built-in defaults"

    def __post_init__(self) -> None:
        names = [a.name for a in self.areas]
        if not names:
            raise ServiceConfigError("the configuration has no placing areas; add at least one [areas.NAME] table")
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ServiceConfigError(f"areas named twice: {choices(dup)}")
        for p in self.ranking.preload:
            o, sep, a = p.partition(":")
            if not sep or o not in OBJECT_NAMES or a not in names:
                raise ServiceConfigError(
                    f"ranking.preload entry {p!r} must be 'object:area' with an object of "
                    f"{choices(OBJECT_NAMES)} and a configured area of {choices(names)}"
                )
        model = self.ranking.model_path(self.base_dir)
        if not model.is_file():
            raise ServiceConfigError(
                f"ranking.model {str(model)!r} does not exist; give a model file from "
                "'placebot train', or \"\" for the shipped model"
            )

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


_SECTIONS: dict[str, type] = {
    "zenoh": ZenohSettings,
    "service": ServiceSettings,
    "ranking": RankingSettings,
    "verify": VerifySettings,
    "arm": ArmSettings,
    "planning": PlanningSettings,
    "client": ClientSettings,
}
_AREA_KEYS = ("shape", "position_m", "rpy_deg", "T_base_area")


def _section(cls: type, name: str, table: object) -> Any:
    if not isinstance(table, dict):
        raise ServiceConfigError(f"[{name}] must be a table, got {table!r}")
    valid = [f.name for f in fields(cls)]
    unknown = sorted(set(table) - set(valid))
    if unknown:
        raise ServiceConfigError(f"unknown key(s) {choices(unknown)} in [{name}]; valid keys: {choices(valid)}")
    kwargs = {k: tuple(v) if isinstance(v, list) else v for k, v in table.items()}
    return cls(**kwargs)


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
    return AreaSettings(name=name, shape=shape, T_base_area=T)


def config_from_dict(d: dict[str, Any], base_dir: Path | None = None, source: str = "a dictionary") -> DaemonConfig:
    """A validated :class:`DaemonConfig` from the tables of a parsed TOML document."""
    valid = list(_SECTIONS) + ["areas", "sim", "camera", "perception"]  # [sim]: sim_backend/config.py
    # [camera], [perception]: placebot/perception/config.py
    unknown = sorted(set(d) - set(valid))
    if unknown:
        raise ServiceConfigError(f"unknown section(s) {choices(unknown)} in {source}; valid sections: {choices(valid)}")
    kwargs: dict[str, Any] = {name: _section(cls, name, d[name]) for name, cls in _SECTIONS.items() if name in d}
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
