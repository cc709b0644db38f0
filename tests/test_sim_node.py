"""What only the simulated cell does, ``placebot sim`` as a separate process on real Zenoh
sessions on loopback: the ground truth, a whole place motion through the daemon's execute
stage, its gripper and the released object, the hand-over, the ``sim`` command. The arm
node's protocol (joint state, trajectories, stop, refusals, SIGTERM) is the shared suite of
tests/test_arm_node_protocol.py, run over this cell and the Viper node alike."""

import time

import jsonschema
import numpy as np
import pytest
from arm_backends import AREA_XYZ, Collector, ask, ruckig, running_node

from placebot.devices.arm_protocol import ARM_SCHEMAS
from placebot.devices.zenoh_arm import ZenohArm
from placebot.devices.zenoh_gripper import ZenohGripper
from placebot.geometry.transforms import make_pose, rot_z, validate_pose
from placebot.motion.ik import InverseKinematics
from placebot.motion.robot_model import RobotModel
from placebot.service.planner import GripperStep, PlaceMotion, TrajectoryStep
from placebot.service.stages.execute import execute_stage
from placebot.shapes.registry import get_shape

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def node(tmp_path_factory):
    with running_node(
        tmp_path_factory.mktemp("sim"), "simtest", sim_lines="realtime_factor = 1.0\njoint_state_rate_hz = 200\n"
    ) as n:
        yield n


def test_ground_truth(node):
    sess, keys, _ = node
    truth = ask(sess, keys.sim_ground_truth, b"")
    jsonschema.validate(truth, ARM_SCHEMAS["ground_truth"])
    assert truth["object"] == "mug" and truth["area"] == "flat" and truth["outcome"]["state"] == "held"
    assert np.allclose(validate_pose(truth["T_base_area"])[:3, 3], AREA_XYZ)
    T = validate_pose(truth["T_base_object"])
    assert 0.3 < T[2, 3] < 0.7 and truth["gripper"]["holding"] is True


@pytest.fixture
def fast_node(tmp_path):
    """A node of its own, as fast as the machine steps (realtime factor 0)."""
    with running_node(tmp_path, "simfast", sim_lines="realtime_factor = 0\n") as n:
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
