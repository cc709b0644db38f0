"""The arm node's backends for the shared protocol suite (tests/test_arm_node_protocol.py): the
simulated cell (``placebot sim``) and the Viper s850 node (``python -m drivers.viper``) against
the controller emulator, each a real process on a real Zenoh session on loopback; and the
helpers the node tests share (collectors, queries, Ruckig trajectories)."""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from service_harness import free_port, session

from drivers.viper.emulator_control import EmulatorProcess
from placebot.devices.arm_protocol import ArmKeys
from placebot.devices.trajectory import JointTrajectory
from placebot.io.json_payload import dumps, loads
from placebot.motion.limits_config import MotionLimits
from placebot.motion.trajectory import joint_trajectory

REPO = Path(__file__).resolve().parents[1]
JOINTS = [f"joint_{i}" for i in range(1, 7)]
AREA_XYZ = (0.5, 0.0, 0.0)
BACKENDS = ("sim", "viper")


class NodeProcess:
    """A node command in a subprocess (``argv`` after the interpreter), its output in a log file."""

    def __init__(self, tmp: Path, argv: list[str]) -> None:
        self.log = open(tmp / f"node-{time.monotonic_ns()}.log", "w+")
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.proc = subprocess.Popen(
            [sys.executable, *argv], cwd=REPO, env=env, stdout=self.log, stderr=subprocess.STDOUT
        )

    def output(self) -> str:
        if self.log.closed:
            return self.final_output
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
        if not self.log.closed:
            self.final_output = self.output()
            self.log.close()
        return self.proc.returncode


def sim_process(tmp: Path, config: Path, *extra: str) -> NodeProcess:
    return NodeProcess(tmp, ["-m", "placebot.cli.main", "sim", "--config", str(config), *extra])


class Collector:
    """Every sample on ``key``, decoded, with its arrival time."""

    def __init__(self, sess, key: str) -> None:
        self.items: list[tuple[float, dict]] = []
        self.lock = threading.Lock()
        self.sub = sess.declare_subscriber(key, self._on)

    def _on(self, sample) -> None:
        d = loads(sample.payload.to_bytes())
        with self.lock:
            self.items.append((time.monotonic(), d))

    def snapshot(self) -> list[tuple[float, dict]]:
        with self.lock:
            return list(self.items)

    def wait_for(self, pred, timeout_s: float = 10.0) -> dict:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for _, d in self.snapshot():
                if pred(d):
                    return d
            time.sleep(0.005)
        raise AssertionError(f"nothing matching within {timeout_s} s; last: {self.snapshot()[-3:]}")

    def close(self) -> None:
        self.sub.undeclare()


def write_config(path: Path, port: int, prefix: str, sim: str, extra: str = "") -> Path:
    path.write_text(
        f'[zenoh]\nlisten = ["tcp/127.0.0.1:{port}"]\nprefix = "{prefix}"\n'
        f'[areas.flat]\nposition_m = {list(AREA_XYZ)}\n[sim]\nobject = "mug"\narea = "flat"\n{sim}\n{extra}\n'
    )
    return path


def tokens(sess, key: str) -> list[str]:
    return [str(r.ok.key_expr) for r in sess.liveliness().get(key, timeout=1.0) if r.ok is not None]


def wait_alive(sess, key: str, node: NodeProcess, timeout_s: float = 180.0) -> None:
    """Wait for the node's token (imports alone took 25 s at the load this shared machine sees)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if node.proc.poll() is not None:
            raise AssertionError(f"the node exited with {node.proc.returncode}: {node.output()}")
        if tokens(sess, key):
            return
        time.sleep(0.05)
    raise AssertionError(f"no liveliness token {key} within {timeout_s} s: {node.output()}")


def ask(sess, key: str, payload, timeout_s: float = 10.0) -> dict:
    data = payload if isinstance(payload, bytes) else dumps(payload)
    replies = list(sess.get(key, payload=data, timeout=timeout_s))
    assert len(replies) == 1, f"expected one reply on {key}, got {len(replies)}"
    return loads(replies[0].ok.payload.to_bytes())


def current_joints(sess, keys: ArmKeys) -> np.ndarray:
    c = Collector(sess, keys.joint_state)
    try:
        return np.array(c.wait_for(lambda d: not d["moving"], 5.0)["position_rad"])
    finally:
        c.close()


def ruckig(q0, q1, speed_scale=1.0) -> JointTrajectory:
    s = joint_trajectory(q0, q1, MotionLimits(speed_scale=speed_scale)).sample(500.0)
    return JointTrajectory(tuple(JOINTS), s.t, s.q)


def request(tid: str, traj: JointTrajectory) -> dict:
    return {"trajectory_id": tid, "trajectory": traj.to_json()}


@dataclass
class RunningNode:
    """A node under test: its backend, the test's session (where the daemon would be), its
    keys, its process, and the emulator behind it (Viper only)."""

    backend: str
    sess: object
    keys: ArmKeys
    proc: NodeProcess
    emulator: EmulatorProcess | None = None
    commander: object = None

    def drop_commander(self) -> None:
        """The daemon goes away: its liveliness token is undeclared."""
        self.commander.undeclare()
        self.commander = None

    def restore_commander(self) -> None:
        if self.commander is None:
            self.commander = self.sess.liveliness().declare_token(f"{self.keys.prefix}/daemon/alive")

    def __iter__(self):  # (sess, keys, proc), as the sim tests unpack it
        return iter((self.sess, self.keys, self.proc))

    @property
    def stopped_line(self) -> str:
        return "simulated cell stopped" if self.backend == "sim" else "Viper s850 node stopped"

    @property
    def timing_tolerance_s(self) -> float:
        """How closely the status stamps follow a trajectory's duration: the sim steps at 1 ms
        [s]; the controller plays 8 ms points and reports every 8 ms, on a loaded machine."""
        return 0.01 if self.backend == "sim" else 0.06


VIPER_TEST_LINK = "link_timeout_s = 2.0\ncontroller_heartbeat_timeout_s = 2.0\n"
"""The link timeouts of the tests [s]: this shared 2-core machine stalls a process for a second
and more at times (load 15 seen); the real cell's defaults (0.1 s) are the benchmark's (bench/viper.py)."""


@contextlib.contextmanager
def running_node(tmp: Path, tag: str, backend: str = "sim", sim_lines: str = "", viper_lines: str = ""):
    """A node of ``backend`` on a free port, with a daemon's liveliness token declared on the
    test's session (the Viper node moves only for a present commander); a
    :class:`RunningNode` while it is alive; it must exit 0 when stopped."""
    port, prefix = free_port(), f"{tag}-{backend}-{os.getpid()}"
    sess = session(listen=[f"tcp/127.0.0.1:{port}"])
    emu = None
    node = None
    try:
        if backend == "sim":
            cfg = write_config(tmp / "placebot.toml", port, prefix, sim_lines)
            proc = sim_process(tmp, cfg)
        else:
            emu = EmulatorProcess(log_path=str(tmp / f"emulator-{time.monotonic_ns()}.log"))
            viper = (
                f'[viper]\ncontroller_host = "127.0.0.1"\ncontroller_port = {emu.port}\n{VIPER_TEST_LINK}{viper_lines}'
            )
            cfg = write_config(tmp / "placebot.toml", port, prefix, sim_lines, viper)
            proc = NodeProcess(tmp, ["-m", "drivers.viper", "--config", str(cfg)])
        keys = ArmKeys(prefix, "arm")
        try:
            node = RunningNode(backend, sess, keys, proc, emu)
            node.restore_commander()
            wait_alive(sess, keys.alive, proc)
            yield node
        finally:
            code = proc.stop()
        assert code == 0, proc.output()
    finally:
        if node is not None and node.commander is not None:
            node.commander.undeclare()
        if emu is not None:
            emu.close()
        sess.close()
