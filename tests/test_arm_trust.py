"""Spoofed arm messages against the daemon's arm client (ZenohArm with the Viper s850's joint
trust) and the real simulated cell on loopback: a forged ``done`` (right id, higher seq) and
forged joint states never end a trajectory as success; the arm is stopped. The plausibility
checks themselves (pure)."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest
from arm_backends import current_joints, ruckig, running_node

from placebot.devices.arm import JointState
from placebot.devices.errors import ArmUntrustedError, ExecutionError
from placebot.devices.joint_trust import JointTrust
from placebot.devices.zenoh_arm import ZenohArm
from placebot.io.json_payload import dumps, loads
from placebot.motion.limits import VIPER_S850_JOINT_NAMES
from placebot.service.daemon import arm_trust

NAMES = VIPER_S850_JOINT_NAMES


def _js(t: float, q, v=None, moving=False) -> JointState:
    return JointState(t, NAMES, np.asarray(q, float), np.zeros(6) if v is None else np.asarray(v, float), moving, None)


def test_joint_trust_checks():
    trust = arm_trust()
    q = np.radians([0.0, -90.0, 180.0, 0.0, 90.0, 0.0])
    ok = _js(1.0, q)
    assert trust.check(ok) is None and trust.check(_js(1.005, q + 0.005), ok) is None
    assert trust.check(_js(1.0, [0.0, np.nan, 0, 0, 0, 0])) == "joint state has non-finite values"
    assert trust.check(_js(1.0, q + [0, 0, 0, 0, 0, 100.0])).startswith("joint_6 at ")
    assert "outside its limits" in trust.check(_js(1.0, q + [0, 0, 0, 0, 0, 100.0]))
    assert trust.check(_js(1.0, q, [50.0, 0, 0, 0, 0, 0])).startswith("joint_1 moves at 50.00 rad/s, over its limit")
    assert trust.check(_js(0.9, q), ok) == "joint state stamp 0.900 s goes back from 1.000 s"
    assert trust.check(_js(1.01, q + [0.5, 0, 0, 0, 0, 0]), ok).startswith("joint_1 jumped 28.65 deg in 10 ms")
    other = JointTrust(("a",), np.zeros(1), np.ones(1), np.ones(1))
    assert other.check(ok).startswith("joint names ['joint_1'")


@pytest.fixture(scope="module")
def node(tmp_path_factory):
    with running_node(tmp_path_factory.mktemp("trust"), "trust", sim_lines="realtime_factor = 1.0\n") as n:
        yield n


class Spoofer:
    """Follows the real trajectory status and, once the trajectory executes, publishes ``forge(status)``."""

    def __init__(self, sess, keys, forge_key: str, forge, times: int = 20) -> None:
        self.sess, self.key, self.forge, self.times = sess, forge_key, forge, times
        self.seen: list[dict] = []
        self.sent = threading.Event()
        self.sub = sess.declare_subscriber(keys.trajectory_status, self._on)

    def _on(self, sample) -> None:
        d = loads(sample.payload.to_bytes())
        self.seen.append(d)
        if d["state"] == "executing" and d.get("progress", 0) > 0.1 and not self.sent.is_set():
            self.sent.set()
            threading.Thread(target=self._send, args=(d,), daemon=True).start()

    def _send(self, d: dict) -> None:
        for i in range(self.times):
            self.sess.put(self.key, dumps(self.forge(d, i)))
            time.sleep(0.01)

    def close(self) -> None:
        self.sub.undeclare()


def _run(node, forge_key: str, forge):
    sess, keys, _ = node
    arm = ZenohArm(sess, prefix=keys.prefix, node=keys.node, client_id="trusty", trust=arm_trust())
    spoof = Spoofer(sess, keys, forge_key, forge)
    try:
        assert arm.wait_alive(10.0)
        q0 = current_joints(sess, keys)
        traj = ruckig(q0, q0 + np.radians([40.0, 5.0, -10.0, 20.0, 10.0, 30.0]), speed_scale=0.3)
        t0 = time.monotonic()
        with pytest.raises((ArmUntrustedError, ExecutionError)) as info:
            arm.execute(traj)
        elapsed = time.monotonic() - t0

        def real_ends() -> list[dict]:  # the cell's own terminal status, not the forged ones
            return [d for d in list(spoof.seen) if d["state"] in ("stopped", "done", "failed") and d["seq"] < 10**8]

        deadline = time.monotonic() + 5.0
        while not real_ends() and time.monotonic() < deadline:
            time.sleep(0.01)
        ends = real_ends()
        return info.value, ends, elapsed, traj.duration_s
    finally:
        spoof.close()
        arm.close()


def test_a_forged_done_stops_the_arm_and_fails(node):
    _, keys, _ = node
    err, ends, _, _ = _run(
        node,
        keys.trajectory_status,
        lambda d, i: {**d, "state": "done", "progress": 1.0, "seq": 10**9 + i},
    )
    assert isinstance(err, ArmUntrustedError), err
    assert "was reported done while the arm still moves along it" in str(err)
    assert ends and ends[0]["state"] == "stopped", ends  # the real arm was stopped, not left running


def test_forged_joint_states_stop_the_arm(node):
    _, keys, _ = node
    far = np.radians([0.0, -45.0, 120.0, 0.0, 45.0, 0.0]).tolist()
    err, ends, _, _ = _run(
        node,
        keys.joint_state,
        lambda d, i: {
            "stamp_s": d["stamp_s"] + 0.001 * i,
            "joint_names": list(NAMES),
            "position_rad": far,
            "velocity_rad_s": [0.0] * 6,
            "moving": False,
            "trajectory_id": None,
        },
    )
    assert isinstance(err, ArmUntrustedError), err
    assert "untrusted joint state" in str(err) and ("jumped" in str(err) or "goes back" in str(err))
    assert ends and ends[0]["state"] == "stopped", ends
