"""The place motion: a realistic plate-in-rack placement (from the candidates and the labels'
rules, checked in PyBullet) planned within every limit and collision-free at every sample; an
out-of-reach or colliding placement rejected with its segment and reason; the fallback
insertion directions; bad input. Real Pinocchio, coal, Ruckig and PyBullet."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from placebot.candidates.generate import generate_candidates
from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import make_pose, rotation_angle
from placebot.labels.preferences import preferred
from placebot.motion.collision.config import CollisionConfig
from placebot.motion.collision.scene import CollisionScene
from placebot.motion.errors import JointError, PlaceConfigError, PlanningError
from placebot.motion.limits_config import MotionLimits
from placebot.motion.planning.config import DEFAULT_FALLBACKS, PlaceConfig
from placebot.motion.planning.insertion import withdrawal_distance_m
from placebot.motion.planning.place import PlacePlanner, plan_place
from placebot.motion.robot_model import ARM_ONLY_URDF, URDF_DIR, VIPER_S850_READY_Q, RobotModel
from placebot.ranking import verify_placements
from placebot.shapes.base import Grasp
from placebot.shapes.registry import get_shape

T_BASE_RACK = make_pose(t=[0.55, 0.0, 0.0])  # rack-1 on the table 0.55 m in front of the robot
T_BASE_FLAT = make_pose(t=[0.6, 0.0, 0.03])  # the flat area's top 3 cm above the table
UPRIGHT = make_pose(t=[0.0, 0.0, 0.0005])  # an object standing on the flat area, 0.5 mm above it
FREE = CollisionConfig(clearance_m=0.0, self_clearance_m=0.0, contact_clearance_m=0.0, release_clearance_m=0.0)
MODE_OF = {"approach": "carry", "descent": "insert", "release": "release", "retreat": "release"}


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel()


@pytest.fixture(scope="module")
def planner(robot) -> PlacePlanner:
    return PlacePlanner(robot)


@pytest.fixture(scope="module")
def plate():
    return get_shape("plate", "object")


@pytest.fixture(scope="module")
def rack():
    return get_shape("rack-1", "area")


@pytest.fixture(scope="module")
def valid_plate_placements(plate, rack) -> np.ndarray:
    """The plate's valid placements in rack-1 (candidates of seed 0, stable in PyBullet and
    preferred by the pair's rule: standing in a slot)."""
    cands = generate_candidates(plate, rack, 0)
    poses = cands.poses[preferred(plate, rack, cands.poses)]  # simulate only those the rule could accept
    checks = verify_placements(plate, rack, poses)
    valid = np.array([p for p, v in zip(poses, checks) if v.valid])
    assert len(valid) >= 5
    return valid


@pytest.fixture(scope="module")
def plans(planner, plate, rack, valid_plate_placements):
    out = []
    for T in valid_plate_placements:
        try:
            out.append((T, planner.plan(VIPER_S850_READY_Q, T_BASE_RACK, rack, plate, T)))
        except PlanningError as exc:
            out.append((T, exc))
    return out


def _planned(plans):
    return [(T, p) for T, p in plans if not isinstance(p, PlanningError)]


def test_realistic_plate_in_rack_placements_plan(plans):
    """Acceptance: realistic placements (the plate standing in a rack-1 slot) plan; the others
    are rejected with a segment and a reason."""
    planned = _planned(plans)
    assert len(planned) >= 2
    for _, p in plans:
        if isinstance(p, PlanningError):
            segment, reason = str(p).split(": ", 1)
            assert segment in ("approach", "descent", "release", "retreat")
            assert reason.startswith(("unreachable: ", "collision between ", "joint limit: ", "configuration flip: "))


def test_plan_is_within_every_limit_at_every_sample(plans, robot):
    """Acceptance: every sample within the position, velocity, acceleration and jerk limits;
    segments continuous and at rest where they meet; the finite differences agree."""
    lim = MotionLimits()
    v, a, j = lim.velocity(), lim.acceleration(), lim.jerk()
    rtol, atol = 1e-9, 1e-12
    for _, plan in _planned(plans):
        assert [s.name for s in plan.segments] == ["approach", "descent", "release", "retreat"]
        assert [s.kind for s in plan.segments] == ["joint", "cartesian", "gripper", "cartesian"]
        assert np.array_equal(plan.segments[0].samples.q[0], VIPER_S850_READY_Q)
        start = 0.0
        for prev, seg in zip([None, *plan.segments], plan.segments):
            s = seg.samples
            assert seg.start_s == pytest.approx(start) and s.t[0] == 0.0
            start += seg.duration_s
            if prev is not None:
                assert np.allclose(prev.samples.q[-1], s.q[0], atol=1e-9)
            for x in (s.qd, s.qdd):
                assert np.allclose(x[0], 0.0, atol=1e-9) and np.allclose(x[-1], 0.0, atol=1e-9)
            assert np.all(s.q >= robot.limits.lower - atol) and np.all(s.q <= robot.limits.upper + atol)
            assert np.all(np.abs(s.qd) <= v * (1 + rtol) + atol)
            assert np.all(np.abs(s.qdd) <= a * (1 + rtol) + atol)
            assert np.all(np.abs(s.qddd) <= j * (1 + rtol) + atol)
            dt = np.diff(s.t)
            assert np.allclose(dt[:-1], 1.0 / plan.rate_hz, atol=1e-12) and 0 < dt[-1] <= 1.0 / plan.rate_hz + 1e-12
            for k, bound in ((1, v), (2, a)):  # difference quotients are means of the derivative
                fd = np.diff(s.q[:-1], n=k, axis=0) / (1.0 / plan.rate_hz) ** k
                assert np.all(np.abs(fd) <= bound * (1 + rtol) + 1e-6)
        assert plan.duration_s == pytest.approx(start)
        assert np.array_equal(plan.q_final, plan.segments[-1].samples.q[-1])


def test_plan_is_collision_free_at_every_sample(plans, robot, plate, rack):
    """Acceptance: no contact at any sample, by Pinocchio's full check of every pair (the held
    plate while it is held, the released plate after the release)."""
    for T_area_object, plan in _planned(plans)[:1]:
        sc = CollisionScene(robot, rack, plate, config=FREE)
        sc.set_area_pose(T_BASE_RACK)
        sc.set_grasp(plate.grasp.T_object_tcp, plan.grasp_width_m)
        sc.set_placed_pose(T_BASE_RACK @ T_area_object)
        for seg in plan.segments:
            sc.set_opening(plan.grasp_width_m if MODE_OF[seg.name] != "release" else plan.release_width_m)
            for q in seg.samples.q:
                assert sc.check(q, MODE_OF[seg.name]) == [], seg.name


def test_descent_and_retreat_are_the_straight_line(plans, robot, plate):
    for T_area_object, plan in _planned(plans):
        T_goal = T_BASE_RACK @ T_area_object @ plate.grasp.T_object_tcp
        assert np.allclose(plan.T_base_tcp_goal, T_goal)
        pre = plan.T_base_tcp_preplace
        assert np.allclose(pre[:3, :3], T_goal[:3, :3])
        withdrawal = pre[:3, 3] - T_goal[:3, 3]
        assert np.linalg.norm(withdrawal) == pytest.approx(plan.approach_distance_m)
        assert np.allclose(withdrawal / plan.approach_distance_m, T_BASE_RACK[:3, :3] @ plan.insertion_direction)
        assert plan.approach_distance_m >= 0.10  # lifted above the pegs: more than the 10 cm minimum
        for name, a, b in (("descent", pre, T_goal), ("retreat", T_goal, pre)):
            T = robot.fk_many(plan.segment(name).samples.q, "tcp")
            ab = b[:3, 3] - a[:3, 3]
            s = np.clip((T[:, :3, 3] - a[:3, 3]) @ ab / (ab @ ab), 0.0, 1.0)
            off_line = np.linalg.norm(T[:, :3, 3] - (a[:3, 3] + s[:, None] * ab), axis=1)
            assert off_line.max() < 1e-4 and np.all(np.diff(s) >= -1e-9)
            assert rotation_angle(T[:, :3, :3], T_goal[:3, :3]).max() < 1e-4
            assert np.allclose(T[-1], b, atol=1e-6)
        release = plan.segment("release")
        assert release.width_m == plan.release_width_m
        assert plan.release_width_m in PlaceConfig().release_widths_m(plate.grasp.width_m, 0.05)
        assert release.duration_s == pytest.approx(0.5) and np.ptp(release.samples.q, axis=0).max() == 0.0


def test_plan_to_json(plans):
    _, plan = _planned(plans)[0]
    d = json.loads(json.dumps(plan.to_json()))
    assert d["joint_names"] == ["joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6"]
    assert [s["name"] for s in d["segments"]] == ["approach", "descent", "release", "retreat"]
    seg = d["segments"][1]
    assert len(seg["t"]) == len(seg["q"]) == len(seg["qd"]) == len(seg["qdd"]) and len(seg["q"][0]) == 6
    assert d["duration_s"] == pytest.approx(sum(s["duration_s"] for s in d["segments"]))
    assert np.asarray(d["T_base_tcp_goal"]).shape == (4, 4) and d["segments"][2]["width_m"] == plan.release_width_m
    assert d["attempts"] >= 1 and d["planning_time_s"] > 0.0


def test_out_of_reach_placement_is_rejected(planner, plate, rack, valid_plate_placements):
    """Acceptance: an out-of-reach placement is rejected with a reason."""
    far = make_pose(t=[1.5, 0.0, 0.0])
    with pytest.raises(
        PlanningError,
        match=r"^descent: unreachable: the placement puts the tool out of reach: no IK "
        r"solution within the joint limits for T_base_tcp = \[\[.*",
    ):
        planner.plan(VIPER_S850_READY_Q, far, rack, plate, valid_plate_placements[0])


def test_placement_into_the_rack_is_a_descent_collision(planner, plans, plate, rack):
    T, _ = _planned(plans)[0]
    sunk = T.copy()
    sunk[2, 3] -= 0.005  # 5 mm lower: the plate's rim into the grid wires it stood on
    with pytest.raises(
        PlanningError,
        match=r"^descent: collision between held:plate:\w+ and area:rack-1:\w+ "
        r"at t=\d\.\d{3} s \(distance -?\d\.\d\d mm, clearance 0\.20 mm, s=\d\.\d{3} "
        r"of the line\)",
    ):
        planner.plan(VIPER_S850_READY_Q, T_BASE_RACK, rack, plate, sunk)


def test_fallback_directions(robot):
    """Withdrawing the mug downwards (into the flat area and the table) cannot work, nor can
    sliding it out sideways (the fingers straddle its wall and would cut through it on the way
    back); the fallbacks are tried in order and straight up works."""
    mug, flat = get_shape("mug", "object"), get_shape("flat", "area")
    side = (1.0, 0.0, 0.25)
    cfg = PlaceConfig(insertion_direction=(0.0, 0.0, -2.0), fallback_directions=(side, (0.0, 0.0, 1.0)))
    assert cfg.insertion_direction == (0.0, 0.0, -1.0)
    plan = plan_place(robot, VIPER_S850_READY_Q, T_BASE_FLAT, flat, mug, UPRIGHT, config=cfg)
    assert np.allclose(plan.insertion_direction, [0.0, 0.0, 1.0]) and plan.attempts > 2
    assert plan.approach_distance_m == pytest.approx(0.10)
    only = PlaceConfig(insertion_direction=(0.0, 0.0, -1.0), fallback_directions=(side,))
    with pytest.raises(
        PlanningError,
        match=r"^descent: collision between finger_\w+_0 and table at t=0.000 s "
        r".*\(and \d+ other attempt\(s\) failed: .*retreat collision x\d+",
    ):
        plan_place(robot, VIPER_S850_READY_Q, T_BASE_FLAT, flat, mug, UPRIGHT, config=only)
    assert np.allclose(DEFAULT_FALLBACKS[0], np.array([1.0, 0.0, 0.25]) / math.hypot(1.0, 0.25))


def test_bad_inputs_get_clear_errors(planner, robot, plate, rack, valid_plate_placements):
    T = valid_plate_placements[0]
    with pytest.raises(
        PoseError, match=r"^T_base_area has non-finite entries \(NaN or inf\); expected finite numbers$"
    ):
        planner.plan(VIPER_S850_READY_Q, make_pose(t=[np.nan, 0.0, 0.0]), rack, plate, T)
    skew = T.copy()
    skew[:3, :3] *= 1.1
    with pytest.raises(
        PoseError,
        match=r"^T_area_object rotation is not rigid \(\|R\^T R - I\| = 2\.10e-01, det = 1\.331\); "
        r"expected an orthonormal rotation with determinant \+1$",
    ):
        planner.plan(VIPER_S850_READY_Q, T_BASE_RACK, rack, plate, skew)
    with pytest.raises(PoseError, match=r"^T_area_object has shape \(3, 4\); expected a 4x4 homogeneous matrix$"):
        planner.plan(VIPER_S850_READY_Q, T_BASE_RACK, rack, plate, T[:3])
    with pytest.raises(JointError, match=r"^q_current has 5 values; expected 6 joint angles \[rad\] for 'joint_1', "):
        planner.plan(VIPER_S850_READY_Q[:5], T_BASE_RACK, rack, plate, T)
    with pytest.raises(
        JointError,
        match=r"^q_current: joint 'joint_2' = 60.00 deg is outside its limits "
        r"\[-190.00, 45.00\] deg$",
    ):
        planner.plan(np.radians([0.0, 60.0, 180.0, 0.0, 90.0, 0.0]), T_BASE_RACK, rack, plate, T)
    with pytest.raises(JointError, match=r"^q_current has non-finite values \(NaN or inf\) for 'joint_3'"):
        planner.plan([0.0, -1.5, np.nan, 0.0, 1.5, 0.0], T_BASE_RACK, rack, plate, T)
    with pytest.raises(PlaceConfigError, match=r"^the area must be a shape of kind 'area', got 'object'$"):
        planner.plan(VIPER_S850_READY_Q, T_BASE_RACK, plate, plate, T)
    with pytest.raises(PlaceConfigError, match=r"^grasp must be a Grasp \(T_object_tcp, width_m\), got str$"):
        planner.plan(VIPER_S850_READY_Q, T_BASE_RACK, rack, plate, T, grasp="rim")
    bent = Grasp(T_object_tcp=np.diag([1.0, 1.0, -1.0, 1.0]), width_m=0.02)  # a reflection, not a rotation
    with pytest.raises(PoseError, match=r"^grasp.T_object_tcp rotation is not rigid"):
        planner.plan(VIPER_S850_READY_Q, T_BASE_RACK, rack, plate, T, grasp=bent)
    with pytest.raises(PlaceConfigError, match=r"^the robot model viper_s850.urdf has no gripper"):
        PlacePlanner(RobotModel(URDF_DIR / ARM_ONLY_URDF))


def test_place_config_validation():
    cfg = PlaceConfig()
    assert cfg.directions[0] == (0.0, 0.0, 1.0) and cfg.directions[1:] == DEFAULT_FALLBACKS
    assert PlaceConfig(fallback_directions=((0, 0, 5), (1, 0, 0))).directions == ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
    line = cfg.line_limits()
    assert np.allclose(line.velocity(), 0.5 * cfg.limits.velocity()) and np.allclose(
        line.jerk(), 0.125 * cfg.limits.jerk()
    )
    with pytest.raises(PlaceConfigError, match=r"^PlaceConfig.insertion_direction must not be the zero vector$"):
        PlaceConfig(insertion_direction=(0, 0, 0))
    with pytest.raises(PlaceConfigError, match=r"^PlaceConfig.fallback_directions\[1\] must be 3 finite numbers "):
        PlaceConfig(fallback_directions=((1, 0, 0), (1, 0, np.nan)))
    with pytest.raises(PlaceConfigError, match=r"^PlaceConfig.insertion_direction must be 3 numbers"):
        PlaceConfig(insertion_direction="up")
    with pytest.raises(
        PlaceConfigError, match=r"^PlaceConfig.max_approach_m \(0.05\) must be at least approach_m \(0.1\)$"
    ):
        PlaceConfig(max_approach_m=0.05)
    with pytest.raises(PlaceConfigError, match=r"^PlaceConfig.line_speed_scale must be a number in \(0, 1\], got 0$"):
        PlaceConfig(line_speed_scale=0)
    with pytest.raises(PlaceConfigError, match=r"^PlaceConfig.max_ik_solutions must be an integer >= 1, got 0$"):
        PlaceConfig(max_ik_solutions=0)
    with pytest.raises(PlaceConfigError, match=r"^PlaceConfig.collision must be a CollisionConfig, got dict$"):
        PlaceConfig(collision={})
    assert json.loads(json.dumps(cfg.to_json()))["collision"]["contact_clearance_m"] == 0.0002
    assert cfg.release_widths_m(0.014, 0.05) == pytest.approx((0.024, 0.034, 0.05))
    assert cfg.release_widths_m(0.045, 0.05) == (0.05,)
    with pytest.raises(
        PlaceConfigError,
        match=r"^PlaceConfig.release_margins_m must be one or more numbers of metres "
        r">= 0, got \(0.01, -0.01\)$",
    ):
        PlaceConfig(release_margins_m=(0.01, -0.01))
    with pytest.raises(
        PlaceConfigError, match=r"^PlaceConfig.release_margins_m must be numbers of metres >= 0, got 0.01$"
    ):
        PlaceConfig(release_margins_m=0.01)


def test_withdrawal_distance():
    bounds = np.array([[-0.2, -0.1, 0.0], [0.2, 0.1, 0.15]])
    obj = np.array([[-0.01, -0.1, 0.03], [0.01, 0.1, 0.28]])  # a plate standing in a slot, 3 cm up
    up = withdrawal_distance_m(obj, bounds, np.array([0.0, 0.0, 1.0]), 0.005, 0.1, 0.4)
    assert up == pytest.approx(0.15 + 0.005 - 0.03)  # the bottom above the rack's top
    side = withdrawal_distance_m(obj, bounds, np.array([1.0, 0.0, 0.0]), 0.005, 0.1, 0.4)
    assert side == pytest.approx(0.2 + 0.005 + 0.01)
    assert withdrawal_distance_m(obj, bounds, np.array([0.0, 0.0, 1.0]), 0.005, 0.2, 0.4) == pytest.approx(0.2)
    assert withdrawal_distance_m(obj, bounds, np.array([0.0, -1.0, 0.0]), 0.005, 0.1, 0.15) == pytest.approx(0.15)


def test_planner_keeps_the_scene_of_a_pair(planner, plate, rack):
    assert planner.scene(rack, plate) is planner.scene(rack, plate)
    assert planner.scene(get_shape("flat", "area"), plate) is not planner.scene(rack, plate)


def test_the_daemons_planner_interface(robot):
    from placebot.devices.trajectory import JointTrajectory
    from placebot.service.planner import GripperStep, TrajectoryStep
    from placebot.service.planner_registry import make_planner
    from placebot.service.viper_planner import PLANNER_NAME, ViperPlanner

    assert isinstance(make_planner(PLANNER_NAME, None), ViperPlanner)
    assert isinstance(make_planner("placebot.service.viper_planner:make_viper_planner", None), ViperPlanner)
    mug, flat = get_shape("mug", "object"), get_shape("flat", "area")
    motion = ViperPlanner(robot).plan(VIPER_S850_READY_Q, mug, flat, T_BASE_FLAT, UPRIGHT, (mug.grasp,))
    assert [s.name for s in motion.steps] == ["approach", "descent", "release", "retreat"]
    assert motion.grasp == "rim" and motion.summary["grasp"] == "rim" and motion.summary["attempts"] >= 1
    approach, release = motion.steps[0], motion.steps[2]
    assert isinstance(approach, TrajectoryStep) and isinstance(approach.trajectory, JointTrajectory)
    assert approach.trajectory.joint_names == robot.joint_names
    assert np.allclose(approach.trajectory.position_rad[0], VIPER_S850_READY_Q)
    assert isinstance(release, GripperStep) and release.action == "open" and release.width_m > mug.grasp.width_m
    with pytest.raises(PlanningError, match=r"^descent: unreachable: "):
        ViperPlanner(robot).plan(VIPER_S850_READY_Q, mug, flat, make_pose(t=[1.7, 0.0, 0.03]), UPRIGHT, (mug.grasp,))
    with pytest.raises(
        PlanningError,
        match=r"^descent: unreachable: none of the 15 grasp\(s\) of 'mug' puts the tool "
        r"within reach of the placement$",
    ):
        ViperPlanner(robot).plan(VIPER_S850_READY_Q, mug, flat, make_pose(t=[1.7, 0.0, 0.03]), UPRIGHT, mug.grasps)
