"""systemd's notify protocol, spoken directly: newline-separated ``KEY=VALUE`` lines in one
datagram to the AF_UNIX socket named by ``$NOTIFY_SOCKET`` (a path, or ``@name`` for an
abstract socket). Without ``$NOTIFY_SOCKET`` every call is a no-op, so the daemon runs the
same outside systemd.

The watchdog: with ``WatchdogSec=`` systemd sets ``$WATCHDOG_USEC`` (and ``$WATCHDOG_PID``,
the process meant); :class:`WatchdogPinger` sends ``WATCHDOG=1`` every half of it, but only
while its ``healthy()`` says the daemon's main loop is turning, so a wedged daemon is
restarted instead of kept alive by a thread.
"""

from __future__ import annotations

import logging
import os
import socket
import threading
from collections.abc import Callable, Mapping

from placebot.service.errors import NotifyError

log = logging.getLogger(__name__)


def _address(path: str) -> str | bytes:
    if path.startswith("@"):
        return b"\0" + path[1:].encode("utf-8")
    if path.startswith("/"):
        return path
    raise NotifyError(
        f"NOTIFY_SOCKET {path!r} is neither an absolute path nor an abstract socket ('@name'); "
        "accepted: '/run/...' or '@...'"
    )


class Notifier:
    """Sends notifications to ``socket_path`` (default ``$NOTIFY_SOCKET``; none: no-op)."""

    def __init__(self, socket_path: str | None = None, env: Mapping[str, str] | None = None) -> None:
        env = os.environ if env is None else env
        path = socket_path if socket_path is not None else env.get("NOTIFY_SOCKET")
        self.socket_path = path or None
        self._address = _address(path) if path else None
        self._sock: socket.socket | None = None
        self._lock = threading.Lock()

    @property
    def enabled(self) -> bool:
        return self._address is not None

    def notify(self, **fields: object) -> bool:
        """Send ``KEY=VALUE`` lines (``notify(READY=1, STATUS="ok")``); False when disabled or
        the send failed (logged: a notification must never bring the daemon down)."""
        if self._address is None:
            return False
        for k, v in fields.items():
            if "\n" in str(v) or "=" in k:
                raise NotifyError(f"notification field {k}={v!r} must not hold a newline (nor '=' in its name)")
        msg = "\n".join(f"{k}={v}" for k, v in fields.items()).encode("utf-8")
        with self._lock:
            try:
                if self._sock is None:
                    self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM | socket.SOCK_CLOEXEC)
                self._sock.sendto(msg, self._address)
                return True
            except OSError as exc:
                log.warning("sd_notify to %s failed: %s", self.socket_path, exc)
                return False

    def ready(self, status: str | None = None) -> bool:
        return self.notify(READY=1, **({"STATUS": status} if status else {}))

    def status(self, text: str) -> bool:
        return self.notify(STATUS=text)

    def watchdog(self) -> bool:
        return self.notify(WATCHDOG=1)

    def stopping(self, status: str | None = None) -> bool:
        return self.notify(STOPPING=1, **({"STATUS": status} if status else {}))

    def close(self) -> None:
        with self._lock:
            if self._sock is not None:
                self._sock.close()
                self._sock = None


def watchdog_period_s(env: Mapping[str, str] | None = None, pid: int | None = None) -> float | None:
    """Half of ``$WATCHDOG_USEC`` [s] when the watchdog is meant for this process, else None."""
    env = os.environ if env is None else env
    usec = env.get("WATCHDOG_USEC")
    if not usec:
        return None
    wpid = env.get("WATCHDOG_PID")
    if wpid and wpid.strip() != str(pid if pid is not None else os.getpid()):
        return None
    try:
        value = int(usec)
    except ValueError as exc:
        raise NotifyError(f"WATCHDOG_USEC must be a positive integer of microseconds, got {usec!r}") from exc
    if value <= 0:
        raise NotifyError(f"WATCHDOG_USEC must be a positive integer of microseconds, got {usec!r}")
    return value / 1e6 / 2.0


class WatchdogPinger:
    """A thread sending ``WATCHDOG=1`` every ``period_s`` [s] while ``healthy()`` is true."""

    def __init__(self, notifier: Notifier, period_s: float, healthy: Callable[[], bool]) -> None:
        if not period_s > 0:
            raise NotifyError(f"watchdog period must be positive, got {period_s!r} s")
        self._notifier, self._period_s, self._healthy = notifier, float(period_s), healthy
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="placebot-watchdog", daemon=True)
        self.pings = 0
        self.skipped = 0

    def start(self) -> WatchdogPinger:
        self._thread.start()
        return self

    def _run(self) -> None:
        while not self._stop.wait(self._period_s):
            try:
                ok = self._healthy()
            except Exception:  # a health check that raises is a failed one
                log.exception("watchdog health check raised")
                ok = False
            if ok:
                self._notifier.watchdog()
                self.pings += 1
            else:
                self.skipped += 1
                log.warning("daemon loop unhealthy: watchdog ping withheld")

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=self._period_s + 1.0)
