"""What every arm node (the simulated cell, the Viper s850 driver) does the same way on its
Zenoh keys: answer a query exactly once, read a query's payload, tell the stop's reason, and
publish on a wall-clock schedule."""

from __future__ import annotations

import logging
from typing import Any

from placebot.io.json_payload import PayloadError, dumps, loads

log = logging.getLogger(__name__)

__all__ = ["Every", "dumps", "query_payload", "reply", "stop_reason"]


class Every:
    """A wall-clock schedule at ``rate_hz`` [Hz]: :meth:`due` is true once per period."""

    def __init__(self, rate_hz: float) -> None:
        self.period_s = 1.0 / rate_hz
        self._next = -float("inf")

    def due(self, now: float) -> bool:
        """True once per period [s, monotonic ``now``]; a late call does not make up the missed ones."""
        if now < self._next:
            return False
        self._next = max(self._next + self.period_s, now)
        return True


def reply(query: Any, key: str, payload: dict) -> None:
    """Answer ``query`` on ``key`` with ``payload`` as JSON, then drop it (one reply, always)."""
    try:
        query.reply(key, dumps(payload))
    except Exception as exc:  # the session may be closing, the querier gone
        log.error("could not reply on %s: %s", key, exc)
    finally:
        query.drop()


def query_payload(query: Any) -> bytes:
    """A query's payload, ``b""`` when it has none."""
    return query.payload.to_bytes() if query.payload is not None else b""


def stop_reason(sample: Any, key: str) -> str:
    """The ``reason`` of a put on the stop key; any payload stops, even one that is not JSON."""
    try:
        d = loads(sample.payload.to_bytes())
        if isinstance(d, dict) and isinstance(d.get("reason"), str):
            return d["reason"]
    except (PayloadError, AttributeError):
        pass
    return f"stop on {key}"
