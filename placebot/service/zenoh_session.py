"""Opening Zenoh sessions from the configuration: the daemon's (listening) and a client's
(connecting to the daemon), both with multicast scouting off unless configured on, and with
the ``[security]`` table's settings (:mod:`placebot.security.zenoh_security`: shared memory
and gossip off by default, mutual TLS, user/password, access control) for the process's
identity."""

from __future__ import annotations

import json
import logging
from typing import Any

import zenoh

from placebot.errors import PlacebotError
from placebot.security.config import DAEMON_IDENTITY, SecurityConfig
from placebot.security.zenoh_security import apply_security
from placebot.service.config import DaemonConfig, ZenohSettings, check_endpoint
from placebot.service.errors import ServiceError

log = logging.getLogger(__name__)


def zenoh_config(
    settings: ZenohSettings,
    security: SecurityConfig | None = None,
    identity: str = DAEMON_IDENTITY,
    arm_node: str = "arm",
) -> zenoh.Config:
    """A ``zenoh.Config`` with the mode, the endpoints and multicast scouting of ``settings``,
    and the security of ``security`` (the defaults when None) for the process ``identity``."""
    cfg = zenoh.Config()
    cfg.insert_json5("mode", json.dumps(settings.mode))
    cfg.insert_json5("listen/endpoints", json.dumps(list(settings.listen)))
    cfg.insert_json5("connect/endpoints", json.dumps(list(settings.connect)))
    cfg.insert_json5("scouting/multicast/enabled", "true" if settings.multicast_scouting else "false")
    apply_security(cfg, security or SecurityConfig(), identity, settings.prefix, arm_node)
    return cfg


def open_session(
    settings: ZenohSettings,
    security: SecurityConfig | None = None,
    identity: str = DAEMON_IDENTITY,
    arm_node: str = "arm",
) -> Any:
    """An open session; raise :class:`ServiceError` naming the endpoints when Zenoh refuses
    (a port in use, an unreachable peer to connect to), or the security setting that is bad."""
    try:
        cfg = zenoh_config(settings, security, identity, arm_node)
    except PlacebotError:
        raise
    except Exception as exc:  # zenoh refused a setting
        raise ServiceError(f"the Zenoh configuration was refused: {exc}") from exc
    try:
        session = zenoh.open(cfg)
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
