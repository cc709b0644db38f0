"""Helpers of the service tests: free loopback ports, Zenoh sessions on loopback, a TOML
configuration, and ``placebot serve`` as a real subprocess watched through a real
sd_notify socket."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import zenoh

from placebot.io.json_payload import dumps, loads


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def session(listen: list[str] | None = None, connect: list[str] | None = None):
    import json

    cfg = zenoh.Config()
    cfg.insert_json5("mode", '"peer"')
    cfg.insert_json5("listen/endpoints", json.dumps(listen or []))
    cfg.insert_json5("connect/endpoints", json.dumps(connect or []))
    cfg.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(cfg)


def toml_config(path: Path, port: int, prefix: str, extra: str = "") -> Path:
    path.write_text(f'[zenoh]\nlisten = ["tcp/127.0.0.1:{port}"]\nprefix = "{prefix}"\n{extra}\n')
    return path


def ask(sess, prefix: str, payload: bytes | dict, timeout_s: float = 30.0) -> dict:
    data = payload if isinstance(payload, bytes) else dumps(payload)
    replies = list(sess.get(f"{prefix}/place", payload=data, timeout=timeout_s))
    assert len(replies) == 1, f"expected exactly one reply, got {len(replies)}"
    return loads(replies[0].ok.payload.to_bytes())


class DaemonProcess:
    """``placebot serve --config CONFIG`` with ``NOTIFY_SOCKET`` bound here."""

    def __init__(self, tmp: Path, config: Path, watchdog_usec: int | None = None) -> None:
        self.sock_path = str(tmp / "notify.sock")
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.sock.bind(self.sock_path)
        self.notifications: list[str] = []
        env = dict(os.environ, NOTIFY_SOCKET=self.sock_path, PYTHONUNBUFFERED="1")
        if watchdog_usec is not None:
            env["WATCHDOG_USEC"] = str(watchdog_usec)
        self.log = open(tmp / "daemon.log", "w+")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "placebot.cli.main", "serve", "--config", str(config)],
            env=env,
            stdout=self.log,
            stderr=subprocess.STDOUT,
        )

    def wait_for(self, field: str, timeout_s: float = 60.0) -> str:
        """Read notifications until one holds ``field`` (e.g. ``READY=1``); return it."""
        deadline = time.monotonic() + timeout_s
        for n in self.notifications:
            if field in n.split("\n"):
                return n
        while time.monotonic() < deadline:
            exited = self.proc.poll() is not None
            self.sock.settimeout(0.01 if exited else 0.2)
            try:
                msg = self.sock.recv(4096).decode()
            except TimeoutError:
                if exited:  # nothing left to read
                    raise AssertionError(f"the daemon exited with {self.proc.returncode}: {self.output()}") from None
                continue
            self.notifications.append(msg)
            if field in msg.split("\n"):
                return msg
        raise AssertionError(f"no {field} within {timeout_s} s: {self.notifications} {self.output()}")

    def output(self) -> str:
        self.log.flush()
        self.log.seek(0)
        return self.log.read()

    def stop(self) -> int:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.sock.close()
        self.log.close()
        return self.proc.returncode
