"""The daemon's Zenoh keys, all under one prefix (default ``placebot``)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ServiceKeys:
    """``{prefix}/place`` (queryable), ``{prefix}/status`` (published), ``{prefix}/stop``
    (subscribed: any put halts motion), ``{prefix}/daemon/alive`` (liveliness token)."""

    prefix: str = "placebot"

    @property
    def place(self) -> str:
        return f"{self.prefix}/place"

    @property
    def status(self) -> str:
        return f"{self.prefix}/status"

    @property
    def stop(self) -> str:
        return f"{self.prefix}/stop"

    @property
    def alive(self) -> str:
        return f"{self.prefix}/daemon/alive"
