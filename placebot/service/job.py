"""A place request accepted by the daemon, with the one way to answer it."""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from placebot.service.protocol import PlaceRequest


@dataclass(eq=False)
class Job:
    """``respond(reply)`` sends the reply (over Zenoh, in the daemon); :meth:`reply` makes sure
    it is called exactly once, whichever thread answers first (the worker, a stop, the
    shutdown). ``t_received`` is ``time.perf_counter()`` at arrival; ``stop_generation`` the
    daemon's stop count then (a later stop ends the job)."""

    request: PlaceRequest
    respond: Callable[[dict[str, Any]], None]
    t_received: float
    stop_generation: int = 0
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)
    _replied: bool = field(default=False, repr=False)

    @property
    def request_id(self) -> str:
        return self.request.request_id

    @property
    def replied(self) -> bool:
        with self._lock:
            return self._replied

    def reply(self, payload: dict[str, Any]) -> bool:
        """Send ``payload`` unless a reply was sent already; True when this call sent it."""
        with self._lock:
            if self._replied:
                return False
            self._replied = True
        self.respond(payload)
        return True
