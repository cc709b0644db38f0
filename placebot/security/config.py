"""The ``[security]`` table: who may talk to the cell, and how they prove it.

Identities: the daemon is ``daemon``, the arm node is its node name (``arm.node``, default
``arm``), a client is ``client_identity`` (default ``operator``). An identity is the common
name of its certificate (mutual TLS, ``certs_dir``) or its user name (``users_file``).

- ``certs_dir``: the folder ``placebot security init --out DIR`` wrote: ``ca.pem`` (the cell's
  CA) and ``IDENTITY.pem`` / ``IDENTITY.key`` per node. Given, every ``tls/`` endpoint runs
  mutual TLS: both sides show a certificate signed by the cell's CA.
- ``users_file``: ``user:password`` lines (Zenoh's user/password authentication, where TLS is
  not wanted); a process logs in as its identity with the password on its line.
- ``acl`` (default true): with TLS or users, Zenoh's access control is generated from the roles
  (:mod:`placebot.security.zenoh_security`): only the daemon may command the arm node and the
  gripper, only the arm node may publish joint state, trajectory status and its liveliness,
  only ``clients`` may query ``place``, and of them only ``execute_clients`` with execute.
- ``gossip`` (default false): Zenoh's gossip scouting, which would hand a peer the locators
  of the others (multicast scouting is ``zenoh.multicast_scouting``, off by default).
- ``shared_memory`` (default false): Zenoh's shared-memory transport; on, every client session
  that sends 3 KB or more costs a 16 MiB pool never given back.
- ``allow_insecure`` (default false): the daemon refuses to listen on an address that is not
  loopback unless it runs TLS and the ACL; true lets it, with a warning at every start.
- ``rate_limit_per_s``, ``rate_burst``: each client identity (or Zenoh session, without
  security) may send ``rate_burst`` place requests at once and ``rate_limit_per_s`` [1/s] on
  average; more get ``rate_limited``. 0 turns the limit off.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from placebot.errors import choices
from placebot.security.errors import SecurityError

DAEMON_IDENTITY = "daemon"
_ID_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_\-]{0,63}$")


def check_identity(value: object, what: str) -> str:
    if not isinstance(value, str) or not _ID_RE.match(value):
        raise ValueError(f"{what} must be a name of letters, digits, '-' and '_' (1-64), got {value!r}")
    return value


class SecurityConfig(BaseModel):
    """The ``[security]`` table (module doc). Paths are as given (the loader makes relative
    ones relative to the configuration file's folder)."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    certs_dir: Path | None = None
    users_file: Path | None = None
    acl: bool = True
    client_identity: str = "operator"
    clients: tuple[str, ...] = ("operator",)
    execute_clients: tuple[str, ...] = ("operator",)
    gossip: bool = False
    shared_memory: bool = False
    allow_insecure: bool = False
    rate_limit_per_s: float = Field(default=20.0, ge=0, allow_inf_nan=False)
    rate_burst: int = Field(default=40, ge=1, le=100000)

    @field_validator("certs_dir", "users_file", mode="before")
    @classmethod
    def _path(cls, v: Any) -> Any:
        if v is None or isinstance(v, Path):
            return v
        if not isinstance(v, str) or not v:
            raise ValueError(f"must be a path (a non-empty string), got {v!r}")
        return Path(v)

    @field_validator("clients", "execute_clients", mode="before")
    @classmethod
    def _names(cls, v: Any) -> Any:
        if not isinstance(v, (list, tuple)):
            raise ValueError(f"must be a list of identities, got {v!r}")
        return tuple(check_identity(x, "an identity") for x in v)

    @field_validator("client_identity", mode="before")
    @classmethod
    def _identity(cls, v: Any) -> Any:
        return check_identity(v, "client_identity")

    @field_validator("rate_limit_per_s", mode="before")
    @classmethod
    def _rate(cls, v: Any) -> Any:
        return float(v) if isinstance(v, int) and not isinstance(v, bool) else v

    def model_post_init(self, _context: Any) -> None:
        extra = sorted(set(self.execute_clients) - set(self.clients))
        if extra:
            raise SecurityError(
                f"security.execute_clients {choices(extra)} are not in security.clients {choices(self.clients)}"
            )
        if DAEMON_IDENTITY in self.clients:
            raise SecurityError(f"security.clients must not name the daemon's identity {DAEMON_IDENTITY!r}")

    @property
    def authenticated(self) -> bool:
        """TLS or user/password authentication is configured."""
        return self.certs_dir is not None or self.users_file is not None

    @property
    def enforced(self) -> bool:
        """Peers authenticate and the generated ACL filters what they may do."""
        return self.authenticated and self.acl

    @classmethod
    def from_table(cls, table: object, base_dir: Path | None = None) -> SecurityConfig:
        """The model of a parsed ``[security]`` table; errors name the key and what it accepts."""
        if not isinstance(table, dict):
            raise SecurityError(f"[security] must be a table, got {table!r}")
        t = {k: list(v) if isinstance(v, list) else v for k, v in table.items()}
        try:
            cfg = cls.model_validate(t)
        except ValidationError as exc:
            raise SecurityError(describe(exc)) from None
        if base_dir is not None:
            rel = {
                k: base_dir / p
                for k in ("certs_dir", "users_file")
                if (p := getattr(cfg, k)) is not None and not p.is_absolute()
            }
            cfg = cfg.model_copy(update=rel)
        return cfg


def describe(exc: ValidationError) -> str:
    """One line per error: ``security.KEY: what is wrong`` (unknown keys list the valid ones)."""
    lines = []
    for e in exc.errors():
        key = ".".join(str(x) for x in e["loc"]) or "(table)"
        if e["type"] == "extra_forbidden":
            lines.append(f"unknown key {key!r} in [security]; valid keys: {choices(SecurityConfig.model_fields)}")
        else:
            msg = e["msg"].removeprefix("Value error, ")
            got = "" if e["type"] == "value_error" else f", got {e.get('input')!r}"
            lines.append(f"security.{key}: {msg}{got}")
    return "; ".join(lines)
