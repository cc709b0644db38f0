"""The Zenoh arm and gripper clients against a test double of the arm node (real Zenoh on
loopback; the arm itself is the hardware we do not have), and the execute stage."""

import itertools
import threading
import time

import numpy as np
import pytest
from arm_node_double import JOINTS, ArmNodeDouble
from service_harness import free_port, session

from placebot.devices import Arm, JointTrajectory, make_device, register_device
from placebot.devices.errors import ArmLostError, DeviceError, ExecutionError, StoppedError, UnknownDeviceError
from placebot.devices.zenoh_arm import ZenohArm
from placebot.devices.zenoh_gripper import ZenohGripper
from placebot.service.errors import RequestError
from placebot.service.planner import GripperStep, PlaceMotion, TrajectoryStep
from placebot.service.stages.execute import execute_stage

_ids = itertools.count()


@pytest.fixture(scope="module")
def sessions():
    port = free_port()
    node = session(listen=[f"tcp/127.0.0.1:{port}"])
    client = session(connect=[f"tcp/127.0.0.1:{port}"])
    yield node, client
    client.close()
    node.close()


@pytest.fixture
def cell(sessions):
    node_s, client_s = sessions
    prefix = f"dev{next(_ids)}"
    node = ArmNodeDouble(node_s, prefix)
    arm = ZenohArm(client_s, prefix=prefix, joint_state_timeout_s=0.2, trajectory_margin_s=1.0)
    gripper = ZenohGripper(client_s, prefix=prefix)
    assert arm.wait_alive(5.0)
    yield node, arm, gripper
    arm.close()
    gripper.close_connection()
    node.close()


def ramp(q0, q1, duration_s=0.3, n=10):
    t = np.linspace(0.0, duration_s, n)
    return JointTrajectory(JOINTS, t, np.linspace(q0, q1, n))


def test_a_trajectory_runs_to_its_end(cell):
    node, arm, _ = cell
    assert arm.joint_names == JOINTS and isinstance(arm, Arm)
    sent = []
    goal = np.full(6, 0.1)
    out = arm.execute(ramp(np.zeros(6), goal), on_sent=sent.append)
    assert out.state == "done" and sent == [out.trajectory_id] == node.trajectories
    assert 0.3 <= out.duration_s < 1.0
    # "done" means the joints are at the last waypoint within goal_tolerance_rad (0.01 rad by
    # default); the joint state read right after it may be the one that showed that, not the last
    assert np.allclose(arm.joint_state().position_rad, goal, rtol=0.0, atol=1e-3)


def test_the_node_refuses_a_trajectory_that_does_not_start_at_the_joints(cell):
    _, arm, _ = cell
    with pytest.raises(
        ExecutionError,
        match=r"the arm node rejected trajectory placebot-[0-9a-f]{8}-1: bad_trajectory: starts 0.5000 rad",
    ):
        arm.execute(ramp(np.full(6, 0.5), np.zeros(6)))
    with pytest.raises(ExecutionError, match=r"the trajectory's joints \['a', 'b'\] are not the arm's"):
        arm.execute(JointTrajectory(("a", "b"), [0.0, 1.0], np.zeros((2, 2))))


def test_cancel_stops_the_arm(cell):
    node, arm, _ = cell
    t0 = time.monotonic()
    with pytest.raises(StoppedError, match="trajectory placebot-[0-9a-f]{8}-1 was stopped by request"):
        arm.execute(ramp(np.zeros(6), np.ones(6), duration_s=5.0), cancelled=lambda: time.monotonic() - t0 > 0.2)
    assert time.monotonic() - t0 < 1.0
    deadline = time.monotonic() + 2
    while node.stops_received == 0 and time.monotonic() < deadline:
        time.sleep(0.01)
    assert node.stops_received == 1
    q = arm.joint_state().position_rad
    assert 0.0 < q[0] < 0.2  # it stopped on the way


def test_a_stop_from_elsewhere_ends_the_trajectory(cell, sessions):
    node, arm, _ = cell
    threading.Timer(0.2, lambda: sessions[1].put(node.keys.stop, b"")).start()
    with pytest.raises(StoppedError, match="was stopped on the arm: stop received"):
        arm.execute(ramp(np.zeros(6), np.ones(6), duration_s=5.0))


def test_a_vanished_node_is_a_lost_arm(cell):
    node, arm, _ = cell
    threading.Timer(0.2, node.drop_token).start()
    with pytest.raises(
        ArmLostError, match="went away during trajectory placebot-[0-9a-f]{8}-1 \\(its liveliness token vanished\\)"
    ):
        arm.execute(ramp(np.zeros(6), np.ones(6), duration_s=5.0))
    assert not arm.is_alive()
    with pytest.raises(ArmLostError, match="is not alive \\(no liveliness token at 'dev\\d+/arm/alive'\\)"):
        arm.execute(ramp(np.zeros(6), np.ones(6)))


def test_silent_joint_state_is_a_lost_arm(cell):
    node, arm, _ = cell
    threading.Timer(0.2, node.publish_state.clear).start()
    with pytest.raises(
        ArmLostError,
        match=r"no joint state from 'dev\d+/arm' for 0\.\d+ s during trajectory placebot-[0-9a-f]{8}-1 \(limit 0.2 s\)",
    ):
        arm.execute(ramp(np.zeros(6), np.ones(6), duration_s=5.0))
    with pytest.raises(ArmLostError, match=r"joint state on 'dev\d+/arm/joint_state' is \d+\.\d+ s old"):
        arm.joint_state()


def test_ending_off_target_fails(cell):
    node, arm, _ = cell
    node.end_offset_rad = 0.05
    with pytest.raises(
        ExecutionError,
        match=r"trajectory placebot-[0-9a-f]{8}-1 ended 0.0500 rad from its last waypoint \(tolerance 0.01 rad\)",
    ):
        arm.execute(ramp(np.zeros(6), np.full(6, 0.1), duration_s=0.1))


def test_gripper(cell):
    _, _, gripper = cell
    st = gripper.close(0.02)
    assert st.width_m == 0.02 and st.holding
    assert gripper.open().width_m == 0.05
    time.sleep(0.05)
    assert gripper.state().width_m == 0.05
    with pytest.raises(DeviceError, match="gripper width must be a number of metres >= 0, got -1"):
        gripper.open(-1)


def test_execute_stage_runs_every_step_and_maps_failures(cell):
    node, arm, gripper = cell
    q1 = np.full(6, 0.05)
    motion = PlaceMotion(
        (
            TrajectoryStep("place", ramp(np.zeros(6), q1, 0.1)),
            GripperStep("release", "open"),
            TrajectoryStep("retreat", ramp(q1, np.zeros(6), 0.1)),
        )
    )
    first = []
    records = execute_stage(arm, gripper, motion, lambda: False, lambda: first.append(time.monotonic()))
    assert [(r["name"], r["kind"]) for r in records] == [
        ("place", "trajectory"),
        ("release", "gripper"),
        ("retreat", "trajectory"),
    ]
    assert len(first) == 1 and records[0]["trajectory_id"] == node.trajectories[0]
    with pytest.raises(RequestError, match="stopped before step 'place'") as e:
        execute_stage(arm, gripper, motion, lambda: True)
    assert e.value.code == "stopped"
    with pytest.raises(RequestError, match="step 'release' needs a gripper and none is configured") as e:
        execute_stage(arm, None, motion, lambda: False)
    assert e.value.code == "execution_failed"
    node.drop_token()
    time.sleep(0.1)
    with pytest.raises(RequestError) as e:
        execute_stage(arm, gripper, motion, lambda: False)
    assert e.value.code == "arm_lost"


def test_registry_and_options(sessions):
    arm = make_device("arm", "zenoh", session=sessions[1], prefix="nobody")
    assert isinstance(arm, ZenohArm) and not arm.wait_alive(0.1)
    with pytest.raises(ArmLostError, match="no joint state received from the arm node on 'nobody/arm/joint_state'"):
        arm.joint_state()
    arm.close()
    with pytest.raises(
        UnknownDeviceError, match="unknown device kind 'lidar'; valid kinds: 'arm', 'gripper', 'camera'"
    ):
        make_device("lidar", "zenoh")
    with pytest.raises(UnknownDeviceError, match="unknown arm type 'ur5'; valid types: 'zenoh'"):
        make_device("arm", "ur5")
    with pytest.raises(UnknownDeviceError, match="str does not implement the arm interface Arm"):
        register_device("arm", "text")(str)
    with pytest.raises(DeviceError, match="ZenohArm.command_timeout_s must be a positive number of seconds, got 0"):
        ZenohArm(sessions[1], command_timeout_s=0)
