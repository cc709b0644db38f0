"""The Viper s850 model: DH kinematics, joint limits, the Pinocchio robot model and inverse
kinematics (closed form, refinement, fallback, nearest solution, errors)."""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import sys

import numpy as np
import pinocchio as pin
import pytest
from dh_reference import dh_fk, dh_frames

from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import make_pose, rot_x, rot_z
from placebot.motion.errors import IKConfigError, JointError, JointLimitsError, RobotModelError, UnreachableError
from placebot.motion.ik import IKConfig, InverseKinematics, closed_form_ik
from placebot.motion.kinematics import VIPER_S850_DH
from placebot.motion.limits import VIPER_S850_JOINT_LIMITS, JointLimits
from placebot.motion.robot_model import URDF_DIR, VIPER_S850_READY_Q, RobotModel

POS_TOL_M = 1e-6
ROT_TOL_RAD = 1e-5


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel()


@pytest.fixture(scope="module")
def ik(robot) -> InverseKinematics:
    return InverseKinematics(robot)


def _random_q(n: int, seed: int) -> np.ndarray:
    L = VIPER_S850_JOINT_LIMITS
    return np.random.default_rng(seed).uniform(L.lower, L.upper, size=(n, 6))


def _pose_error(A: np.ndarray, B: np.ndarray) -> tuple[float, float]:
    R = A[:3, :3].T @ B[:3, :3]
    angle = math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2)))
    return float(np.linalg.norm(A[:3, 3] - B[:3, 3])), angle


def _generator():
    spec = importlib.util.spec_from_file_location("viper_urdf_generate_k", URDF_DIR / "generate.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


# ------------------------------------------------------------------ DH kinematics
def test_dh_fk_known_poses_and_batches():
    T0 = dh_fk(np.zeros(6))  # upper arm forward, forearm up, flange up
    assert np.allclose(T0[:3, 3], [0.35, 0.0, 0.82]) and np.allclose(T0[:3, 2], [0, 0, 1])
    T = dh_fk(VIPER_S850_READY_Q)  # upper arm up, forearm forward, tool down
    assert np.allclose(T[:3, 3], [0.075 + 0.405, 0.0, 0.335 + 0.365 + 0.090 - 0.080])
    assert np.allclose(T[:3, 2], [0, 0, -1])
    Q = _random_q(12, seed=1).reshape(3, 4, 6)
    frames = dh_frames(Q)
    assert frames.shape == (3, 4, 7, 4, 4)
    assert np.allclose(dh_fk(Q)[2, 1], dh_fk(Q[2, 1]))
    # wrist centre: frames 4, 5 and 6 share an origin, the flange is 0.08 m beyond it
    assert np.allclose(frames[..., 3, :3, 3], frames[..., 5, :3, 3])
    assert np.allclose(np.linalg.norm(frames[..., 6, :3, 3] - frames[..., 5, :3, 3], axis=-1), 0.08)


def test_dh_bad_input():
    with pytest.raises(JointError, match=r"^q has shape \(5,\); expected \(\.\.\., 6\) joint angles \[rad\]$"):
        dh_fk(np.zeros(5))
    with pytest.raises(JointError, match=r"^q has non-finite values \(NaN or inf\); expected finite joint angles"):
        dh_fk([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(RobotModelError, match=r"^DHTable\.a_m must be a tuple of 6 numbers, got \(0\.1,\)$"):
        dataclasses.replace(VIPER_S850_DH, a_m=(0.1,))
    with pytest.raises(RobotModelError, match=r"^DHTable\.flange_m must be a finite number of metres, got nan$"):
        dataclasses.replace(VIPER_S850_DH, flange_m=float("nan"))


# ------------------------------------------------------------------ joint limits
def test_limits_in_degrees_and_narrowing():
    L = VIPER_S850_JOINT_LIMITS
    assert np.allclose(np.degrees(L.lower), [-170, -190, -29, -190, -120, -360])
    assert np.allclose(np.degrees(L.upper), [170, 45, 256, 190, 120, 360])
    assert np.allclose(np.degrees(L.velocity), [250, 250, 250, 375, 375, 600])
    narrow = L.replace(upper_rad=tuple(np.radians([160, 40, 250, 180, 110, 350])))
    narrow.check_within(L)
    assert narrow.contains(np.radians([165, 0, 0, 0, 0, 0])) == np.False_
    wide = L.replace(lower_rad=tuple(np.radians([-175, -190, -29, -190, -120, -360])))
    with pytest.raises(
        JointLimitsError,
        match=r"^joint 'joint_1' position limits \[-175\.00, 170\.00\] deg widen the "
        r"robot's \[-170\.00, 170\.00\] deg; a configuration may only narrow them$",
    ):
        wide.check_within(L)
    fast = L.replace(velocity_rad_s=tuple(np.radians([250, 250, 300, 375, 375, 600])))
    with pytest.raises(
        JointLimitsError,
        match=r"^joint 'joint_3' velocity limit 300\.00 deg/s exceeds the robot's "
        r"250\.00 deg/s; a configuration may only narrow it$",
    ):
        fast.check_within(L)
    with pytest.raises(
        JointLimitsError,
        match=r"joint 'joint_2' lower limit 50\.00 deg must be below its upper limit "
        r"45\.00 deg",
    ):
        L.replace(lower_rad=tuple(np.radians([-170, 50, -29, -190, -120, -360])))
    with pytest.raises(
        JointLimitsError, match=r"^JointLimits\.velocity_rad_s has 5 values; expected 6, one per joint$"
    ):
        L.replace(velocity_rad_s=(1.0,) * 5)
    with pytest.raises(
        JointLimitsError,
        match=r"^JointLimits\.velocity_rad_s of joint 'joint_6' must be positive, "
        r"got 0\.0$",
    ):
        L.replace(velocity_rad_s=(1.0,) * 5 + (0.0,))
    with pytest.raises(
        JointLimitsError,
        match=r"^unknown JointLimits field\(s\) 'speed'; valid: 'lower_rad', "
        r"'upper_rad', 'velocity_rad_s'$",
    ):
        L.replace(speed=(1.0,) * 6)
    with pytest.raises(JointLimitsError, match=r"^JointLimits\.names must be distinct non-empty joint names"):
        JointLimits(("a", "a"), (0, 0), (1, 1), (1, 1))


def test_joint_vector_checks(robot):
    with pytest.raises(
        JointError,
        match=r"^q has 5 values; expected 6 joint angles \[rad\] for 'joint_1', 'joint_2', "
        r"'joint_3', 'joint_4', 'joint_5', 'joint_6'$",
    ):
        robot.fk(np.zeros(5))
    with pytest.raises(
        JointError,
        match=r"^q has non-finite values \(NaN or inf\) for 'joint_2', 'joint_6'; "
        r"expected finite joint angles \[rad\]$",
    ):
        robot.fk([0, np.nan, 0, 0, 0, np.inf])
    with pytest.raises(
        JointError,
        match=r"^q: joint 'joint_5' = 130\.00 deg is outside its limits "
        r"\[-120\.00, 120\.00\] deg$",
    ):
        robot.fk(np.radians([0, 0, 0, 0, 130, 0]))
    with pytest.raises(JointError, match=r"^q is not numeric: "):
        robot.fk(["a"] * 6)
    with pytest.raises(JointError, match=r"^q has shape \(2, 6\); expected 6 joint angles"):
        robot.jacobian(np.zeros((2, 6)))


# ------------------------------------------------------------------ the robot model
def test_robot_model_frames_and_fk(robot):
    assert robot.joint_names == ("joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6")
    assert robot.model.nq == 6 and robot.has_gripper and robot.gripper_opening_m == 0.05
    assert {"tool0", "tcp", "gripper_base", "base_link"} <= set(robot.frame_names)
    assert np.allclose(robot.T_tool0_tcp, make_pose(t=[0, 0, 0.12]))
    assert np.array_equal(robot.limits.lower, VIPER_S850_JOINT_LIMITS.lower)
    for q in _random_q(200, seed=2):
        T = robot.fk(q)
        assert np.abs(T - dh_fk(q)).max() < 1e-9
        assert np.allclose(robot.fk(q, "tcp"), T @ robot.T_tool0_tcp, atol=1e-12)
    Q = _random_q(3, seed=3)
    assert np.allclose(robot.fk_many(Q, "tcp")[1], robot.fk(Q[1], "tcp"))
    with pytest.raises(RobotModelError, match=r"^unknown frame 'flange0'; valid: 'base_link', 'link_1', "):
        robot.fk(np.zeros(6), "flange0")
    with pytest.raises(
        RobotModelError,
        match=r"^frame 'link_3' is not fixed to the flange; frames fixed to it: "
        r"'link_6', 'tool0', 'gripper_base', 'finger_left', 'finger_right', 'tcp'$",
    ):
        robot.T_tool0("link_3")


def test_jacobian_matches_finite_differences(robot):
    q = np.radians([10.0, -70.0, 160.0, 20.0, 50.0, -30.0])
    J = robot.jacobian(q, "tcp")
    T = robot.fk(q, "tcp")
    h = 1e-7
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        T2 = robot.fk(q + dq, "tcp")
        assert np.allclose((T2[:3, 3] - T[:3, 3]) / h, J[:3, i], atol=1e-6)
        W = (T2[:3, :3] @ T[:3, :3].T - np.eye(3)) / h  # [w]x in base axes
        assert np.allclose([W[2, 1], W[0, 2], W[1, 0]], J[3:, i], atol=1e-6)
    J_local = robot.jacobian(q, "tcp", reference="local")
    assert np.allclose(J_local[:3], T[:3, :3].T @ J[:3])
    with pytest.raises(
        RobotModelError,
        match=r"^unknown Jacobian reference 'base'; valid: 'local_world_aligned', "
        r"'local', 'world'$",
    ):
        robot.jacobian(q, reference="base")


def test_robot_model_options_and_bad_files(tmp_path):
    arm = RobotModel(URDF_DIR / "viper_s850.urdf")
    assert not arm.has_gripper and "tcp" not in arm.frame_names
    with pytest.raises(RobotModelError, match=r"^viper_s850\.urdf has no 'tcp' frame \(no gripper\); valid frames: "):
        _ = arm.T_tool0_tcp
    closed = RobotModel(gripper_opening_m=0.0)
    m, d = closed.model, closed.data
    pin.framesForwardKinematics(m, d, VIPER_S850_READY_Q)
    left = closed.frame_id("finger_left")
    assert np.allclose((np.linalg.inv(closed.fk(VIPER_S850_READY_Q)) @ d.oMf[left].homogeneous)[:3, 3], 0.0)
    narrow = VIPER_S850_JOINT_LIMITS.replace(upper_rad=tuple(np.radians([90, 45, 256, 190, 120, 360])))
    assert RobotModel(limits=narrow).limits == narrow
    with pytest.raises(
        JointError, match=r"^q: joint 'joint_1' = 100\.00 deg is outside its limits \[-170\.00, 90\.00\]"
    ):
        RobotModel(limits=narrow).fk(np.radians([100, 0, 0, 0, 0, 0]))
    with pytest.raises(JointLimitsError, match=r"^joint 'joint_1' position limits \[-180\.00, 170\.00\] deg widen"):
        RobotModel(
            limits=VIPER_S850_JOINT_LIMITS.replace(lower_rad=tuple(np.radians([-180, -190, -29, -190, -120, -360])))
        )
    with pytest.raises(RobotModelError, match=r"^limits must be a JointLimits, got dict$"):
        RobotModel(limits={"lower_rad": (0,) * 6})
    with pytest.raises(
        RobotModelError, match=r"^gripper_opening_m must be a number of metres in \[0, 0\.05\], got 0\.06$"
    ):
        RobotModel(gripper_opening_m=0.06)
    missing = tmp_path / "nope.urdf"
    with pytest.raises(
        RobotModelError, match=r"^URDF file '.*nope\.urdf' does not exist; expected a robot description"
    ):
        RobotModel(missing)
    corrupt = tmp_path / "corrupt.urdf"
    corrupt.write_text("<robot name='x'><link name='a'>", encoding="utf-8")
    with pytest.raises(RobotModelError, match=r"^cannot read URDF '.*corrupt\.urdf': "):
        RobotModel(corrupt)
    with pytest.raises(
        RobotModelError,
        match=r"^URDF '.*gripper\.urdf' has joints 'finger_left_joint', "
        r"'finger_right_joint'; expected the arm joints 'joint_1', ",
    ):
        RobotModel(URDF_DIR / "gripper.urdf")


# ------------------------------------------------------------------ closed-form IK
def test_closed_form_inverts_the_dh_table():
    Q = _random_q(500, seed=4)
    T = dh_fk(Q)
    q8, valid = closed_form_ik(T)
    assert q8.shape == (500, 8, 6) and valid.shape == (500, 8)
    err = np.abs(dh_fk(q8) - T[:, None]).max(axis=(-1, -2))
    assert err[valid].max() < 1e-9
    wrapped = np.abs((q8 - Q[:, None] + np.pi) % (2 * np.pi) - np.pi).max(axis=-1)
    assert np.all(wrapped.min(axis=1) < 1e-8)  # the original is one of the branches (modulo 2 pi)
    # all 8 branches at a comfortable pose in front of the robot, and 8 distinct ones
    q8, valid = closed_form_ik(dh_fk(np.radians([0, -90, 180, 0, 60, 0])))
    assert valid.all() and len(np.unique(np.round(q8, 6), axis=0)) == 8
    far = make_pose(rot_x(np.pi), [1.5, 0.0, 0.3])
    assert not closed_form_ik(far)[1].any()


# ------------------------------------------------------------------ IK solver
def test_ik_round_trips_and_returns_the_current_joints(robot, ik):
    n_solutions = []
    for q in _random_q(200, seed=5):
        T = robot.fk(q, "tcp")
        sols = ik.solve_all(T, "tcp", q)
        n_solutions.append(len(sols))
        assert robot.limits.contains(sols).all()
        for s in sols:
            p, r = _pose_error(robot.fk(s, "tcp"), T)
            assert p < POS_TOL_M and r < ROT_TOL_RAD
        assert np.abs(sols[0] - q).max() < 1e-6  # the nearest is q itself
        assert np.abs(ik.solve(T, q) - q).max() < 1e-6
        # distinct, and sorted by weighted distance to q
        d = ik.distance(sols, q)
        assert np.all(np.diff(d) >= 0)
        assert np.all(np.abs(sols[:, None] - sols[None]).max(axis=-1)[np.triu_indices(len(sols), 1)] > 1e-6)
    assert max(n_solutions) > 8  # equivalents of joints 4 and 6 add to the 8 branches


def test_ik_equivalents_and_weights(robot, ik):
    q = np.radians([20.0, -60.0, 150.0, 175.0, 40.0, 100.0])
    sols = ik.solve_all(robot.fk(q, "tcp"), "tcp", q)
    same_arm = sols[np.all(np.abs(sols[:, :3] - q[:3]) < 1e-6, axis=1)]
    # joint 4 at 175 and -185 deg, joint 6 at 100 and -260 deg, and the flipped wrist's own
    q4q6 = {(round(math.degrees(a), 3), round(math.degrees(b), 3)) for a, b in same_arm[:, [3, 5]]}
    assert {(175.0, 100.0), (-185.0, 100.0), (175.0, -260.0), (-185.0, -260.0)} <= q4q6
    # the weights: 8 (q1 - c1)^2 + 4 ... ; from a current joint vector near the -185/-260 twin, that one wins
    twin = q + np.radians([0, 0, 0, -360, 0, -360])
    assert np.abs(ik.solve(robot.fk(q, "tcp"), twin + 0.01) - twin).max() < 1e-6
    assert ik.distance(np.ones(6), np.zeros(6)) == pytest.approx(19.0)
    assert ik.distance(np.array([0.5, 0, 0, 0, 0, 0]), np.zeros(6)) == pytest.approx(2.0)


def test_ik_tool0_and_singularities(robot, ik):
    q = np.radians([-30.0, -100.0, 190.0, 60.0, 0.0, -45.0])  # wrist singular: q5 = 0
    T = robot.fk(q, "tool0")
    sols = ik.solve_all(T, "tool0", q)
    assert np.abs(sols[0] - q).max() < 1e-9  # joint 4 kept from the current joints
    for s in sols:
        assert max(_pose_error(robot.fk(s), T)[0] / POS_TOL_M, _pose_error(robot.fk(s), T)[1] / ROT_TOL_RAD) < 1
    # shoulder singular: the wrist centre on joint 1's axis (x = y = 0), where any joint 1 does
    q8, _ = closed_form_ik(make_pose(rot_x(np.pi), [0.0, 0.0, 0.9 - 0.08]))
    q = q8[2] + np.radians([0, 0, 0, 180, -85, 0])  # that arm, with a wrist bent by 60 deg
    T = robot.fk(q)
    assert np.hypot(*dh_frames(q)[5, :2, 3]) < 1e-12
    current = q + np.radians([30, 0, 0, 0, 0, 0])
    sols = ik.solve_all(T, "tool0", current)
    assert sols[0][0] == pytest.approx(current[0], abs=1e-9)  # joint 1 kept from the current joints
    for s in sols:
        p, r = _pose_error(robot.fk(s), T)
        assert p < POS_TOL_M and r < ROT_TOL_RAD


def test_ik_unreachable_and_outside_limits(robot, ik):
    far = make_pose(rot_x(np.pi), [1.5, 0.0, 0.3])
    with pytest.raises(
        UnreachableError,
        match=r"^no IK solution within the joint limits for T_base_tcp = "
        r"\[\[1\.0000, 0\.0000, 0\.0000, 1\.5000\], \[0\.0000, -1\.0000, (-)?0\.0000, 0\.0000\], "
        r"\[0\.0000, 0\.0000, -1\.0000, 0\.3000\], \[0\.0000, 0\.0000, 0\.0000, 1\.0000\]\]; "
        r"best residual 0\.[0-9]{4} m, [0-9]\.[0-9]{4} rad$",
    ) as info:
        ik.solve(far, VIPER_S850_READY_Q)
    residual_m = float(str(info.value).split("best residual ")[1].split(" m")[0])
    assert 0.4 < residual_m < 1.5 - 0.855  # the pose is about 1 m from the shoulder, the reach 0.855 m
    # reachable by the geometry, but only with joint 1 past its 170 deg limit
    q = np.radians([169.0, -90.0, 180.0, 0.0, 90.0, 0.0])
    T = robot.fk(q, "tcp")
    turned = make_pose(rot_z(0.2)) @ T
    with pytest.raises(
        UnreachableError,
        match=r"best residual [0-9.]+ m, [0-9.]+ rad; [0-9] solution\(s\) exist "
        r"outside the limits, e\.g\. joint 'joint_[1-6]' = -?[0-9.]+ deg \(limits \[-?[0-9.]+, "
        r"-?[0-9.]+\] deg\)$",
    ):
        ik.solve_all(turned, "tcp")


def test_ik_bad_inputs(robot, ik):
    T = robot.fk(VIPER_S850_READY_Q, "tcp")
    bad = T.copy()
    bad[0, 3] = np.nan
    with pytest.raises(PoseError, match=r"^T_base_tcp has non-finite entries \(NaN or inf\); expected finite numbers$"):
        ik.solve(bad, VIPER_S850_READY_Q)
    sheared = T.copy()
    sheared[:3, :3] *= 1.1
    with pytest.raises(PoseError, match=r"^T_base_tcp rotation is not rigid"):
        ik.solve(sheared, VIPER_S850_READY_Q)
    with pytest.raises(PoseError, match=r"^T_base_tool0 has shape \(3, 4\); expected a 4x4 homogeneous matrix$"):
        ik.solve(T[:3], VIPER_S850_READY_Q, frame="tool0")
    with pytest.raises(JointError, match=r"^q_current has 7 values; expected 6 joint angles \[rad\] for 'joint_1'"):
        ik.solve(T, np.zeros(7))
    with pytest.raises(JointError, match=r"^q_current has non-finite values \(NaN or inf\) for 'joint_1'; "):
        ik.solve(T, [np.nan, 0, 0, 0, 0, 0])
    with pytest.raises(
        JointError,
        match=r"^q_current: joint 'joint_3' = -40\.00 deg is outside its limits "
        r"\[-29\.00, 256\.00\] deg$",
    ):
        ik.solve(T, np.radians([0, 0, -40, 0, 0, 0]))
    with pytest.raises(RobotModelError, match=r"^unknown frame 'gripper'; valid: 'base_link'"):
        ik.solve(T, VIPER_S850_READY_Q, frame="gripper")
    with pytest.raises(RobotModelError, match=r"^frame 'link_5' is not fixed to the flange"):
        ik.solve(T, VIPER_S850_READY_Q, frame="link_5")
    with pytest.raises(IKConfigError, match=r"^IKConfig\.weights must be a tuple of 6 positive numbers, got \(1, 2\)$"):
        IKConfig(weights=(1, 2))
    with pytest.raises(IKConfigError, match=r"^IKConfig\.position_tol_m must be a positive finite number, got -1$"):
        IKConfig(position_tol_m=-1)
    with pytest.raises(RobotModelError, match=r"^closed_form_ik needs a Viper-like DH table"):
        closed_form_ik(T, table=dataclasses.replace(VIPER_S850_DH, d_m=(0.335, 0.1, 0, 0.405, 0, 0)))


def test_ik_refines_and_falls_back_on_a_model_that_is_not_the_table(tmp_path):
    """A URDF whose upper arm is 3 mm longer than the table: the closed form misses by
    millimetres, Pinocchio refinement closes the gap; with no refinement steps allowed, the
    damped-least-squares fallback finds solutions on its own."""
    gen = _generator()
    table = dataclasses.replace(VIPER_S850_DH, a_m=(0.075, 0.368, 0.090, 0.0, 0.0, 0.0))
    path = tmp_path / "longer.urdf"
    path.write_text(gen.arm_gripper_urdf(table=table), encoding="utf-8")
    robot = RobotModel(path)
    q = np.radians([15.0, -80.0, 170.0, 30.0, 50.0, -20.0])
    T = robot.fk(q, "tcp")
    q8, valid = closed_form_ik(T @ np.linalg.inv(robot.T_tool0_tcp), q)
    assert min(_pose_error(robot.fk(b, "tcp"), T)[0] for b in q8[valid]) > 1e-4
    for ik in (InverseKinematics(robot), InverseKinematics(robot, IKConfig(max_refine_steps=0))):
        sols = ik.solve_all(T, "tcp", q)
        assert len(sols) >= 1 and np.abs(sols[0] - q).max() < 1e-5
        for s in sols:
            p, r = _pose_error(robot.fk(s, "tcp"), T)
            assert p < POS_TOL_M and r < ROT_TOL_RAD


def test_ik_is_deterministic(robot):
    T = robot.fk(np.radians([5.0, -75.0, 165.0, -20.0, 35.0, 60.0]), "tcp")
    a = InverseKinematics(robot).solve_all(T, "tcp", VIPER_S850_READY_Q)
    b = InverseKinematics(robot).solve_all(T, "tcp", VIPER_S850_READY_Q)
    assert np.array_equal(a, b)
