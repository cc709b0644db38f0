"""The Viper s850 node's configuration: the ``[viper]`` table of the daemon's TOML file (with
``[viper.gripper]``, :class:`drivers.viper.gripper_config.GripperIOConfig`), every key with a
safe default. Units are in the names."""

from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from drivers.node_settings import NodeConfigError, NodeZenoh, load_tables, node_zenoh
from drivers.viper.gripper_config import GripperIOConfig


class ViperConfig(BaseModel):
    """The controller link and the node's behaviour.

    ``controller_host``/``controller_port``: where ``placebot_server.v2`` listens.
    ``link_timeout_s``: nothing from the controller for this long is a lost link [s].
    ``heartbeat_period_s``: the node's HEARTBEAT period [s]; ``controller_heartbeat_timeout_s``
    is told to the controller in HELLO: it halts the arm when the PC is silent that long [s].
    ``speed_scale`` in (0, 1]: every trajectory is played this much slower along its path
    (speeds x scale, accelerations x scale^2; 0.1-0.25 for the first runs on a new cell,
    docs/hardware.md: raise ``arm.trajectory_margin_s`` to cover the longer motions). ``require_commander``: refuse motion while the
    daemon's liveliness token is absent (the dead-man's switch halts motion when it goes).
    ``urdf``: the robot description whose limits the controller's may only narrow (default:
    the shipped one)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    node: str = Field(default="arm", pattern=r"^[A-Za-z0-9_\-]+$")
    controller_host: str = "192.168.0.2"
    controller_port: int = Field(default=11050, ge=1, le=65535)
    connect_timeout_s: float = Field(default=2.0, gt=0, le=60)
    link_timeout_s: float = Field(default=0.1, gt=0, le=5)
    heartbeat_period_s: float = Field(default=0.02, gt=0, le=1)
    controller_heartbeat_timeout_s: float = Field(default=0.1, gt=0, le=5)
    reconnect_period_s: float = Field(default=0.5, gt=0, le=60)
    status_rate_hz: float = Field(default=20.0, ge=10.0, le=1000.0)
    gripper_state_rate_hz: float = Field(default=20.0, ge=10.0, le=1000.0)
    speed_scale: float = Field(default=1.0, gt=0, le=1.0)
    require_commander: bool = True
    stop_wait_s: float = Field(default=2.0, gt=0, le=30)
    urdf: str | None = None
    gripper: GripperIOConfig = GripperIOConfig()


def load_viper_config(path: str | Path | None) -> tuple[ViperConfig, NodeZenoh]:
    """The node's configuration and Zenoh session settings from the TOML file at ``path``."""
    doc = load_tables(path)
    table = dict(doc.get("viper", {}))
    table.setdefault("node", doc.get("arm", {}).get("node", "arm"))
    try:
        cfg = ViperConfig.model_validate(table)
    except ValidationError as exc:
        e = exc.errors()[0]
        loc = ".".join(str(x) for x in e["loc"])
        hint = f"; valid keys: {', '.join(ViperConfig.model_fields)}" if e["type"] == "extra_forbidden" else ""
        raise NodeConfigError(f"[viper] {loc}: {e['msg']}{hint}") from exc
    return cfg, node_zenoh(doc)
