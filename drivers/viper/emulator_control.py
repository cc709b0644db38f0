"""The client of the emulator's control port (``python -m drivers.viper.emulator
--control-port N``): fault injection and state by name, one JSON line each way, and the
emulator as a subprocess for tests and benchmarks."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import time
from typing import Any


class EmulatorProcess:
    """``python -m drivers.viper.emulator`` on free ports; :attr:`port` (the controller's) and
    :meth:`call` for its control port. :meth:`close` terminates it."""

    def __init__(self, *extra: str, log_path: str | None = None) -> None:
        self.log = open(log_path, "w+") if log_path else subprocess.DEVNULL
        argv = [sys.executable, "-u", "-m", "drivers.viper.emulator", "--port", "0", "--control-port", "0", *extra]
        self.proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=self.log, text=True)
        line = self.proc.stdout.readline() if self.proc.stdout else ""
        if not line.startswith("emulator port"):
            self.proc.kill()
            raise RuntimeError(f"the emulator did not start: {line!r}")
        words = line.split()
        self.port, self.control_port = int(words[2]), int(words[4])
        self._sock = socket.create_connection(("127.0.0.1", self.control_port), timeout=10.0)
        self._f = self._sock.makefile("rwb")

    def call(self, cmd: str, **args: Any) -> dict:
        self._f.write(json.dumps({"cmd": cmd, **args}).encode() + b"\n")
        self._f.flush()
        out = json.loads(self._f.readline())
        if not out.get("ok"):
            raise RuntimeError(f"emulator {cmd}: {out.get('error')}")
        return out

    def state(self) -> dict:
        return self.call("state")

    def wait_connected(self, timeout_s: float = 10.0) -> None:
        deadline = time.monotonic() + timeout_s
        while not self.state()["connected"]:
            if time.monotonic() > deadline:
                raise TimeoutError("the node did not connect to the emulator")
            time.sleep(0.02)

    def close(self) -> None:
        try:
            self._f.close()
            self._sock.close()
        finally:
            if self.proc.poll() is None:
                self.proc.terminate()
                try:
                    self.proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    self.proc.kill()
                    self.proc.wait()
