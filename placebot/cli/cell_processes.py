"""The daemon and the simulated cell as subprocesses on loopback Zenoh, for the commands that
run the whole system (``placebot demo``, ``placebot experiment robot``) and the service
benchmark.

:class:`PlacebotProcess` is one ``python -m placebot.cli.main ...`` child with its log file;
:func:`wait_token` waits for a node's liveliness token (failing early when the process dies);
:func:`ground_truth` polls the cell's ``{prefix}/sim/ground_truth`` until the released object
is judged; :func:`ask_place` sends one place request and decodes its one reply.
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

from placebot.errors import PlacebotError

log = logging.getLogger(__name__)


class CellProcessError(PlacebotError):
    """A daemon or cell process did not start, answer or stop as it should."""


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


def ground_truth(session: Any, prefix: str, settle_timeout_s: float) -> dict:
    """The cell's ground truth once the released object is judged (``outcome.state`` is
    ``settled``), or the last one read when ``settle_timeout_s`` [s] passes ({} if none)."""
    from placebot.service.json_payload import loads

    deadline = time.monotonic() + settle_timeout_s
    truth: dict = {}
    while time.monotonic() < deadline:
        replies = list(session.get(f"{prefix}/sim/ground_truth", timeout=5.0))
        if replies and replies[0].ok is not None:
            truth = loads(replies[0].ok.payload.to_bytes())
            if truth.get("outcome", {}).get("state") == "settled":
                return truth
        time.sleep(0.1)
    return truth


def ask_place(
    session: Any, prefix: str, request: dict, timeout_s: float, daemon: PlacebotProcess | None = None
) -> dict:
    """Send ``request`` on ``{prefix}/place`` and return its one decoded reply (a success or an
    error reply); :class:`CellProcessError` when no reply comes within ``timeout_s`` [s]."""
    from placebot.service.json_payload import dumps, loads

    replies = list(session.get(f"{prefix}/place", payload=dumps(request), timeout=timeout_s))
    if len(replies) != 1 or replies[0].ok is None:
        tail = f":\n{daemon.tail()}" if daemon is not None else ""
        raise CellProcessError(f"no reply from the daemon to {request} within {timeout_s:.0f} s{tail}")
    return loads(replies[0].ok.payload.to_bytes())


def hand_over(session: Any, prefix: str, grasp: str, timeout_s: float = 5.0) -> dict:
    """Ask the simulated cell to put the object in the gripper at ``grasp`` (``{prefix}/sim/hold``);
    its reply (``{"grasp", "width_m"}``); :class:`CellProcessError` for an error or no reply."""
    from placebot.service.json_payload import dumps, loads

    replies = list(session.get(f"{prefix}/sim/hold", payload=dumps({"grasp": grasp}), timeout=timeout_s))
    if len(replies) != 1 or replies[0].ok is None:
        raise CellProcessError(f"no reply from the cell to the hand-over in grasp {grasp!r} within {timeout_s:.0f} s")
    reply = loads(replies[0].ok.payload.to_bytes())
    if "error" in reply:
        raise CellProcessError(
            f"the cell refused the hand-over in grasp {grasp!r}: {reply['error']['code']}: {reply['error']['message']}"
        )
    return reply


def place_handing_over(
    session: Any, prefix: str, request: dict, timeout_s: float, daemon: PlacebotProcess | None = None
) -> tuple[dict | None, dict]:
    """Place with the grasp the daemon chooses: a plan-only request (``"grasp": "any"``), the
    object handed over into the cell's gripper in the grasp it names (``{prefix}/sim/hold``),
    then ``request`` with that grasp. (the plan-only reply, the executing reply); when the plan
    fails its error reply is both (nothing moved, nothing was handed over)."""
    plan_req = request | {
        "request_id": f"{request.get('request_id', 'place')}-plan",
        "execute": False,
        "plan": True,
        "grasp": "any",
    }
    planned = ask_place(session, prefix, plan_req, timeout_s, daemon)
    if "error" in planned:
        return planned, planned
    grasp = planned["plan"]["grasp"]
    hand_over(session, prefix, grasp)
    return planned, ask_place(session, prefix, request | {"grasp": grasp}, timeout_s, daemon)
