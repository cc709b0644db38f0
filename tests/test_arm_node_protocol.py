"""The arm node's protocol (docs/protocol.md, "The arm node"), one suite over every backend: the
simulated cell (``placebot sim``) and the Viper s850 node (``python -m drivers.viper``) against
the controller emulator, each a separate process on real Zenoh sessions on loopback (the test
session listens where the daemon would and holds the daemon's liveliness token): liveliness,
joint state at 100 Hz or more, trajectories (raw and through ``ZenohArm``), busy, the stop,
malformed and refused requests, malformed gripper commands and SIGTERM."""

import os
import re
import time

import jsonschema
import numpy as np
import pytest
from arm_backends import (
    BACKENDS,
    JOINTS,
    VIPER_TEST_LINK,
    Collector,
    NodeProcess,
    ask,
    current_joints,
    request,
    ruckig,
    running_node,
    sim_process,
    tokens,
    wait_alive,
    write_config,
)
from service_harness import free_port, session

from drivers.viper.emulator_control import EmulatorProcess
from placebot.devices.arm_protocol import ARM_SCHEMAS, ArmKeys
from placebot.devices.zenoh_arm import ZenohArm
from placebot.io.json_payload import dumps

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module", params=BACKENDS)
def node(request, tmp_path_factory):
    """One node per backend for the module: the cell in real time with joint state at 200 Hz,
    the Viper node with the emulator (the controller reports at 125 Hz)."""
    with running_node(
        tmp_path_factory.mktemp(request.param),
        "proto",
        request.param,
        sim_lines="realtime_factor = 1.0\njoint_state_rate_hz = 200\n",
    ) as n:
        yield n


def test_liveliness_and_joint_state_at_100_hz_or_more(node):
    sess, keys, _ = node
    assert tokens(sess, keys.alive) == [keys.alive]
    c = Collector(sess, keys.joint_state)
    time.sleep(1.5)
    items = c.snapshot()
    c.close()
    t = np.array([rx for rx, _ in items])
    in_one_second = int(np.sum(t >= t[-1] - 1.0))
    assert in_one_second >= 100, f"{in_one_second} joint states in the last second"
    for _, d in items[:20]:
        jsonschema.validate(d, ARM_SCHEMAS["joint_state"])
    stamps = np.array([d["stamp_s"] for _, d in items])
    assert np.all(np.diff(stamps) > 0)
    # the node's clock (sim time at realtime factor 1, the controller's clock) runs at wall time, to 10 %
    assert (stamps[-1] - stamps[0]) / (t[-1] - t[0]) == pytest.approx(1.0, rel=0.1)
    d = items[-1][1]
    assert d["joint_names"] == JOINTS and d["moving"] is False and d["trajectory_id"] is None
    assert np.allclose(d["position_rad"], np.radians([0, -90, 180, 0, 90, 0]), atol=1e-4)


def test_a_trajectory_is_accepted_and_done(node):
    sess, keys, _ = node
    q0 = current_joints(sess, keys)
    q1 = q0 + np.radians([20.0, 5.0, -10.0, 15.0, -10.0, 30.0])
    traj = ruckig(q0, q1)
    status, joints = Collector(sess, keys.trajectory_status), Collector(sess, keys.joint_state)
    try:
        reply = ask(sess, keys.trajectory, request("raw-1", traj))
        jsonschema.validate(reply, ARM_SCHEMAS["trajectory_reply"])
        assert reply == {"trajectory_id": "raw-1", "accepted": True}
        status.wait_for(lambda d: d["state"] == "done", traj.duration_s + 5.0)
        time.sleep(0.05)
        mine = [d for _, d in status.snapshot() if d["trajectory_id"] == "raw-1"]
        for d in mine:
            jsonschema.validate(d, ARM_SCHEMAS["trajectory_status"])
        states = [d["state"] for d in mine]
        assert states[0] == "accepted" and states[1] == "executing" and states[-1] == "done"
        assert set(states[1:-1]) == {"executing"} and len(states) >= 4  # progress while moving, >= 10 Hz
        prog = [d["progress"] for d in mine]
        assert prog == sorted(prog) and prog[-1] == 1.0
        # the duration in sim time, and the joint state during and after
        t_exec = next(d["stamp_s"] for d in mine if d["state"] == "executing")
        assert mine[-1]["stamp_s"] - t_exec == pytest.approx(traj.duration_s, abs=node.timing_tolerance_s)
        js = [d for _, d in joints.snapshot()]
        assert any(d["moving"] and d["trajectory_id"] == "raw-1" for d in js)
        last = joints.wait_for(lambda d: not d["moving"] and d["stamp_s"] >= mine[-1]["stamp_s"])
        assert np.abs(np.array(last["position_rad"]) - q1).max() < 1e-3
    finally:
        status.close()
        joints.close()


def test_the_zenoh_arm_client_runs_a_trajectory(node):
    sess, keys, _ = node
    arm = ZenohArm(sess, prefix=keys.prefix, node=keys.node, goal_tolerance_rad=0.001, client_id="client")
    try:
        assert arm.wait_alive(5.0)
        q0 = arm.joint_state().position_rad
        traj = ruckig(q0, q0 - np.radians([20.0, 5.0, -10.0, 15.0, -10.0, 30.0]))
        sent = []
        out = arm.execute(traj, on_sent=sent.append)
        assert out.state == "done" and sent == [out.trajectory_id] and out.trajectory_id.startswith("client-")
        assert out.duration_s == pytest.approx(traj.duration_s, abs=0.3)
        assert np.abs(arm.joint_state().position_rad - traj.position_rad[-1]).max() < 1e-3
    finally:
        arm.close()


def test_busy_and_a_stop_halts_a_trajectory(node):
    sess, keys, _ = node
    q0 = current_joints(sess, keys)
    q1 = q0 + np.radians([60.0, 10.0, -20.0, 30.0, 20.0, 60.0])
    traj = ruckig(q0, q1, speed_scale=0.3)
    assert traj.duration_s > 2.0
    status = Collector(sess, keys.trajectory_status)
    try:
        assert ask(sess, keys.trajectory, request("long", traj))["accepted"] is True
        status.wait_for(lambda d: d["trajectory_id"] == "long" and d["state"] == "executing")
        busy = ask(sess, keys.trajectory, request("second", ruckig(q0, q0 + 0.1)))
        jsonschema.validate(busy, ARM_SCHEMAS["trajectory_reply"])
        assert busy["trajectory_id"] == "second" and busy["error"]["code"] == "busy"
        assert busy["error"]["message"] == "trajectory 'long' is running; send a stop first"
        time.sleep(0.5)
        t_stop = time.monotonic()
        sess.put(keys.stop, dumps({"reason": "test stop"}))
        end = status.wait_for(lambda d: d["trajectory_id"] == "long" and d["state"] in ("done", "failed", "stopped"))
        assert end["state"] == "stopped" and end["message"] == "test stop" and 0.1 < end["progress"] < 0.6
        assert time.monotonic() - t_stop < 1.0  # the stop ramp is well under a second at this speed
        js = Collector(sess, keys.joint_state)
        last = js.wait_for(lambda d: not d["moving"])
        js.close()
        assert np.abs(np.array(last["velocity_rad_s"])).max() < 0.05
        assert np.abs(np.array(last["position_rad"]) - q1).max() > 0.2  # it did not go on to the goal
        sess.put(keys.stop, b"\xff not json")  # any payload stops; idle, it is harmless
        assert tokens(sess, keys.alive) == [keys.alive]
    finally:
        status.close()


def _traj_json(q0, **over) -> dict:
    d = {"joint_names": JOINTS, "time_from_start_s": [0.0, 1.0], "position_rad": [list(q0), list(q0)]}
    return d | over


MALFORMED = [
    (b"not json", None, "bad_request", r"trajectory request: the payload is not JSON"),
    (b"", None, "bad_request", r"the payload is not JSON"),
    (b"[1, 2]", None, "bad_request", r"trajectory request must be a JSON object, got list"),
    ({"trajectory_id": "m1"}, "m1", "bad_request", r"trajectory request misses the field 'trajectory'"),
    ({"trajectory_id": "m2", "trajectory": {}, "colour": 1}, "m2", "bad_request", r"unknown fields 'colour'"),
    ({"trajectory_id": 7, "trajectory": {}}, None, "bad_request", r"field 'trajectory_id' has the wrong type int"),
    (
        {"trajectory_id": "m3", "trajectory": {"joint_names": JOINTS}},
        "m3",
        "bad_trajectory",
        r"trajectory misses time_from_start_s, position_rad",
    ),
    (
        (
            b'{"trajectory_id": "m4", "trajectory": {"joint_names": ["joint_1"], "time_from_start_s": [0], '
            b'"position_rad": [[NaN]]}}'
        ),
        "m4",
        "bad_request",
        r"holds NaN, which is not a finite number",
    ),
]


@pytest.mark.parametrize("payload, tid, code, message", MALFORMED)
def test_malformed_trajectory_requests(node, payload, tid, code, message):
    sess, keys, _ = node
    r = ask(sess, keys.trajectory, payload)
    jsonschema.validate(r, ARM_SCHEMAS["trajectory_reply"])
    assert r["trajectory_id"] == tid and r["error"]["code"] == code
    assert re.search(message, r["error"]["message"]), r["error"]["message"]


def test_trajectories_the_arm_refuses(node):
    sess, keys, _ = node
    q0 = current_joints(sess, keys)
    beyond = q0.copy()
    beyond[4] = np.radians(130.0)
    cases = [
        (_traj_json(q0, joint_names=JOINTS[::-1]), "bad_trajectory", "this arm's are"),
        (_traj_json(q0, time_from_start_s=[1.0, 0.5]), "bad_trajectory", "must start at >= 0 s and increase strictly"),
        (
            _traj_json(q0, position_rad=[list(q0 + [0, 0, 0.01, 0, 0, 0]), list(q0)]),
            "bad_trajectory",
            "first waypoint is 0.0100 rad from the current joints on 'joint_3'; it must be within 0.001 rad",
        ),
        (
            _traj_json(q0, position_rad=[list(q0), list(beyond)], time_from_start_s=[0, 10]),
            "out_of_limits",
            "waypoint 1: joint 'joint_5' = 130.00 deg is outside its limits [-120.00, 120.00] deg",
        ),
        (
            _traj_json(q0, velocity_rad_s=[[9.0] * 6, [0.0] * 6]),
            "out_of_limits",
            "waypoint 0: joint 'joint_1' velocity 515.7 deg/s exceeds its limit 250.0 deg/s",
        ),
    ]
    for traj, code, message in cases:
        r = ask(sess, keys.trajectory, {"trajectory_id": "refused", "trajectory": traj})
        assert r["trajectory_id"] == "refused" and r["error"]["code"] == code and message in r["error"]["message"], r


GRIPPER_MALFORMED = [
    (b"{", "bad_request", "gripper command: the payload is not JSON"),
    ({"command": "squeeze"}, "bad_request", "field 'command' must be one of 'open', 'close', got 'squeeze'"),
    ({"command": "open", "width_m": -0.01}, "bad_request", "field 'width_m' must be a number of metres >= 0 or null"),
    ({"command": "open", "width_m": "wide"}, "bad_request", "got 'wide'"),
    ({"command": "open", "force_n": 3}, "bad_request", "unknown fields 'force_n'; accepted: 'command', 'width_m'"),
    ({"command": "open", "width_m": 0.2}, "out_of_limits", "gripper width_m 0.2 m is outside [0, 0.050] m"),
]


def test_malformed_gripper_commands(node):
    sess, keys, _ = node
    for payload, code, message in GRIPPER_MALFORMED:
        r = ask(sess, keys.gripper_command, payload)
        jsonschema.validate(r, ARM_SCHEMAS["gripper_reply"])
        assert r["error"]["code"] == code and message in r["error"]["message"], r
    assert tokens(sess, keys.alive) == [keys.alive]


@pytest.mark.parametrize("backend", BACKENDS)
def test_sigterm_during_a_trajectory_stops_and_exits_0(tmp_path, backend):
    port, prefix = free_port(), f"term-{backend}-{os.getpid()}"
    sess = session(listen=[f"tcp/127.0.0.1:{port}"])
    commander = sess.liveliness().declare_token(f"{prefix}/daemon/alive")
    emu = None
    if backend == "sim":
        proc = sim_process(tmp_path, write_config(tmp_path / "placebot.toml", port, prefix, "realtime_factor = 1.0\n"))
    else:
        emu = EmulatorProcess()
        viper = f'[viper]\ncontroller_host = "127.0.0.1"\ncontroller_port = {emu.port}\n{VIPER_TEST_LINK}'
        cfg = write_config(tmp_path / "placebot.toml", port, prefix, "", viper)
        proc = NodeProcess(tmp_path, ["-m", "drivers.viper", "--config", str(cfg)])
    keys = ArmKeys(prefix, "arm")
    stopped_line = "simulated cell stopped" if backend == "sim" else "Viper s850 node stopped"
    try:
        wait_alive(sess, keys.alive, proc)
        q0 = current_joints(sess, keys)
        traj = ruckig(q0, q0 + np.radians([60.0, 10.0, -20.0, 30.0, 20.0, 60.0]), speed_scale=0.3)
        status = Collector(sess, keys.trajectory_status)
        assert ask(sess, keys.trajectory, request("term", traj))["accepted"] is True
        status.wait_for(lambda d: d["state"] == "executing")
        proc.proc.terminate()
        end = status.wait_for(lambda d: d["state"] in ("done", "failed", "stopped"))
        assert end["state"] == "stopped" and end["message"] == "the node is shutting down"
        assert proc.proc.wait(timeout=30) == 0
        assert tokens(sess, keys.alive) == []
        status.close()
    finally:
        code = proc.stop()
        out = proc.output()
        commander.undeclare()
        sess.close()
        if emu is not None:
            emu.close()
    assert code == 0 and "shutting down (SIGTERM)" in out and stopped_line in out, out
