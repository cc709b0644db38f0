"""``placebot sim`` as a separate process with real Zenoh sessions on loopback (the test session
listens where the daemon would; the node connects as it would to the daemon): liveliness,
joint state at 100 Hz or more, trajectories (raw and through ``ZenohArm``), busy, the stop,
the gripper (through ``ZenohGripper``), the ground truth, malformed commands and SIGTERM."""

import contextlib
import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from service_harness import free_port, session

from placebot.devices.arm_protocol import ARM_SCHEMAS, ArmKeys
from placebot.devices.trajectory import JointTrajectory
from placebot.devices.zenoh_arm import ZenohArm
from placebot.devices.zenoh_gripper import ZenohGripper
from placebot.geometry.transforms import make_pose, rot_z, validate_pose
from placebot.io.json_payload import dumps, loads
from placebot.motion.ik import InverseKinematics
from placebot.motion.limits_config import MotionLimits
from placebot.motion.robot_model import RobotModel
from placebot.motion.trajectory import joint_trajectory
from placebot.service.planner import GripperStep, PlaceMotion, TrajectoryStep
from placebot.service.stages.execute import execute_stage
from placebot.shapes.registry import get_shape

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
JOINTS = [f"joint_{i}" for i in range(1, 7)]
AREA_XYZ = (0.5, 0.0, 0.0)


class NodeProcess:
    """``placebot sim --config CONFIG`` in a subprocess, its output in a log file."""

    def __init__(self, tmp: Path, config: Path, *extra: str) -> None:
        self.log = open(tmp / f"sim-{time.monotonic_ns()}.log", "w+")
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        argv = [sys.executable, "-m", "placebot.cli.main", "sim", "--config", str(config), *extra]
        self.proc = subprocess.Popen(argv, cwd=REPO, env=env, stdout=self.log, stderr=subprocess.STDOUT)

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


def write_config(path: Path, port: int, prefix: str, sim: str) -> Path:
    path.write_text(
        f'[zenoh]\nlisten = ["tcp/127.0.0.1:{port}"]\nprefix = "{prefix}"\n'
        f'[areas.flat]\nposition_m = {list(AREA_XYZ)}\n[sim]\nobject = "mug"\narea = "flat"\n{sim}\n'
    )
    return path


def tokens(sess, key: str) -> list[str]:
    return [str(r.ok.key_expr) for r in sess.liveliness().get(key, timeout=1.0) if r.ok is not None]


def wait_alive(sess, key: str, node: NodeProcess, timeout_s: float = 60.0) -> None:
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


@contextlib.contextmanager
def running_node(tmp: Path, tag: str, sim_lines: str):
    """A node subprocess on a free port with ``sim_lines`` in its [sim] table; (session, keys,
    process) while it is alive; it must exit 0 when stopped."""
    port, prefix = free_port(), f"{tag}-{os.getpid()}"
    cfg = write_config(tmp / "placebot.toml", port, prefix, sim_lines)
    sess = session(listen=[f"tcp/127.0.0.1:{port}"])
    proc = NodeProcess(tmp, cfg)
    keys = ArmKeys(prefix, "arm")
    try:
        wait_alive(sess, keys.alive, proc)
        yield sess, keys, proc
    finally:
        code = proc.stop()
        sess.close()
    assert code == 0, proc.output()


@pytest.fixture(scope="module")
def node(tmp_path_factory):
    with running_node(
        tmp_path_factory.mktemp("sim"), "simtest", "realtime_factor = 1.0\njoint_state_rate_hz = 200\n"
    ) as n:
        yield n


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
    # sim time runs at wall time (realtime factor 1), to 10 %
    assert (stamps[-1] - stamps[0]) / (t[-1] - t[0]) == pytest.approx(1.0, rel=0.1)
    d = items[-1][1]
    assert d["joint_names"] == JOINTS and d["moving"] is False and d["trajectory_id"] is None
    assert np.allclose(d["position_rad"], np.radians([0, -90, 180, 0, 90, 0]), atol=1e-4)


def test_ground_truth(node):
    sess, keys, _ = node
    truth = ask(sess, keys.sim_ground_truth, b"")
    jsonschema.validate(truth, ARM_SCHEMAS["ground_truth"])
    assert truth["object"] == "mug" and truth["area"] == "flat" and truth["outcome"]["state"] == "held"
    assert np.allclose(validate_pose(truth["T_base_area"])[:3, 3], AREA_XYZ)
    T = validate_pose(truth["T_base_object"])
    assert 0.3 < T[2, 3] < 0.7 and truth["gripper"]["holding"] is True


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
        assert mine[-1]["stamp_s"] - t_exec == pytest.approx(traj.duration_s, abs=0.01)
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


@pytest.fixture
def fast_node(tmp_path):
    """A node of its own, as fast as the machine steps (realtime factor 0)."""
    with running_node(tmp_path, "simfast", "realtime_factor = 0\n") as n:
        yield n


def test_a_place_motion_through_the_daemons_execute_stage(fast_node):
    """The daemon's own execution code (ZenohArm, ZenohGripper, execute_stage) puts the mug
    down on the board, faster than real time; the ground truth judges it stable and preferred."""
    sess, keys, _ = fast_node
    arm = ZenohArm(sess, prefix=keys.prefix, node=keys.node, client_id="placer")
    gripper = ZenohGripper(sess, prefix=keys.prefix, node=keys.node)
    try:
        assert arm.wait_alive(5.0)
        ik = InverseKinematics(RobotModel())
        mug = get_shape("mug", "object")
        T_base_area = make_pose(t=list(AREA_XYZ))
        T_area_object = make_pose(rot_z(np.pi / 2), [0.0, 0.05, 0.001])
        T_place = T_base_area @ T_area_object @ mug.grasp.T_object_tcp
        T_above = T_place.copy()
        T_above[2, 3] += 0.08
        q = arm.joint_state().position_rad
        q_ready = np.radians([0.0, -90.0, 180.0, 0.0, 90.0, 0.0])
        q_above = ik.solve(T_above, q_ready)
        q_place = ik.solve(T_place, q_above)
        steps = (
            TrajectoryStep("home", ruckig(q, q_ready)),
            TrajectoryStep("approach", ruckig(q_ready, q_above)),
            TrajectoryStep("place", ruckig(q_above, q_place)),
            GripperStep("release", "open"),
            TrajectoryStep("retreat", ruckig(q_place, q_above)),
        )
        first = []
        t0 = time.monotonic()
        records = execute_stage(
            arm, gripper, PlaceMotion(steps), cancelled=lambda: False, on_first_sent=lambda: first.append(True)
        )
        assert [r["name"] for r in records] == ["home", "approach", "place", "release", "retreat"] and first == [True]
        motion_s = sum(st.trajectory.duration_s for st in steps if isinstance(st, TrajectoryStep)) + 0.72
        assert time.monotonic() - t0 < motion_s  # faster than real time
        deadline = time.monotonic() + 10.0
        while True:
            truth = ask(sess, keys.sim_ground_truth, b"")
            if truth["outcome"]["state"] == "settled" or time.monotonic() > deadline:
                break
            time.sleep(0.1)
        o = truth["outcome"]
        assert o["state"] == "settled" and o["stable"] is True and o["preferred"] is True, o
        assert o["moved_m"] < 0.01 and o["turned_deg"] < 2.0
        T_rest = validate_pose(truth["T_area_object"])
        assert np.allclose(T_rest[:3, 3], T_area_object[:3, 3], atol=0.005)
    finally:
        arm.close()
        gripper.close_connection()


def test_gripper_commands_and_the_released_object(node):
    sess, keys, _ = node
    states = Collector(sess, keys.gripper_state)
    gripper = ZenohGripper(sess, prefix=keys.prefix, node=keys.node)
    try:
        w = get_shape("mug", "object").grasp.width_m
        st = gripper.close()  # it holds the mug already: the plates are on it
        assert st.holding and st.width_m == pytest.approx(w) and not st.moving
        t0 = time.monotonic()
        st = gripper.open()
        took = time.monotonic() - t0
        assert not st.holding and st.width_m == pytest.approx(0.05) and not st.moving
        assert took == pytest.approx((0.05 - w) / 0.05, abs=0.25)  # 5 cm/s in real time
        truth = ask(sess, keys.sim_ground_truth, b"")
        assert truth["outcome"]["state"] in ("settling", "settled") and truth["gripper"]["holding"] is False
        assert truth["outcome"]["T_base_object_released"] is not None
        st = gripper.close(0.0)  # the mug fell away: nothing to grip
        assert not st.holding and st.width_m == 0.0
        items = states.snapshot()
        for _, d in items[:5]:
            jsonschema.validate(d, ARM_SCHEMAS["gripper_state"])
        t = np.array([rx for rx, _ in items])
        assert np.sum(t >= t[-1] - 1.0) >= 10
        assert gripper.state().width_m == 0.0
        # an operator hands the mug over again, in another of its grasps
        reply = ask(sess, keys.sim_hold, b'{"grasp": "rim-az090"}')
        jsonschema.validate(reply, ARM_SCHEMAS["hold_reply"])
        g = get_shape("mug", "object").grasp_named("rim-az090")
        assert reply == {"grasp": "rim-az090", "width_m": g.width_m}
        truth = ask(sess, keys.sim_ground_truth, b"")
        assert truth["gripper"] == {"width_m": g.width_m, "holding": True, "grasp": "rim-az090"}
        assert truth["outcome"]["state"] == "held"
        deadline = time.monotonic() + 1.0  # the node publishes the new gripper state at once
        while not gripper.state().holding and time.monotonic() < deadline:
            time.sleep(0.01)
        assert gripper.state().holding and gripper.state().width_m == pytest.approx(g.width_m)
        for payload, code, start in (
            (b'{"grasp": "handle"}', "bad_request", "object 'mug' has no grasp 'handle'; valid: "),
            (b'{"grip": "rim"}', "bad_request", 'a hold request must be {"grasp": NAME}'),
            (b"nope", "bad_request", "hold request: "),
        ):
            err = ask(sess, keys.sim_hold, payload)["error"]
            assert err["code"] == code and err["message"].startswith(start), err
            jsonschema.validate({"error": err}, ARM_SCHEMAS["hold_reply"])
    finally:
        gripper.close_connection()
        states.close()


def test_sigterm_during_a_trajectory_stops_and_exits_0(tmp_path):
    port, prefix = free_port(), f"simterm-{os.getpid()}"
    cfg = write_config(tmp_path / "placebot.toml", port, prefix, "realtime_factor = 1.0\n")
    sess = session(listen=[f"tcp/127.0.0.1:{port}"])
    proc = NodeProcess(tmp_path, cfg)
    keys = ArmKeys(prefix, "arm")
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
        sess.close()
    assert code == 0 and "shutting down (SIGTERM)" in out and "simulated cell stopped" in out, out


def test_the_sim_command_picture_and_errors(tmp_path, capsys):
    from placebot.cli.main import main

    png = tmp_path / "cell.png"
    assert main(["sim", "--picture", str(png), "--object", "mug", "--area", "flat"]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and str(png) in capsys.readouterr().out
    assert main(["sim", "--area", "nowhere", "--picture", str(png)]) == 2
    assert "sim.area 'nowhere' is not a configured placing area; configured: 'rack-1'" in capsys.readouterr().err
    assert main(["sim", "--object", "teapot"]) == 2
    assert "SimConfig.object 'teapot' is unknown; valid: 'plate'" in capsys.readouterr().err
    assert main(["sim", "--listen", "bogus"]) == 2
    assert "--listen must be an endpoint like 'tcp/127.0.0.1:7447', got 'bogus'" in capsys.readouterr().err
    assert main(["sim", "--config", str(tmp_path / "none.toml")]) == 2
    assert "none.toml' does not exist" in capsys.readouterr().err
