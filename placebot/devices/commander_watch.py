"""An arm node's dead-man's switch: halt any motion within 200 ms of losing the commander (the
daemon), and the commander's side of it, the heartbeat.

The daemon holds the liveliness token ``{prefix}/daemon/alive`` and publishes a heartbeat on
``{prefix}/daemon/heartbeat`` every ``heartbeat_period_s`` [s] (:class:`Heartbeat`, from a
thread of its own). An arm node (the simulated cell, the Viper s850 driver) runs a
:class:`CommanderWatch`, which calls its ``halt(reason)`` callback

- at once when the token goes away (a killed daemon: the operating system closes its
  sockets, Zenoh drops the token within milliseconds on loopback), and
- when a heartbeat has been seen and none came for ``heartbeat_timeout_s`` [s] (a hung or
  stopped daemon, a cut link: the token would only go after Zenoh's 10 s lease).

Either is a *loss*; ``halt`` is called once per loss, from a Zenoh thread or the watch's own
thread, and must be quick and thread-safe (the simulated cell's stop takes its lock and
starts a deceleration along the path). The watch is *armed* only once a commander was seen: a
node that nobody commands yet has nothing to halt. The next token or heartbeat re-arms it.

Timing: the watch's thread sleeps until the latest heartbeat would be too old, so a lost
heartbeat is noticed about 1 ms after ``heartbeat_timeout_s`` [s] has passed since the last
one arrived (``check_period_s`` [s] is the poll while no heartbeat has been seen); with the
defaults (50 ms period, 250 ms timeout) a hung daemon is halted about 250 ms after
its last heartbeat, and a killed one as soon as Zenoh sees its sockets close (measured on
loopback: tests/test_commander_watch.py). The timeout is five periods because a loaded
machine delays a thread: this 2-core machine at load 13 showed gaps of 160 ms between
heartbeats sent every 50 ms, none lost.
"""

from __future__ import annotations

import json
import logging
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import zenoh

from placebot.devices.errors import DeviceError

log = logging.getLogger(__name__)

HEARTBEAT_PERIOD_S = 0.05
HEARTBEAT_TIMEOUT_S = 0.25
CHECK_PERIOD_S = 0.1


@dataclass(frozen=True)
class CommanderKeys:
    """The commander's keys: ``{prefix}/daemon/alive`` (liveliness) and ``{prefix}/daemon/heartbeat``."""

    prefix: str = "placebot"

    @property
    def alive(self) -> str:
        return f"{self.prefix}/daemon/alive"

    @property
    def heartbeat(self) -> str:
        return f"{self.prefix}/daemon/heartbeat"


def _check_seconds(owner: str, **values: float) -> None:
    for name, v in values.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise DeviceError(f"{owner}.{name} must be a positive number of seconds, got {v!r}")


class CommanderWatch:
    """Watch the commander under ``prefix`` on an open Zenoh ``session``; call ``halt(reason)``
    once per loss (module doc). :meth:`close` undeclares and ends the thread."""

    def __init__(
        self,
        session: Any,
        prefix: str,
        halt: Callable[[str], None],
        heartbeat_timeout_s: float = HEARTBEAT_TIMEOUT_S,
        check_period_s: float = CHECK_PERIOD_S,
    ) -> None:
        _check_seconds("CommanderWatch", heartbeat_timeout_s=heartbeat_timeout_s, check_period_s=check_period_s)
        self.keys = CommanderKeys(prefix)
        self._halt = halt
        self._timeout_s = float(heartbeat_timeout_s)
        self._check_s = float(check_period_s)
        self._lock = threading.Lock()
        self._armed = False  # a commander was seen since the last loss
        self._alive = False  # its liveliness token is there
        self._beat_rx = -math.inf  # monotonic arrival of the latest heartbeat [s]
        self._beat_seen = False
        self.losses = 0
        """How many times the commander was lost (and ``halt`` called)."""
        self.last_loss_s: float | None = None
        """Monotonic time [s] the latest loss was detected."""
        self._closing = threading.Event()
        self._subs = [
            session.liveliness().declare_subscriber(self.keys.alive, self._on_token, history=True),
            session.declare_subscriber(self.keys.heartbeat, self._on_heartbeat),
        ]
        self._thread = threading.Thread(target=self._loop, name="commander-watch", daemon=True)
        self._thread.start()

    # --- state ----------------------------------------------------------------------------------
    def commander_present(self) -> bool:
        """The commander's token is there (and its heartbeat fresh, once one was seen)."""
        with self._lock:
            fresh = not self._beat_seen or time.monotonic() - self._beat_rx <= self._timeout_s
            return self._alive and fresh

    def heartbeat_age_s(self) -> float | None:
        """How long ago [s] the latest heartbeat arrived; None when none was seen since the last loss."""
        with self._lock:
            return time.monotonic() - self._beat_rx if self._beat_seen else None

    def _lose(self, reason: str) -> None:
        """Under no lock: disarm and halt once."""
        with self._lock:
            if not self._armed:
                return
            self._armed = False
            self._beat_seen = False
            self.losses += 1
            self.last_loss_s = time.monotonic()
        log.warning("dead-man's switch: %s; halting the arm", reason)
        try:
            self._halt(reason)
        except Exception:  # the halt must not kill the watch: the next loss must halt too
            log.exception("dead-man's switch: the halt callback failed")

    # --- Zenoh callbacks --------------------------------------------------------------------------
    def _on_token(self, sample: Any) -> None:
        if sample.kind == zenoh.SampleKind.PUT:
            with self._lock:
                self._alive = self._armed = True
            log.info("commander %s is alive", self.keys.alive)
        else:
            with self._lock:
                self._alive = False
            self._lose(f"the commander's liveliness token {self.keys.alive} went away")

    def _on_heartbeat(self, sample: Any) -> None:
        with self._lock:
            self._beat_rx = time.monotonic()
            self._beat_seen = True
            self._armed = True

    # --- the watch's thread -----------------------------------------------------------------------
    def _loop(self) -> None:
        """Sleep until the latest heartbeat would be too old (at most ``check_period_s`` while no
        heartbeat is due), then check: a few wake-ups a second, not one per check period."""
        wait_s = self._check_s
        while not self._closing.wait(wait_s):
            with self._lock:
                watching = self._armed and self._beat_seen
                age = time.monotonic() - self._beat_rx
            if watching and age > self._timeout_s:
                self._lose(
                    f"no heartbeat on {self.keys.heartbeat} for {age * 1000:.0f} ms "
                    f"(limit {self._timeout_s * 1000:.0f} ms)"
                )
                wait_s = self._check_s
            else:
                wait_s = max(self._timeout_s - age, 0.0) + 0.001 if watching else self._check_s

    def close(self) -> None:
        self._closing.set()
        self._thread.join(timeout=1.0)
        for s in self._subs:
            try:
                s.undeclare()
            except Exception as exc:  # already closed with the session
                log.debug("undeclare: %s", exc)
        self._subs = []


class Heartbeat:
    """The commander's side: put ``{"seq": n, "period_s": p}`` on ``{prefix}/daemon/heartbeat``
    every ``period_s`` [s] from a thread of its own, while ``healthy()`` is true (a daemon whose
    worker is stuck stops beating, and the arm halts)."""

    def __init__(
        self,
        session: Any,
        prefix: str,
        period_s: float = HEARTBEAT_PERIOD_S,
        healthy: Callable[[], bool] | None = None,
    ) -> None:
        _check_seconds("Heartbeat", period_s=period_s)
        self.keys = CommanderKeys(prefix)
        self.period_s = float(period_s)
        self._healthy = healthy
        self._pub = session.declare_publisher(self.keys.heartbeat, congestion_control=zenoh.CongestionControl.DROP)
        self._closing = threading.Event()
        self._seq = 0
        self._thread = threading.Thread(target=self._loop, name="heartbeat", daemon=True)

    def start(self) -> Heartbeat:
        self._thread.start()
        return self

    def _loop(self) -> None:
        next_s = time.monotonic()
        while not self._closing.is_set():
            if self._healthy is None or self._healthy():
                self._seq += 1
                try:
                    self._pub.put(json.dumps({"seq": self._seq, "period_s": self.period_s}).encode())
                except Exception as exc:  # the session may be closing
                    log.debug("heartbeat not published: %s", exc)
            next_s = max(next_s + self.period_s, time.monotonic())
            self._closing.wait(max(0.0, next_s - time.monotonic()))

    def close(self) -> None:
        self._closing.set()
        if self._thread.is_alive():
            self._thread.join(timeout=1.0)
        try:
            self._pub.undeclare()
        except Exception as exc:
            log.debug("undeclare: %s", exc)
