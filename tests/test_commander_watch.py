"""The dead-man's switch over real Zenoh sessions on loopback: a lost token and a commander
killed with SIGKILL halt within 200 ms, a lost heartbeat within its timeout (250 ms) and a
little; a healthy commander never halts;
the simulated cell stops a running trajectory when its commander is killed."""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from arm_backends import Collector, ask, current_joints, request, ruckig, sim_process, wait_alive, write_config
from service_harness import free_port, session

from placebot.devices.arm_protocol import ArmKeys
from placebot.devices.commander_watch import HEARTBEAT_TIMEOUT_S, CommanderKeys, CommanderWatch, Heartbeat
from placebot.devices.errors import DeviceError

REPO = Path(__file__).resolve().parents[1]
HALT_LIMIT_S = 0.2
BEAT_LIMIT_S = HEARTBEAT_TIMEOUT_S + 0.1  # the timeout after the last beat, then at most a check and a delay


class Halts:
    """The halt callback: the reasons and the monotonic times it was called."""

    def __init__(self) -> None:
        self.calls: list[tuple[float, str]] = []
        self.event = threading.Event()

    def __call__(self, reason: str) -> None:
        self.calls.append((time.monotonic(), reason))
        self.event.set()

    def wait(self, timeout_s: float) -> float:
        assert self.event.wait(timeout_s), "no halt"
        return self.calls[0][0]


@pytest.fixture
def pair():
    port = free_port()
    a = session(listen=[f"tcp/127.0.0.1:{port}"])
    b = session(connect=[f"tcp/127.0.0.1:{port}"])
    yield a, b
    b.close()
    a.close()


def _wait(pred, timeout_s: float = 5.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not pred():
        assert time.monotonic() < deadline, "condition not met in time"
        time.sleep(0.005)


def test_bad_timeouts_are_refused(pair):
    with pytest.raises(DeviceError, match=r"CommanderWatch.heartbeat_timeout_s must be a positive number of seconds"):
        CommanderWatch(pair[0], "p", lambda r: None, heartbeat_timeout_s=0)
    with pytest.raises(DeviceError, match=r"Heartbeat.period_s must be a positive number of seconds, got nan"):
        Heartbeat(pair[0], "p", period_s=float("nan"))


def test_a_lost_token_halts_at_once_and_a_new_one_rearms(pair):
    node, commander = pair
    prefix = f"cw-token-{os.getpid()}"
    halts = Halts()
    watch = CommanderWatch(node, prefix, halts)
    try:
        assert not watch.commander_present()
        token = commander.liveliness().declare_token(CommanderKeys(prefix).alive)
        _wait(watch.commander_present)
        time.sleep(0.3)
        assert halts.calls == []  # a token alone (no heartbeat yet) is a healthy commander
        t0 = time.monotonic()
        token.undeclare()
        assert halts.wait(2.0) - t0 < HALT_LIMIT_S
        assert halts.calls[0][1] == f"the commander's liveliness token {prefix}/daemon/alive went away"
        assert watch.losses == 1 and not watch.commander_present()
        token = commander.liveliness().declare_token(CommanderKeys(prefix).alive)
        _wait(watch.commander_present)
        halts.event.clear()
        token.undeclare()
        halts.wait(2.0)
        assert watch.losses == 2
    finally:
        watch.close()


def test_a_lost_heartbeat_halts_and_a_steady_one_never_does(pair):
    node, commander = pair
    prefix = f"cw-beat-{os.getpid()}"
    halts = Halts()
    watch = CommanderWatch(node, prefix, halts)
    token = commander.liveliness().declare_token(CommanderKeys(prefix).alive)
    beat = Heartbeat(commander, prefix).start()
    try:
        _wait(lambda: watch.heartbeat_age_s() is not None)
        time.sleep(1.0)
        assert halts.calls == [] and watch.commander_present()
        t0 = time.monotonic()
        beat.close()  # the daemon hangs: its token stays, its heartbeat stops
        t_halt = halts.wait(2.0)
        assert t_halt - t0 < BEAT_LIMIT_S, t_halt - t0
        assert halts.calls[0][1].startswith(f"no heartbeat on {prefix}/daemon/heartbeat for ")
        assert halts.calls[0][1].endswith(" ms (limit 250 ms)")
        time.sleep(0.3)
        assert len(halts.calls) == 1  # once per loss
    finally:
        token.undeclare()
        watch.close()


def test_an_unhealthy_commander_stops_beating(pair):
    node, commander = pair
    prefix = f"cw-sick-{os.getpid()}"
    healthy = threading.Event()
    healthy.set()
    halts = Halts()
    watch = CommanderWatch(node, prefix, halts)
    token = commander.liveliness().declare_token(CommanderKeys(prefix).alive)
    beat = Heartbeat(commander, prefix, healthy=healthy.is_set).start()
    try:
        _wait(lambda: watch.heartbeat_age_s() is not None)
        t0 = time.monotonic()
        healthy.clear()
        assert halts.wait(2.0) - t0 < BEAT_LIMIT_S
    finally:
        token.undeclare()
        beat.close()
        watch.close()


COMMANDER = textwrap.dedent(
    """
    import sys, time, json, zenoh
    from placebot.devices.commander_watch import CommanderKeys, Heartbeat
    cfg = zenoh.Config()
    cfg.insert_json5("mode", '"peer"')
    cfg.insert_json5("listen/endpoints", json.dumps([sys.argv[2]]))
    cfg.insert_json5("scouting/multicast/enabled", "false")
    s = zenoh.open(cfg)
    tok = s.liveliness().declare_token(CommanderKeys(sys.argv[1]).alive)
    hb = Heartbeat(s, sys.argv[1]).start()
    print("ready", flush=True)
    time.sleep(600)
    """
)


class Commander:
    """A daemon stand-in in a subprocess: it listens on ``endpoint``, holds the token and beats."""

    def __init__(self, prefix: str, endpoint: str) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-c", COMMANDER, prefix, endpoint], cwd=REPO, stdout=subprocess.PIPE, text=True
        )
        assert self.proc.stdout.readline().strip() == "ready"

    def kill(self) -> float:
        t = time.monotonic()
        os.kill(self.proc.pid, signal.SIGKILL)
        return t

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()


def test_a_killed_commander_halts_within_200_ms():
    port, prefix = free_port(), f"cw-kill-{os.getpid()}"
    commander = Commander(prefix, f"tcp/127.0.0.1:{port}")
    node = session(connect=[f"tcp/127.0.0.1:{port}"])
    halts = Halts()
    watch = CommanderWatch(node, prefix, halts)
    try:
        _wait(watch.commander_present, 60.0)
        time.sleep(0.3)
        t_kill = commander.kill()
        delay = halts.wait(2.0) - t_kill
        assert delay < HALT_LIMIT_S, delay
    finally:
        watch.close()
        commander.close()
        node.close()


@pytest.mark.slow
def test_the_simulated_cell_stops_when_its_commander_is_killed(tmp_path):
    """The commander listens where the daemon would, this test elsewhere; the cell connects to
    both. A long trajectory runs; SIGKILL of the commander; the cell's status says ``stopped``
    because of the dead-man's switch, its joints come to rest, short of the goal."""
    port, own, prefix = free_port(), free_port(), f"cw-sim-{os.getpid()}"
    endpoint, own_endpoint = f"tcp/127.0.0.1:{port}", f"tcp/127.0.0.1:{own}"
    commander = Commander(prefix, endpoint)
    cfg = write_config(tmp_path / "placebot.toml", port, prefix, "realtime_factor = 1.0\n")
    sess = session(listen=[own_endpoint])
    node = sim_process(tmp_path, cfg, "--connect", endpoint, "--connect", own_endpoint)
    keys = ArmKeys(prefix, "arm")
    try:
        wait_alive(sess, keys.alive, node)
        q0 = current_joints(sess, keys)
        q_goal = q0 + np.radians([60.0, 10.0, -20.0, 30.0, 20.0, 60.0])
        traj = ruckig(q0, q_goal, speed_scale=0.3)
        status, joints = Collector(sess, keys.trajectory_status), Collector(sess, keys.joint_state)
        time.sleep(0.5)  # the cell's watch has seen the commander's heartbeat
        assert ask(sess, keys.trajectory, request("dms", traj))["accepted"] is True
        status.wait_for(lambda d: d["state"] == "executing" and d.get("progress", 0) > 0.2, 20.0)
        t_kill = commander.kill()
        end = status.wait_for(lambda d: d["state"] in ("done", "failed", "stopped"), 5.0)
        assert end["state"] == "stopped", end
        assert "went away" in end["message"] or "no heartbeat" in end["message"], end
        t_end = next(t for t, d in status.snapshot() if d["state"] == "stopped")
        time.sleep(0.2)
        after = [(t - t_kill, d) for t, d in joints.snapshot() if t > t_kill]
        t_rest = next(t for t, d in after if not d["moving"])
        assert np.max(np.abs(np.array(after[-1][1]["position_rad"]) - q_goal)) > 0.1  # it did not go on to the goal
        assert np.allclose(after[-1][1]["velocity_rad_s"], 0.0)
        print(f"kill -> stopped status {t_end - t_kill:.3f} s, -> joints at rest {t_rest:.3f} s")
        assert t_end - t_kill < HALT_LIMIT_S + 0.3, t_end - t_kill  # the halt, then the deceleration ramp
        status.close()
        joints.close()
    finally:
        commander.close()
        node.stop()
        sess.close()
    assert "dead-man's switch" in node.output()
