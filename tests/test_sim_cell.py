"""The simulated cell in-process (real PyBullet, Pinocchio IK and Ruckig trajectories): tracking,
the trajectory checks, the stop, the gripper holding and releasing the object, the judgement
of where it came to rest, determinism, the [sim] configuration and the picture."""

from pathlib import Path

import cv2
import numpy as np
import pytest

from placebot.devices.trajectory import JointTrajectory
from placebot.geometry.transforms import make_pose, rot_z, validate_pose
from placebot.motion.ik import InverseKinematics
from placebot.motion.limits_config import MotionLimits
from placebot.motion.robot_model import VIPER_S850_READY_Q, RobotModel
from placebot.motion.trajectory import joint_trajectory
from placebot.shapes.registry import get_shape
from sim_backend.cell import SimCell
from sim_backend.config import SimConfig, load_sim_setup, setup_from_dict
from sim_backend.errors import CellError, CommandError, SimConfigError, SimError
from sim_backend.follower import TrajectoryFollower, interpolate
from sim_backend.judge import judge_rest
from sim_backend.pacing import Pacer
from sim_backend.render import render_cell, save_picture

T_BASE_FLAT = make_pose(t=[0.5, 0.0, 0.0])
T_ASIDE = make_pose(t=[0.5, 0.45, 0.0])  # the area off to the side: nothing below the hand


def make_cell(T_base_area=T_BASE_FLAT, **changes) -> SimCell:
    cfg = SimConfig(**({"object": "mug", "area": "flat", "realtime_factor": 0.0} | changes))
    return SimCell(cfg, get_shape(cfg.object, "object"), get_shape("flat", "area"), T_base_area, area_name="flat")


@pytest.fixture
def cell():
    c = make_cell()
    yield c
    c.close()


@pytest.fixture(scope="module")
def ik():
    return InverseKinematics(RobotModel())


def ruckig(q0, q1, with_velocity=False, speed_scale=1.0) -> JointTrajectory:
    s = joint_trajectory(q0, q1, MotionLimits(speed_scale=speed_scale)).sample(500.0)
    names = tuple(f"joint_{i}" for i in range(1, 7))
    return JointTrajectory(names, s.t, s.q, s.qd if with_velocity else None)


def run_to_end(cell: SimCell, max_s: float = 20.0) -> list:
    events = []
    for _ in range(round(max_s / cell.dt)):
        if not cell.moving:
            return events
        events += cell.step().trajectory
    raise AssertionError(f"the trajectory did not end within {max_s} s")


@pytest.mark.parametrize("with_velocity", [False, True])
def test_a_ruckig_trajectory_is_tracked(cell, with_velocity):
    q0 = cell.q.copy()
    q1 = q0 + np.radians([35.0, 12.0, -25.0, 40.0, -30.0, 90.0])
    traj = ruckig(q0, q1, with_velocity)
    cell.start_trajectory("t-1", traj)
    t0 = cell.time_s
    err, events, moving = [], [], []
    while cell.moving:
        events += cell.step().trajectory
        moving.append(cell.joint_state().moving)
        q_ref, _ = interpolate(traj, cell.time_s - t0)
        err.append(np.abs(cell.q - q_ref).max())
    assert [e.state for e in events] == ["executing", "done"]
    assert all(e.trajectory_id == "t-1" for e in events) and events[-1].progress == 1.0
    assert max(err) < 1e-4, f"tracking error {max(err):.2e} rad"
    assert events[-1].stamp_s - t0 == pytest.approx(traj.duration_s, abs=2 * cell.dt)
    assert np.abs(cell.q - q1).max() < 1e-4
    js = cell.joint_state()
    assert not js.moving and js.trajectory_id is None and np.abs(js.velocity_rad_s).max() < 1e-2
    assert moving[:-1] and all(moving[:-1])
    # the held object went with the hand
    grasp = cell.obj.grasp
    assert np.allclose(cell.T_base_object() @ grasp.T_object_tcp, cell.T_base_tcp(), atol=1e-3)
    assert cell.outcome.state == "held"


def test_interpolation_linear_and_hermite():
    names = ("a", "b")
    traj = JointTrajectory(names, [0.0, 1.0, 3.0], [[0.0, 1.0], [1.0, 1.0], [1.0, -1.0]])
    q, qd = interpolate(traj, 0.5)
    assert q.tolist() == [0.5, 1.0] and qd.tolist() == [1.0, 0.0]
    q, qd = interpolate(traj, 2.0)
    assert q.tolist() == [1.0, 0.0] and qd.tolist() == [0.0, -1.0]
    assert interpolate(traj, -1.0)[0].tolist() == [0.0, 1.0] and interpolate(traj, 9.0)[0].tolist() == [1.0, -1.0]
    assert interpolate(traj, 9.0)[1].tolist() == [0.0, 0.0]
    # with velocities: a cubic through the waypoints with their slopes
    h = JointTrajectory(("a",), [0.0, 2.0], [[0.0], [2.0]], [[0.0], [0.0]])
    q, qd = interpolate(h, 1.0)
    assert q[0] == pytest.approx(1.0) and qd[0] == pytest.approx(1.5)
    assert interpolate(h, 0.0)[0][0] == 0.0 and interpolate(h, 2.0)[0][0] == 2.0


def test_trajectories_that_are_refused(cell):
    q0 = cell.q.copy()
    names = cell.joint_names
    with pytest.raises(CommandError, match=r"this arm's are \['joint_1', .*'joint_6'\], in this order") as e:
        cell.start_trajectory("x", JointTrajectory(names[::-1], [0.0, 1.0], [q0[::-1], q0[::-1]]))
    assert e.value.code == "bad_trajectory"
    far = q0 + np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.01])
    with pytest.raises(CommandError, match=r"first waypoint is 0.0100 rad from the current joints on 'joint_6'") as e:
        cell.start_trajectory("x", JointTrajectory(names, [0.0, 1.0], [far, far]))
    assert e.value.code == "bad_trajectory"
    beyond = q0.copy()
    beyond[1] = np.radians(50.0)  # joint 2's upper limit is 45 deg
    with pytest.raises(
        CommandError,
        match=r"waypoint 1: joint 'joint_2' = 50.00 deg is outside its limits "
        r"\[-190.00, 45.00\] deg",
    ) as e:
        cell.start_trajectory("x", JointTrajectory(names, [0.0, 10.0], [q0, beyond]))
    assert e.value.code == "out_of_limits"
    fast = q0 + np.radians([0.0, 0.0, 0.0, 0.0, 0.0, 30.0])
    with pytest.raises(
        CommandError,
        match=r"waypoints 0 to 1: joint 'joint_6' would move at 3000.0 deg/s, above its "
        r"limit 600.0 deg/s",
    ) as e:
        cell.start_trajectory("x", JointTrajectory(names, [0.0, 0.01], [q0, fast]))
    assert e.value.code == "out_of_limits"
    with pytest.raises(CommandError, match=r"waypoint 0: joint 'joint_1' velocity 300.0 deg/s exceeds its limit 250.0"):
        cell.start_trajectory("x", JointTrajectory(names, [0.0, 1.0], [q0, q0], np.radians([[300.0] + [0.0] * 5] * 2)))
    assert not cell.moving
    cell.start_trajectory("ok", ruckig(q0, q0 + 0.2))
    with pytest.raises(CommandError, match=r"trajectory 'ok' is running; send a stop first") as e:
        cell.start_trajectory("again", ruckig(q0, q0 + 0.2))
    assert e.value.code == "busy"
    assert [ev.state for ev in run_to_end(cell)] == ["executing", "done"]


def test_a_stop_halts_along_the_path(cell):
    q0 = cell.q.copy()
    q1 = q0 + np.radians([80.0, 20.0, -40.0, 50.0, 20.0, 100.0])
    traj = ruckig(q0, q1)
    cell.start_trajectory("long", traj)
    t0 = cell.time_s
    cell.run(0.4 * traj.duration_s)
    assert cell.moving
    v_at_stop = np.abs(cell.qd)
    cell.stop("test stop")
    t_stop = cell.time_s
    events = run_to_end(cell)
    assert [e.state for e in events] == ["stopped"] and events[0].message == "test stop"
    assert 0.4 < events[0].progress < 1.0
    # the ramp takes max |qd| / deceleration, and the arm rests on the planned path
    ramp = float(np.max(v_at_stop / MotionLimits().acceleration()))
    assert events[0].stamp_s - t_stop == pytest.approx(ramp, abs=3 * cell.dt)
    on_path = interpolate(traj, events[0].progress * traj.duration_s)[0]
    assert np.abs(cell.q - on_path).max() < 1e-3 and np.abs(cell.q - q1).max() > 0.1
    cell.run(0.1)
    assert np.abs(cell.qd).max() < 1e-3 and np.abs(cell.q - on_path).max() < 1e-3
    assert cell.time_s - t0 < traj.duration_s
    cell.stop("idle")  # harmless
    assert not cell.moving and cell.step().trajectory == []


def test_the_stop_ramp_of_a_follower():
    traj = JointTrajectory(("a",), [0.0, 10.0], [[0.0], [10.0]])  # 1 rad/s
    f = TrajectoryFollower("f", traj, np.array([2.0]))
    for _ in range(100):
        f.advance(0.01)
    f.stop(np.array([1.0]), 0.01, "why")
    steps = 0
    while not f.halted:
        f.advance(0.01)
        steps += 1
    assert steps == 50  # 1 rad/s at 2 rad/s^2: 0.5 s
    assert f.tau_s == pytest.approx(1.0 + 0.25) and f.stop_reason == "why" and not f.finished


def test_a_blocked_arm_fails_with_a_following_error(cell):
    q0 = cell.q.copy()
    into_table = q0 + np.radians([0.0, 90.0, 0.0, 0.0, 0.0, 0.0])  # the hand down into the table
    cell.start_trajectory("crash", ruckig(q0, into_table, speed_scale=0.3))
    events = run_to_end(cell)
    assert events[-1].state == "failed"
    assert "following error" in events[-1].message and "blocked or stalled" in events[-1].message
    assert events[-1].progress < 1.0
    cell.run(0.2)  # it holds where it stopped
    assert np.abs(cell.qd).max() < 0.05


def test_gripper_open_releases_the_object_and_close_on_nothing():
    cell = make_cell(T_ASIDE)
    try:
        z0 = cell.T_base_object()[2, 3]
        g = cell.gripper_state()
        assert g.holding and not g.moving and g.width_m == pytest.approx(cell.obj.grasp.width_m)
        cell.command_gripper("open", None)
        arrived = [e.gripper_arrived for e in cell.run(1.0)]
        assert sum(arrived) == 1
        # the plates move at 5 cm/s from the grasp width to fully open
        t_open = (0.05 - cell.obj.grasp.width_m) / 0.05
        assert arrived.index(True) * cell.dt == pytest.approx(t_open, abs=2 * cell.dt)
        g = cell.gripper_state()
        assert g.width_m == pytest.approx(0.05) and not g.holding and not g.moving
        assert cell.outcome.state in ("settling", "settled") and cell.T_base_object()[2, 3] < z0 - 0.1
        cell.command_gripper("close", None)
        cell.run(1.2)
        g = cell.gripper_state()
        assert g.width_m == 0.0 and not g.holding  # nothing between the plates
    finally:
        cell.close()


def test_gripper_commands_refused(cell):
    with pytest.raises(CommandError, match=r"gripper width_m 0.2 m is outside \[0, 0.050\] m") as e:
        cell.command_gripper("open", 0.2)
    assert e.value.code == "out_of_limits"
    with pytest.raises(CommandError, match=r"gripper command 'squeeze' is unknown; valid: 'open', 'close'"):
        cell.command_gripper("squeeze", None)
    with pytest.raises(CommandError, match=r"gripper width_m must be a number of metres or null, got nan"):
        cell.command_gripper("open", float("nan"))


def place(cell: SimCell, ik: InverseKinematics, T_area_object: np.ndarray) -> None:
    """Approach from 8 cm above, put the object down at T_area_object, open, retreat."""
    T_tcp = cell.T_base_area @ T_area_object @ cell.obj.grasp.T_object_tcp
    above = T_tcp.copy()
    above[2, 3] += 0.08
    for T in (above, T_tcp):
        cell.start_trajectory("move", ruckig(cell.q, ik.solve(T, cell.q)))
        assert run_to_end(cell)[-1].state == "done"
    cell.command_gripper("open", None)
    while cell.gripper.moving:
        cell.step()
    cell.start_trajectory("retreat", ruckig(cell.q, ik.solve(above, cell.q)))
    assert run_to_end(cell)[-1].state == "done"


def test_a_stable_placement_is_judged_stable_and_preferred(cell, ik):
    T_area_object = make_pose(rot_z(np.pi / 2), [0.0, 0.05, 0.001])  # upright, 1 mm above the board
    place(cell, ik, T_area_object)
    for _ in range(round(5.0 / cell.dt)):
        if cell.outcome.state == "settled":
            break
        cell.step()
    o = cell.outcome
    assert o.state == "settled" and o.stable is True and o.preferred is True
    assert o.moved_m < 0.005 and o.turned_deg < 1.0
    truth = cell.ground_truth()
    T_rest = validate_pose(truth["T_area_object"])
    assert np.allclose(T_rest[:3, 3], T_area_object[:3, 3], atol=0.003)
    assert truth["object"] == "mug" and truth["area"] == "flat" and truth["outcome"]["stable"] is True
    assert np.allclose(truth["T_base_area"], T_BASE_FLAT)
    assert np.allclose(validate_pose(truth["T_base_object"]), T_BASE_FLAT @ T_rest)


def test_the_hand_grips_the_placed_object_again(cell, ik):
    T_area_object = make_pose(rot_z(np.pi / 2), [0.0, 0.0, 0.001])
    T_tcp = cell.T_base_area @ T_area_object @ cell.obj.grasp.T_object_tcp
    cell.start_trajectory("down", ruckig(cell.q, ik.solve(T_tcp, cell.q)))
    run_to_end(cell)
    cell.command_gripper("open", None)
    cell.run(0.8)
    assert not cell.gripper_state().holding and cell.outcome.state in ("settling", "settled")
    cell.command_gripper("close", None)
    cell.run(0.8)
    g = cell.gripper_state()
    assert g.holding and g.width_m == pytest.approx(cell.obj.grasp.width_m) and cell.outcome.state == "held"
    up = T_tcp.copy()
    up[2, 3] += 0.1
    cell.start_trajectory("lift", ruckig(cell.q, ik.solve(up, cell.q)))
    run_to_end(cell)
    assert (cell.T_base_object()[2, 3] - T_BASE_FLAT[2, 3]) == pytest.approx(0.101, abs=0.003)


def _tcp_object(cell: SimCell) -> np.ndarray:
    return np.linalg.inv(cell.T_base_tcp()) @ cell.T_base_object()


def test_the_cell_holds_the_object_in_the_configured_grasp_and_hands_it_over():
    c = make_cell(grasp="rim-az090-t+30")
    try:
        g = c.obj.grasp_named("rim-az090-t+30")
        assert c.held_grasp is g and c.gripper_state().width_m == pytest.approx(g.width_m)
        assert np.allclose(_tcp_object(c), np.linalg.inv(g.T_object_tcp), atol=1e-6)
        c.run(0.5)  # held firmly: it stays at the grasp
        assert np.allclose(_tcp_object(c), np.linalg.inv(g.T_object_tcp), atol=2e-3)
        assert c.ground_truth()["gripper"] == {"width_m": c.gripper.width_m, "holding": True, "grasp": g.name}
        c.command_gripper("open", None)  # let it fall, then hand it over in its own grasp
        c.run(1.0)
        assert not c.gripper_state().holding and c.ground_truth()["gripper"]["grasp"] is None
        own = c.hold("rim")
        assert own is c.obj.grasp and c.held_grasp is own and c.outcome.state == "held"
        c.run(0.5)
        assert c.gripper_state().holding and np.allclose(_tcp_object(c), np.linalg.inv(own.T_object_tcp), atol=2e-3)
        with pytest.raises(CommandError, match=r"^object 'mug' has no grasp 'stem'; valid: rim, rim-az000-t"):
            c.hold("stem")
        c.start_trajectory("move", ruckig(c.q, c.q + np.radians([10, 0, 0, 0, 0, 0])))
        with pytest.raises(
            CommandError,
            match=r"^the arm or the gripper is moving; hand the object over when it "
            r"is still$",
        ) as e:
            c.hold("rim")
        assert e.value.code == "busy"
    finally:
        c.close()


def test_closing_grips_the_object_at_whichever_grasp_it_lies_in(cell, ik):
    """Put down in its own grasp, picked up again in another: the grasp is the one it lies in."""
    T_tcp = cell.T_base_area @ make_pose(rot_z(np.pi / 2), [0.0, 0.0, 0.001]) @ cell.obj.grasp.T_object_tcp
    cell.start_trajectory("down", ruckig(cell.q, ik.solve(T_tcp, cell.q)))
    run_to_end(cell)
    cell.command_gripper("open", None)
    cell.run(1.5)
    assert cell.outcome.state == "settled" and cell.outcome.stable
    g = cell.obj.grasp_named("rim-az090")
    T_new = cell.T_base_object() @ g.T_object_tcp
    up, above = T_tcp.copy(), T_new.copy()
    up[2, 3] += 0.08
    above[2, 3] += 0.08
    for T in (up, above, T_new):
        cell.start_trajectory("move", ruckig(cell.q, ik.solve(T, cell.q)))
        assert run_to_end(cell)[-1].state == "done"
    cell.command_gripper("close", None)
    cell.run(1.0)
    assert cell.gripper_state().holding and cell.held_grasp is g
    assert cell.gripper.width_m == pytest.approx(g.width_m) and cell.ground_truth()["gripper"]["grasp"] == g.name


def test_a_release_in_mid_air_is_unstable_and_deterministic():
    rest = []
    for _ in range(2):
        cell = make_cell(T_ASIDE)
        try:
            T_released = cell.T_base_object()
            cell.command_gripper("open", None)
            for _ in range(round(8.0 / cell.dt)):
                cell.step()
                if cell.outcome.state == "settled":
                    break
            o = cell.outcome
            assert o.state == "settled" and o.stable is False and o.moved_m > 0.3
            assert np.allclose(o.T_base_object_released[:3, 3], T_released[:3, 3], atol=0.01)
            rest.append((cell.T_base_object(), cell.time_s))
        finally:
            cell.close()
    assert np.array_equal(rest[0][0], rest[1][0]) and rest[0][1] == rest[1][1]


def test_judge_rest_thresholds():
    mug, flat = get_shape("mug", "object"), get_shape("flat", "area")
    T0 = make_pose(t=[0.5, 0.0, 0.0])
    ok = judge_rest(mug, flat, T_BASE_FLAT, T0, make_pose(t=[0.52, 0.0, 0.0]), 0.03, 20.0)
    assert ok.stable and ok.preferred and ok.moved_m == pytest.approx(0.02)
    far = judge_rest(mug, flat, T_BASE_FLAT, T0, make_pose(t=[0.54, 0.0, 0.0]), 0.03, 20.0)
    assert not far.stable and far.preferred
    lying = make_pose(np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]), [0.5, 0.0, 0.04])
    fallen = judge_rest(mug, flat, T_BASE_FLAT, T0, lying, 0.03, 20.0)
    assert not fallen.stable and not fallen.preferred and fallen.turned_deg == pytest.approx(90.0)


def test_pacer():
    p = Pacer(2.0)
    assert p.delay_s(0.0, 100.0, True) == 0.0  # the anchor
    assert p.delay_s(1.0, 100.2, True) == pytest.approx(0.3)  # 1 sim s is 0.5 wall s at twice real time
    assert p.delay_s(1.0, 100.9, True) == 0.0 and p.lags == 1  # far behind: the lag is dropped
    fast = Pacer(0.0)
    assert fast.delay_s(5.0, 1.0, True) == 0.0 and fast.delay_s(6.0, 1.0, True) == 0.0
    assert fast.delay_s(6.0, 1.0, False) == 0.0  # idle: real time from here
    assert fast.delay_s(6.5, 1.1, False) == pytest.approx(0.4)


def test_config_defaults_and_errors(tmp_path):
    d = load_sim_setup(None)
    assert d.sim.realtime_factor == 1.0 and d.sim.object == "martini" and d.area.name == "stemware-holder"
    assert d.prefix == "placebot" and d.node == "arm" and np.allclose(d.area.T_base_area[:3, 3], [0.5, 0.0, 0.0])
    f = tmp_path / "cell.toml"
    f.write_text(
        '[zenoh]\nprefix = "lab"\n[arm]\nnode = "viper"\n[areas.shelf]\nshape = "flat"\n'
        'position_m = [0.4, 0.1, 0.02]\n[sim]\nrealtime_factor = 0\nobject = "mug"\narea = "shelf"\n'
        "initial_joints_deg = [0, -80, 170, 0, 90, 0]\n"
    )
    s = load_sim_setup(f)
    assert (s.prefix, s.node, s.area.name, s.area.shape, s.sim.object) == ("lab", "viper", "shelf", "flat", "mug")
    assert s.sim.initial_joints_deg == (0.0, -80.0, 170.0, 0.0, 90.0, 0.0) and s.sim.time_step_s == 1.0 / 480.0
    with pytest.raises(SimConfigError, match=r"unknown key\(s\) 'speed' in \[sim\] of .*; valid keys: 'realtime_fac"):
        setup_from_dict({"sim": {"speed": 2}})
    slow = r"SimConfig.joint_state_rate_hz must be a finite number in \[100, 1000\] \[Hz\], got 50"
    with pytest.raises(SimConfigError, match=slow):
        SimConfig(joint_state_rate_hz=50)
    with pytest.raises(SimConfigError, match=r"SimConfig.object 'teapot' is unknown; valid: 'plate', 'mug'"):
        SimConfig(object="teapot")
    with pytest.raises(SimConfigError, match=r"^SimConfig.grasp 'stem' is not a grasp of 'mug'; valid: 'rim', "):
        SimConfig(object="mug", grasp="stem")
    assert SimConfig(object="mug", grasp="rim-az090").grasp == "rim-az090"
    with pytest.raises(
        SimConfigError, match=r"SimConfig.realtime_factor must be a finite number in \[0, 1000\], got -1"
    ):
        SimConfig(realtime_factor=-1)
    with pytest.raises(
        SimConfigError, match=r"SimConfig.initial_joints_deg must be a list of 6 finite numbers \[deg\], got \(0, 0\)"
    ):
        SimConfig(initial_joints_deg=(0, 0))
    with pytest.raises(SimConfigError, match=r"sim.area 'shelf' is not a configured placing area; configured: 'rack-"):
        setup_from_dict({"sim": {"area": "shelf"}})
    with pytest.raises(SimConfigError, match=r"unknown section\(s\) 'simulation'"):
        setup_from_dict({"simulation": {}})
    with pytest.raises(SimConfigError, match=r"unknown sim key\(s\) 'colour'"):
        s.with_changes(colour="red")
    assert s.with_changes(object="plate").sim.object == "plate"
    (tmp_path / "bad.toml").write_text("[sim\n")
    with pytest.raises(SimConfigError, match=r"bad.toml' is not valid TOML"):
        load_sim_setup(tmp_path / "bad.toml")
    with pytest.raises(SimConfigError, match=r"configuration file '.*missing.toml' does not exist"):
        load_sim_setup(tmp_path / "missing.toml")


def test_cell_errors():
    cfg = SimConfig(object="mug", area="flat", initial_joints_deg=(0, 60, 0, 0, 0, 0))
    with pytest.raises(CellError, match=r"joint 'joint_2' = 60.00 deg is outside its limits \[-190.00, 45.00\] deg"):
        SimCell(cfg, get_shape("mug", "object"), get_shape("flat", "area"), T_BASE_FLAT)
    with pytest.raises(CellError, match=r"the cell holds an object at its grasp; area 'flat' has no grasp"):
        SimCell(SimConfig(), get_shape("flat", "area"), get_shape("flat", "area"), T_BASE_FLAT)
    with pytest.raises(CellError, match=r"T_base_area rotation is not rigid"):
        SimCell(SimConfig(), get_shape("mug", "object"), get_shape("flat", "area"), np.diag([2.0, 1.0, 1.0, 1.0]))


def test_picture(cell, tmp_path):
    img = render_cell(cell, 160, 120)
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8 and len(np.unique(img.reshape(-1, 3), axis=0)) > 50
    path = save_picture(cell, tmp_path / "cell.png", 160, 120)
    back = cv2.imread(str(path))
    assert back.shape == (120, 160, 3) and np.array_equal(back[:, :, ::-1], render_cell(cell, 160, 120))
    with pytest.raises(SimError, match=r"a picture of the cell is a PNG file; got '.*cell.jpg'"):
        save_picture(cell, tmp_path / "cell.jpg")
    with pytest.raises(SimError, match=r"the folder '.*nowhere' does not exist"):
        save_picture(cell, Path(tmp_path / "nowhere" / "cell.png"))
    with pytest.raises(SimError, match=r"width_px must be an integer in \[16, 4096\], got 0"):
        render_cell(cell, 0, 120)


def test_ready_pose_default_matches_the_motion_package():
    assert np.allclose(np.radians(SimConfig().initial_joints_deg), VIPER_S850_READY_Q)
