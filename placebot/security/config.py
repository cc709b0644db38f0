"""The ``[security]`` table: who may talk to the cell, and how they prove it.

Identities: the daemon is ``daemon``, the arm node is its node name (``arm.node``, default
``arm``), a client is ``client_identity`` (default ``operator``). An identity is the common
name of its certificate (mutual TLS, ``certs_dir``) or its user name (``users_file``).

- ``certs_dir`` ("" for none): the folder ``placebot security init --out DIR`` wrote: ``ca.pem`` (the cell's
  CA) and ``IDENTITY.pem`` / ``IDENTITY.key`` per node. Given, every ``tls/`` endpoint runs
  mutual TLS: both sides show a certificate signed by the cell's CA.
- ``users_file`` ("" for none): ``user:password`` lines (Zenoh's user/password authentication, where TLS is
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

from pydantic import field_validator

from placebot.errors import choices
from placebot.security.errors import SecurityError
from placebot.validation.config_model import Bool, ConfigModel, Field, Float, Int, Str

DAEMON_IDENTITY = "daemon"
_ID_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_\-]{0,63}$")


def check_identity(value: object, what: str) -> str:
    if not isinstance(value, str) or not _ID_RE.match(value):
        raise ValueError(f"{what} must be a name of letters, digits, '-' and '_' (1-64), got {value!r}")
    return value


class SecurityConfig(ConfigModel):
    """The ``[security]`` table (module doc). Paths are as given (the loader makes relative
    ones relative to the configuration file's folder: :meth:`relative_to`)."""

    config_error = SecurityError

    certs_dir: Str = ""
    users_file: Str = ""
    acl: Bool = True
    client_identity: Str = "operator"
    clients: tuple[Str, ...] = ("operator",)
    execute_clients: tuple[Str, ...] = ("operator",)
    gossip: Bool = False
    shared_memory: Bool = False
    allow_insecure: Bool = False
    rate_limit_per_s: Float = Field(default=20.0, ge=0)
    rate_burst: Int = Field(default=40, ge=1, le=100000)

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

    def model_post_init(self, _context: Any) -> None:
        extra = sorted(set(self.execute_clients) - set(self.clients))
        if extra:
            raise SecurityError(
                f"security.execute_clients {choices(extra)} are not in security.clients {choices(self.clients)}"
            )
        if DAEMON_IDENTITY in self.clients:
            raise SecurityError(f"security.clients must not name the daemon's identity {DAEMON_IDENTITY!r}")

    @property
    def certs_path(self) -> Path | None:
        """``certs_dir`` as a path; None when empty (no TLS)."""
        return Path(self.certs_dir) if self.certs_dir else None

    @property
    def users_path(self) -> Path | None:
        """``users_file`` as a path; None when empty (no user/password)."""
        return Path(self.users_file) if self.users_file else None

    @property
    def authenticated(self) -> bool:
        """TLS or user/password authentication is configured."""
        return bool(self.certs_dir or self.users_file)

    @property
    def enforced(self) -> bool:
        """Peers authenticate and the generated ACL filters what they may do."""
        return self.authenticated and self.acl

    def relative_to(self, base_dir: Path | None) -> SecurityConfig:
        """Relative ``certs_dir`` and ``users_file`` taken relative to ``base_dir``."""
        if base_dir is None:
            return self
        rel = {
            k: str(base_dir / v)
            for k in ("certs_dir", "users_file")
            if (v := getattr(self, k)) and not Path(v).is_absolute()
        }
        return self.replace(**rel) if rel else self
