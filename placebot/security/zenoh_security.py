"""Zenoh's own security from the ``[security]`` table: the settings a session opens with.

:func:`apply_security` sets, on a ``zenoh.Config`` for the process of ``identity``:

- ``transport/shared_memory/enabled`` and ``scouting/gossip/enabled`` (both off by default);
- with ``certs_dir``: mutual TLS on every ``tls/`` endpoint (``transport/link/tls``: the cell's
  CA as the root, the node's certificate and key for listening and connecting, ``enable_mtls``);
  the host name is not checked on connect (``verify_name_on_connect`` false), the peer's
  identity is: its certificate's common name is matched by the access control;
- with ``users_file``: user/password authentication (``transport/auth/usrpwd``), the user
  being the identity;
- with either and ``acl``: ``access_control`` from :func:`acl_config`.

The access control (default deny) knows three roles, by certificate common name and/or user
name: the daemon (everything under the prefix), the arm node (it may publish its joint state,
trajectory status, gripper state and liveliness token, serve its trajectory and gripper
queryables and the simulated cell's ``{prefix}/sim/**``, and subscribe to its stop and the
daemon's token and heartbeat), and each client (it may query ``{prefix}/place`` and its own
``{prefix}/place/by/NAME`` and ``{prefix}/recover/by/NAME``, put on ``{prefix}/stop``, follow
``{prefix}/status`` and the daemon's token). The key a client's request arrives on is thus
bound to its identity, and the daemon answers ``forbidden`` to an execute (or a recover) from
a client not in ``execute_clients`` (:func:`request_identity`).
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

from placebot.security.certs import cert_paths
from placebot.security.config import DAEMON_IDENTITY, SecurityConfig
from placebot.security.errors import SecurityError

log = logging.getLogger(__name__)

ALL_MESSAGES = (
    "put",
    "delete",
    "declare_subscriber",
    "query",
    "reply",
    "declare_queryable",
    "liveliness_token",
    "liveliness_query",
    "declare_liveliness_subscriber",
)


def read_password(users_file: Path, user: str) -> str:
    """The password of ``user`` in a ``user:password`` file; :class:`SecurityError` otherwise."""
    try:
        lines = users_file.read_text().splitlines()
    except OSError as exc:
        raise SecurityError(f"cannot read security.users_file {users_file}: {exc}") from exc
    for line in lines:
        name, sep, pw = line.partition(":")
        if sep and name == user:
            return pw
    raise SecurityError(f"security.users_file {users_file} has no line for the user {user!r} ('{user}:PASSWORD')")


def _set(cfg: Any, key: str, value: object) -> None:
    cfg.insert_json5(key, json.dumps(value))


def apply_security(cfg: Any, sec: SecurityConfig, identity: str, prefix: str, arm_node: str = "arm") -> None:
    """Set the security of the process ``identity`` on the ``zenoh.Config`` ``cfg`` (module doc)."""
    _set(cfg, "transport/shared_memory/enabled", sec.shared_memory)
    _set(cfg, "scouting/gossip/enabled", sec.gossip)
    if sec.certs_path is not None:
        ca, cert, key = (str(p) for p in cert_paths(sec.certs_path, identity))
        for k, v in (
            ("root_ca_certificate", ca),
            ("listen_certificate", cert),
            ("listen_private_key", key),
            ("connect_certificate", cert),
            ("connect_private_key", key),
            ("enable_mtls", True),
            ("verify_name_on_connect", False),
        ):
            _set(cfg, f"transport/link/tls/{k}", v)
    if sec.users_path is not None:
        _set(cfg, "transport/auth/usrpwd/user", identity)
        _set(cfg, "transport/auth/usrpwd/password", read_password(sec.users_path, identity))
        _set(cfg, "transport/auth/usrpwd/dictionary_file", str(sec.users_path))
    if sec.enforced:
        _set(cfg, "access_control", acl_config(sec, prefix, arm_node))


def _subject(sec: SecurityConfig, sid: str, names: list[str]) -> dict[str, Any]:
    s: dict[str, Any] = {"id": sid}
    if sec.certs_path is not None:
        s["cert_common_names"] = names
    if sec.users_path is not None:
        s["usernames"] = names
    return s


def _rule(rid: str, flow: str, messages: list[str], keys: list[str]) -> dict[str, Any]:
    return {"id": rid, "permission": "allow", "flows": [flow], "messages": messages, "key_exprs": keys}


def acl_config(sec: SecurityConfig, prefix: str, arm_node: str = "arm") -> dict[str, Any]:
    """The ``access_control`` object of every node of the cell (module doc)."""
    p, a = prefix, f"{prefix}/{arm_node}"
    served = [f"{a}/trajectory", f"{a}/gripper/command", f"{p}/sim/**"]
    rules = [
        _rule("daemon", "ingress", list(ALL_MESSAGES), [f"{p}/**"]),
        _rule("daemon-out", "egress", list(ALL_MESSAGES), [f"{p}/**"]),
        _rule("arm-put", "ingress", ["put"], [f"{a}/joint_state", f"{a}/trajectory/status", f"{a}/gripper/state"]),
        _rule("arm-token", "ingress", ["liveliness_token"], [f"{a}/alive"]),
        _rule("arm-serve", "ingress", ["declare_queryable", "reply"], served),
        _rule("arm-listen", "ingress", ["declare_subscriber"], [f"{a}/stop", f"{p}/daemon/heartbeat"]),
        _rule("arm-watch", "ingress", ["declare_liveliness_subscriber", "liveliness_query"], [f"{p}/daemon/alive"]),
        _rule("arm-out", "egress", list(ALL_MESSAGES), [f"{p}/**"]),
        _rule("client-query", "ingress", ["query"], [f"{p}/place"]),
        _rule("client-stop", "ingress", ["put"], [f"{p}/stop"]),
        _rule("client-status", "ingress", ["declare_subscriber"], [f"{p}/status"]),
        _rule("client-watch", "ingress", ["declare_liveliness_subscriber", "liveliness_query"], [f"{p}/daemon/alive"]),
        _rule(
            "client-out-serve",
            "egress",
            ["declare_queryable", "reply"],
            [f"{p}/place", f"{p}/place/by/*", f"{p}/recover/by/*"],
        ),
        _rule("client-out-status", "egress", ["put"], [f"{p}/status"]),
        _rule("client-out-token", "egress", ["liveliness_token"], [f"{p}/daemon/alive"]),
    ]
    subjects = [
        _subject(sec, "daemon", [DAEMON_IDENTITY]),
        _subject(sec, "arm", [arm_node]),
        _subject(sec, "clients", list(sec.clients)),
    ]
    policies = [
        {"id": "daemon", "rules": ["daemon", "daemon-out"], "subjects": ["daemon"]},
        {
            "id": "arm",
            "rules": ["arm-put", "arm-token", "arm-serve", "arm-listen", "arm-watch", "arm-out"],
            "subjects": ["arm"],
        },
        {
            "id": "clients",
            "rules": [
                "client-query",
                "client-stop",
                "client-status",
                "client-watch",
                "client-out-serve",
                "client-out-status",
                "client-out-token",
            ],
            "subjects": ["clients"],
        },
    ]
    for c in sec.clients:  # each client's own request keys: the key names who asks
        rid = f"client-own-{c}"
        rules.append(_rule(rid, "ingress", ["query"], [f"{p}/place/by/{c}", f"{p}/recover/by/{c}"]))
        subjects.append(_subject(sec, f"client-{c}", [c]))
        policies.append({"id": rid, "rules": [rid], "subjects": [f"client-{c}"]})
    return {"enabled": True, "default_permission": "deny", "rules": rules, "subjects": subjects, "policies": policies}


def request_identity(key: str, prefix: str, what: str = "place") -> str | None:
    """The client identity a request key names (``{prefix}/place/by/NAME``), None for ``{prefix}/place``."""
    head = f"{prefix}/{what}/by/"
    return key[len(head) :] if key.startswith(head) else None


def _loopback(endpoint: str) -> bool:
    proto, _, addr = endpoint.partition("/")
    if proto == "unixsock-stream":
        return True
    host = addr.split("#", 1)[0].rsplit(":", 1)[0].strip("[]")
    return host in ("localhost", "::1") or host.startswith("127.")


def check_listen(listen: tuple[str, ...] | list[str], sec: SecurityConfig) -> list[str]:
    """Refuse (:class:`SecurityError`) to listen beyond loopback without TLS and the ACL, unless
    ``allow_insecure``; the endpoints that are exposed insecurely (for the warning)."""
    secure = sec.certs_path is not None and sec.acl
    exposed = [e for e in listen if not _loopback(e) and not (secure and e.split("/", 1)[0] in ("tls", "quic"))]
    if exposed and not sec.allow_insecure:
        raise SecurityError(
            f"refusing to listen on {exposed} without TLS and access control: give security.certs_dir "
            "(placebot security init --out DIR) and tls/ endpoints, listen on loopback only, or set "
            "security.allow_insecure = true"
        )
    return exposed
