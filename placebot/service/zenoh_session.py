"""Opening Zenoh sessions from the configuration: the daemon's (listening) and a client's
(connecting to the daemon), both with multicast scouting off unless configured on."""

from __future__ import annotations

import json
import logging
from typing import Any

import zenoh

from placebot.service.config import DaemonConfig, ZenohSettings, check_endpoint
from placebot.service.errors import ServiceError

log = logging.getLogger(__name__)


def zenoh_config(settings: ZenohSettings) -> zenoh.Config:
    """A ``zenoh.Config`` with the mode, the endpoints and multicast scouting of ``settings``."""
    cfg = zenoh.Config()
    cfg.insert_json5("mode", json.dumps(settings.mode))
    cfg.insert_json5("listen/endpoints", json.dumps(list(settings.listen)))
    cfg.insert_json5("connect/endpoints", json.dumps(list(settings.connect)))
    cfg.insert_json5("scouting/multicast/enabled", "true" if settings.multicast_scouting else "false")
    return cfg


def open_session(settings: ZenohSettings) -> Any:
    """An open session; raise :class:`ServiceError` naming the endpoints when Zenoh refuses
    (a port in use, an unreachable peer to connect to)."""
    try:
        session = zenoh.open(zenoh_config(settings))
    except Exception as exc:  # zenoh.ZError and the like carry the reason in their text
        raise ServiceError(
            f"cannot open a Zenoh session listening on {list(settings.listen)} and connecting to "
            f"{list(settings.connect)}: {exc}"
        ) from exc
    log.info("zenoh session %s: listen %s, connect %s", session.zid(), list(settings.listen), list(settings.connect))
    return session


def client_settings(config: DaemonConfig, connect: list[str] | None = None) -> ZenohSettings:
    """A client's session: no listening, connecting to ``connect``, else ``client.connect``,
    else the daemon's ``zenoh.listen`` (a wildcard host ``0.0.0.0`` read as loopback)."""
    if connect:
        eps = tuple(check_endpoint(e, "--connect") for e in connect)
    elif config.client.connect:
        eps = config.client.connect
    else:
        eps = tuple(e.replace("/0.0.0.0:", "/127.0.0.1:").replace("/[::]:", "/[::1]:") for e in config.zenoh.listen)
    if not eps:
        raise ServiceError("the client has no endpoint to connect to: give --connect, client.connect or zenoh.listen")
    return config.zenoh.replace(mode="peer", listen=(), connect=eps)
