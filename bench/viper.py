"""The Viper s850 node against the controller emulator, with the real cell's defaults
(link timeout 0.1 s, the controller's PC-heartbeat timeout 0.1 s): the goals of issue 12.

    .venv/bin/python bench/viper.py [--stops 10] [--links 5] [--no-save]

The emulator (``python -m drivers.viper.emulator``) and the node (``python -m drivers.viper``)
run as processes of their own; this process holds the daemon's session (and its liveliness
token) and the emulator's control port. Times are CLOCK_MONOTONIC, shared by the processes.

1. joint state rate: joint states received in 3 s while idle, and during a trajectory [Hz].
2. stop latency: a put on ``{prefix}/arm/stop`` during a trajectory, to the STOP frame's
   arrival at the emulator (its receive time), ``--stops`` times [ms].
3. lost link: during a trajectory the emulator goes silent (a cut cable); the time to the
   controller's halt (its PC watchdog), and to the arm at rest, ``--links`` times [ms].
4. tracking: the joint states (the controller's measured joints) during a 40-degree Ruckig
   move against the planned trajectory at the same controller time: the largest error [rad]
   against the daemon's ``arm.goal_tolerance_rad`` (0.01 rad), and at the end.

Writes bench/results/viper.json (unless ``--no-save``) and prints a Markdown table.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests"))

from service_harness import free_port, session  # noqa: E402

from drivers.viper.emulator_control import EmulatorProcess
from placebot.devices.arm_protocol import ArmKeys
from placebot.devices.trajectory import JointTrajectory
from placebot.devices.zenoh_arm import ZenohArm
from placebot.io.atomic import write_json_atomic
from placebot.io.json_payload import dumps, loads
from placebot.motion.limits_config import MotionLimits
from placebot.motion.trajectory import joint_trajectory

JOINTS = tuple(f"joint_{i}" for i in range(1, 7))
READY = np.radians([0.0, -90.0, 180.0, 0.0, 90.0, 0.0])
MOVE = np.radians([40.0, 10.0, -20.0, 30.0, 20.0, 40.0])
GOAL_TOLERANCE_RAD = 0.01


def traj(q0, q1, speed_scale=1.0) -> JointTrajectory:
    s = joint_trajectory(q0, q1, MotionLimits(speed_scale=speed_scale)).sample(500.0)
    return JointTrajectory(JOINTS, s.t, s.q)


class Cell:
    def __init__(self, tmp: Path) -> None:
        self.emu = EmulatorProcess(log_path=str(tmp / "emulator.log"))
        port = free_port()
        self.prefix = f"benchviper-{os.getpid()}"
        cfg = tmp / "placebot.toml"
        cfg.write_text(
            f'[zenoh]\nlisten = ["tcp/127.0.0.1:{port}"]\nprefix = "{self.prefix}"\n'
            f'[viper]\ncontroller_host = "127.0.0.1"\ncontroller_port = {self.emu.port}\n'
        )
        self.sess = session(listen=[f"tcp/127.0.0.1:{port}"])
        self.token = self.sess.liveliness().declare_token(f"{self.prefix}/daemon/alive")
        self.keys = ArmKeys(self.prefix, "arm")
        self.log = open(tmp / "node.log", "w+")
        self.node = subprocess.Popen(
            [sys.executable, "-m", "drivers.viper", "--config", str(cfg)],
            cwd=REPO,
            stdout=self.log,
            stderr=subprocess.STDOUT,
        )
        self.arm = ZenohArm(self.sess, prefix=self.prefix, client_id="bench", command_timeout_s=10.0)
        if not self.arm.wait_alive(180.0):
            raise RuntimeError("the node did not come up")
        self.states: list[tuple[float, dict]] = []
        self.sub = self.sess.declare_subscriber(self.keys.joint_state, self._on_state)

    def _on_state(self, sample) -> None:
        self.states.append((time.monotonic(), loads(sample.payload.to_bytes())))

    def wait_alive(self) -> None:
        if not self.arm.wait_alive(60.0):
            raise RuntimeError("the node did not come back")

    def home(self) -> None:
        self.wait_alive()
        q = self.arm.joint_state().position_rad
        if np.abs(q - READY).max() > 1e-3:
            self.arm.execute(traj(q, READY))

    def start_move(self, speed_scale=0.3) -> JointTrajectory:
        """Home, then start a slow move (returns once the arm accepted it)."""
        self.home()
        q = self.arm.joint_state().position_rad
        t = traj(q, READY + MOVE, speed_scale)
        done = threading.Event()

        def run() -> None:
            try:
                self.arm.execute(t)
            except Exception:
                pass
            done.set()

        sent = threading.Event()
        self._runner = threading.Thread(target=lambda: run(), daemon=True)
        orig = self.arm._run

        def on_run(*a, **k):
            return orig(*a, **k)

        self._runner.start()
        deadline = time.monotonic() + 10
        while not (self.states and self.states[-1][1]["moving"]) and time.monotonic() < deadline:
            time.sleep(0.002)
        sent.set()
        self._done = done
        return t

    def wait_done(self) -> None:
        self._done.wait(30.0)

    def close(self) -> None:
        self.sub.undeclare()
        self.arm.close()
        self.node.terminate()
        self.node.wait(timeout=30)
        self.token.undeclare()
        self.sess.close()
        self.emu.close()
        self.log.close()


def rate(cell: Cell, seconds: float = 3.0) -> float:
    n0 = len(cell.states)
    time.sleep(seconds)
    return (len(cell.states) - n0) / seconds


def stop_latency(cell: Cell) -> float:
    cell.start_move()
    time.sleep(0.3)
    before = len(cell.emu.state()["stop_rx_s"])
    t0 = time.monotonic()
    cell.sess.put(cell.keys.stop, dumps({"reason": "bench"}))
    deadline = time.monotonic() + 5
    while True:
        rx = cell.emu.state()["stop_rx_s"]
        if len(rx) > before:
            break
        if time.monotonic() > deadline:
            cell.wait_done()
            return float("nan")  # the link was down (lost and reconnecting): counted below
        time.sleep(0.002)
    cell.wait_done()
    return (rx[before] - t0) * 1000


def lost_link(cell: Cell) -> tuple[float, float]:
    cell.start_move()
    time.sleep(0.3)
    n_halts = len(cell.emu.state()["halts"])
    t0 = time.monotonic()
    cell.emu.call("go_silent", duration_s=1.0)
    rest = None
    deadline = time.monotonic() + 5
    while rest is None and time.monotonic() < deadline:
        st = cell.emu.state()
        if np.abs(st["qd_deg_s"]).max() < 1e-3 and len(st["halts"]) > n_halts:
            rest = time.monotonic()
        time.sleep(0.002)
    halts = cell.emu.state()["halts"]
    cell.wait_done()
    if len(halts) <= n_halts:
        return float("nan"), float("nan")
    return (halts[n_halts][0] - t0) * 1000, ((rest or np.nan) - t0) * 1000


def tracking(cell: Cell) -> tuple[float, float]:
    """(largest error during the move, error at its end) [rad]; tried up to 3 times when the
    link is lost meanwhile (a loaded machine stalls the processes past the 100 ms timeouts)."""
    for attempt in range(3):
        try:
            return _tracking(cell)
        except Exception as exc:
            print(f"tracking attempt {attempt + 1} failed: {exc}", flush=True)
    return float("nan"), float("nan")


def _tracking(cell: Cell) -> tuple[float, float]:
    cell.home()
    q = cell.arm.joint_state().position_rad
    t = traj(q, READY + MOVE)
    n0 = len(cell.states)
    cell.arm.execute(t)
    time.sleep(0.1)
    states = [d for _, d in cell.states[n0:]]
    moving = [d for d in states if d["moving"]]
    t_start = moving[0]["stamp_s"] - 0.008  # the first moving state is at most one period in
    errs = []
    for d in moving:
        tau = d["stamp_s"] - t_start
        planned = np.array([np.interp(tau, t.time_from_start_s, t.position_rad[:, j]) for j in range(6)])
        errs.append(np.abs(np.array(d["position_rad"]) - planned).max())
    end_err = float(np.abs(np.array(states[-1]["position_rad"]) - t.position_rad[-1]).max())
    return float(np.max(errs)), end_err


def _nulls(x):
    if isinstance(x, dict):
        return {k: _nulls(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_nulls(v) for v in x]
    return None if isinstance(x, float) and x != x else x


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stops", type=int, default=10)
    ap.add_argument("--links", type=int, default=5)
    ap.add_argument("--no-save", action="store_true")
    args = ap.parse_args()
    load = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        cell = Cell(Path(tmp))
        try:
            idle_hz = rate(cell)
            cell.start_move(0.2)
            moving_hz = rate(cell, 2.0)
            cell.wait_done()
            print(f"joint state {idle_hz:.1f} Hz idle, {moving_hz:.1f} Hz moving", flush=True)
            stops = [stop_latency(cell) for _ in range(args.stops)]
            print(f"stops [ms]: {[round(x, 2) for x in stops]}", flush=True)
            links = [lost_link(cell) for _ in range(args.links)]
            print(f"lost links, halt and rest [ms]: {[(round(h, 1), round(r, 1)) for h, r in links]}", flush=True)
            track_max, track_end = tracking(cell)
        finally:
            cell.close()
        node_log = (Path(tmp) / "node.log").read_text()
    losses = node_log.count("controller link lost")
    injected = args.links
    res = {
        "machine": f"{platform.node()} {platform.machine()}, {os.cpu_count()} cores",
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "load_average_at_start": [round(x, 1) for x in load],
        "joint_state_hz": {"idle": round(idle_hz, 1), "moving": round(moving_hz, 1)},
        "stop_ms": {
            "median": round(float(np.nanmedian(stops)), 2),
            "max": round(float(np.nanmax(stops)), 2),
            "all": [round(x, 2) for x in stops],
        },
        "lost_link_halt_ms": {
            "median": round(float(np.median([h for h, _ in links])), 1),
            "max": round(float(np.max([h for h, _ in links])), 1),
        },
        "lost_link_rest_ms": {
            "median": round(float(np.nanmedian([r for _, r in links])), 1),
            "max": round(float(np.nanmax([r for _, r in links])), 1),
        },
        "stops_not_delivered": int(np.sum(np.isnan(stops))),
        "link_losses_in_node_log": losses,
        "link_losses_injected": injected,
        "tracking_rad": {"max": round(track_max, 5), "end": round(track_end, 6), "tolerance": GOAL_TOLERANCE_RAD},
    }
    print("| goal | measured | target |\n|---|---:|---:|")
    print(f"| joint state, idle / moving | {idle_hz:.1f} / {moving_hz:.1f} Hz | >= 100 Hz |")
    print(
        f"| stop to the controller | median {res['stop_ms']['median']} ms, max {res['stop_ms']['max']} ms | <= 20 ms |"
    )
    print(
        f"| lost link to the controller's halt | median {res['lost_link_halt_ms']['median']} ms, max {res['lost_link_halt_ms']['max']} ms | <= 100 ms |"
    )
    print(
        f"| lost link to the arm at rest | median {res['lost_link_rest_ms']['median']} ms, max {res['lost_link_rest_ms']['max']} ms | (deceleration) |"
    )
    print(
        f"| tracking error, during / at the end | {track_max:.5f} / {track_end:.6f} rad | <= {GOAL_TOLERANCE_RAD} rad |"
    )
    print(f"stops not delivered: {res['stops_not_delivered']}; controller link losses: {losses} ({injected} injected)")
    print(res["machine"], res["date"], "load", res["load_average_at_start"])
    if not args.no_save:  # NaN (not measured: the link was down) is written as null
        write_json_atomic(REPO / "bench" / "results" / "viper.json", _nulls(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
