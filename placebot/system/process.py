"""A placebot subprocess (the daemon, the simulated cell) with its log file, a free loopback
port for it, and waiting for its liveliness token.

:class:`PlacebotProcess` is one ``python -m placebot.cli.main ...`` child with its log file;
:func:`wait_token` waits for a node's liveliness token (failing early when the process dies).
"""

from __future__ import annotations

import logging
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from placebot.system.errors import CellProcessError

log = logging.getLogger(__name__)


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class PlacebotProcess:
    """A placebot subprocess (``placebot <args>``) whose output goes to ``log``."""

    def __init__(self, name: str, args: list[str], log_path: Path) -> None:
        self.name, self.log_path = name, Path(log_path)
        self.log = open(self.log_path, "w")  # noqa: SIM115 (closed in stop())
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "placebot.cli.main", *args],
            stdout=self.log,
            stderr=subprocess.STDOUT,
            env=dict(os.environ, PYTHONUNBUFFERED="1"),
        )

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, timeout_s: float = 20.0) -> int:
        """SIGTERM, wait up to ``timeout_s`` [s] (then SIGKILL); the exit code."""
        if self.alive():
            self.proc.send_signal(signal.SIGTERM)
        try:
            code = self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            log.warning("%s did not stop within %.0f s; killing it", self.name, timeout_s)
            self.proc.kill()
            code = self.proc.wait()
        self.log.close()
        return code

    def stop_checked(self, timeout_s: float = 20.0) -> None:
        """:meth:`stop`, raising :class:`CellProcessError` unless it exited 0."""
        code = self.stop(timeout_s)
        if code != 0:
            raise CellProcessError(f"{self.name} exited with code {code}:\n{self.tail()}")

    def tail(self, n: int = 15) -> str:
        """The last ``n`` lines of its log."""
        try:
            return "\n".join(self.log_path.read_text().splitlines()[-n:])
        except OSError:
            return ""


def wait_token(session: Any, key: str, proc: PlacebotProcess, timeout_s: float) -> None:
    """Wait until the liveliness token ``key`` is declared; raise :class:`CellProcessError`
    when ``proc`` exits first or ``timeout_s`` [s] passes."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if not proc.alive():
            raise CellProcessError(
                f"{proc.name} exited with code {proc.proc.returncode} while starting:\n{proc.tail()}"
            )
        if list(session.liveliness().get(key, timeout=1.0)):
            return
        time.sleep(0.1)
    raise CellProcessError(
        f"{proc.name} did not come up within {timeout_s:.0f} s (no liveliness token {key!r}):\n{proc.tail()}"
    )
