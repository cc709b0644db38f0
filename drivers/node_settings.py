"""What a hardware node reads from the daemon's TOML file besides its own table: the key
prefix and where the daemon listens (``[zenoh]``), and the arm node's name (``[arm] node``);
and the Zenoh session it opens there. The daemon validates those tables in full; a node
takes only these keys, so that drivers/ never imports the daemon (``placebot.service``)."""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import zenoh
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from placebot.errors import PlacebotError
from placebot.io.toml_file import read_toml

log = logging.getLogger(__name__)

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"


class NodeConfigError(PlacebotError):
    """A node's configuration file or one of its values is wrong (the message names it)."""


class NodeZenoh(BaseModel):
    """The node's Zenoh session: ``connect`` endpoints (default: where the daemon listens,
    ``zenoh.listen``, a wildcard host read as loopback), ``listen`` endpoints (default none)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    prefix: str = Field(default="placebot", pattern=r"^[A-Za-z0-9_\-]+(/[A-Za-z0-9_\-]+)*$")
    connect: tuple[str, ...] = (DEFAULT_ENDPOINT,)
    listen: tuple[str, ...] = ()
    multicast_scouting: bool = False


def load_tables(path: str | Path | None) -> dict[str, Any]:
    """The TOML document at ``path`` (empty without a path)."""
    return {} if path is None else read_toml(path, NodeConfigError)


def node_zenoh(doc: dict[str, Any]) -> NodeZenoh:
    """The node's session from the daemon's ``[zenoh]`` table (``prefix``, ``listen``,
    ``client.connect`` when given, ``multicast_scouting``)."""
    z = doc.get("zenoh", {})
    connect = doc.get("client", {}).get("connect") or [
        e.replace("/0.0.0.0:", "/127.0.0.1:").replace("/[::]:", "/[::1]:") for e in z.get("listen", [DEFAULT_ENDPOINT])
    ]
    try:
        return NodeZenoh(
            prefix=z.get("prefix", "placebot"),
            connect=tuple(connect),
            multicast_scouting=z.get("multicast_scouting", False),
        )
    except ValidationError as exc:
        raise NodeConfigError(f"the [zenoh] table: {exc.errors()[0]['loc']}: {exc.errors()[0]['msg']}") from exc


def open_session(settings: NodeZenoh) -> Any:
    """A peer session connecting to ``settings.connect``; :class:`NodeConfigError` naming the
    endpoints when Zenoh refuses."""
    cfg = zenoh.Config()
    cfg.insert_json5("mode", '"peer"')
    cfg.insert_json5("connect/endpoints", json.dumps(list(settings.connect)))
    cfg.insert_json5("listen/endpoints", json.dumps(list(settings.listen)))
    cfg.insert_json5("scouting/multicast/enabled", "true" if settings.multicast_scouting else "false")
    try:
        session = zenoh.open(cfg)
    except Exception as exc:
        raise NodeConfigError(f"cannot open a Zenoh session connecting to {list(settings.connect)}: {exc}") from exc
    log.info("zenoh session %s: connect %s", session.zid(), list(settings.connect))
    return session
