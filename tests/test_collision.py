"""Collision checking: the scene (arm, table, rack-1, held plate), the self-collision pairs, the
vectorized kinematics, sampled path checks against Pinocchio's full check, exact straight-line
sweeps, and clear errors. Real Pinocchio and coal throughout."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import make_pose, rot_x
from placebot.motion.chain_fk import ChainFK
from placebot.motion.collision.cell import CellLayout
from placebot.motion.collision.config import CollisionConfig
from placebot.motion.collision.pairs import ADJACENT, SAME_BODY, self_pairs
from placebot.motion.collision.path import check_path, checkpoints, first_collision
from placebot.motion.collision.scene import MODES, CollisionScene
from placebot.motion.collision.swept import check_translation
from placebot.motion.errors import CollisionConfigError, CollisionError, JointError, RobotModelError
from placebot.motion.ik import InverseKinematics
from placebot.motion.limits_config import MotionLimits
from placebot.motion.robot_model import VIPER_S850_READY_Q, RobotModel
from placebot.motion.trajectory import joint_trajectory
from placebot.shapes.registry import get_shape

T_BASE_AREA = make_pose(t=[0.55, 0.0, 0.0])  # rack-1 on the table, 0.55 m in front of the robot
DOWN = rot_x(math.pi)  # the tool pointing down


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel()


@pytest.fixture(scope="module")
def ik(robot) -> InverseKinematics:
    return InverseKinematics(robot)


@pytest.fixture(scope="module")
def plate():
    return get_shape("plate", "object")


@pytest.fixture(scope="module")
def scene(robot, plate) -> CollisionScene:
    sc = CollisionScene(robot, get_shape("rack-1", "area"), plate)
    sc.set_area_pose(T_BASE_AREA)
    sc.set_grasp(plate.grasp.T_object_tcp, plate.grasp.width_m)
    sc.set_placed_pose(make_pose(t=[0.3, -0.6, 0.01]))  # out of the way, beside the rack
    return sc


def _wire_centre_base(name: str) -> np.ndarray:
    part = next(p for p in get_shape("rack-1", "area").parts if p.name == name)
    return T_BASE_AREA[:3, :3] @ part.bounds.mean(axis=0) + T_BASE_AREA[:3, 3]


# ------------------------------------------------------------------ kinematics, pairs, layout
def test_chain_fk_matches_pinocchio(robot):
    chain = ChainFK(robot.model)
    q = np.random.default_rng(3).uniform(robot.limits.lower, robot.limits.upper, size=(40, 6))
    J = chain.joint_poses(q)
    for k in range(len(q)):
        pin.forwardKinematics(robot.model, robot.data, q[k])
        for i in range(robot.model.njoints):
            assert np.allclose(J[k, i], robot.data.oMi[i].homogeneous, atol=1e-12)
    with pytest.raises(JointError, match=r"^q has shape \(6,\); expected \(K, 6\) joint vectors \[rad\]$"):
        chain.joint_poses(np.zeros(6))


def test_self_pairs_exclude_same_body_and_adjacent_links(robot):
    pairs = {(p.first_name, p.second_name): p for p in self_pairs(robot.model, robot.collision_model)}
    assert pairs[("base_link_0", "link_1_0")].excluded_because == ADJACENT
    assert pairs[("link_4_0", "link_5_0")].excluded_because == ADJACENT
    assert pairs[("link_5_0", "gripper_base_0")].excluded_because == ADJACENT
    assert pairs[("link_1_0", "link_1_1")].excluded_because == SAME_BODY
    assert pairs[("link_6_0", "gripper_base_0")].excluded_because == SAME_BODY
    assert pairs[("finger_left_0", "finger_right_0")].excluded_because == SAME_BODY
    for checked in (
        ("base_link_0", "link_2_0"),
        ("link_2_0", "gripper_base_0"),
        ("link_4_0", "gripper_base_0"),
        ("link_4_0", "finger_left_0"),
        ("link_3_0", "link_5_0"),
    ):
        assert pairs[checked].checked
    assert sum(p.checked for p in pairs.values()) == 45 and len(pairs) == 66


def test_finger_placement_follows_the_opening(robot):
    narrow = RobotModel(gripper_opening_m=0.012)
    by_name = {g.name: g for g in narrow.collision_model.geometryObjects}
    for name in ("finger_left_0", "finger_right_0"):
        assert np.allclose(
            robot.finger_placement(name, 0.012).homogeneous, by_name[name].placement.homogeneous, atol=1e-12
        )
    with pytest.raises(
        RobotModelError,
        match=r"^'link_4_0' is not a finger collision object; valid: "
        r"'finger_left_0', 'finger_right_0'$",
    ):
        robot.finger_placement("link_4_0", 0.01)
    with pytest.raises(RobotModelError, match=r"gripper opening must be a number of metres in \[0, 0.05\], got 0.07"):
        robot.finger_placement("finger_left_0", 0.07)


def test_cell_layout_and_config_validation():
    cell = CellLayout()
    assert np.allclose(cell.T_base_table[:3, 3], [0.3, 0.0, -0.025]) and np.allclose(
        cell.half_extents_m, [0.6, 0.5, 0.025]
    )
    with pytest.raises(
        CollisionConfigError, match=r"^CellLayout.table_thickness_m must be a finite number > 0 \[m\], got 0$"
    ):
        CellLayout(table_thickness_m=0)
    with pytest.raises(
        CollisionConfigError, match=r"^CellLayout.table_center_m\[0\] must be a finite number \[m\], got nan$"
    ):
        CellLayout(table_center_m=(float("nan"), 0.0))
    with pytest.raises(
        CollisionConfigError, match=r"^CollisionConfig.clearance_m must be a finite number >= 0 \[m\], got -0.1$"
    ):
        CollisionConfig(clearance_m=-0.1)
    with pytest.raises(
        CollisionConfigError,
        match=r"^CollisionConfig.contact_clearance_m must be a number of metres in "
        r"\[-0.001, clearance_m = 0.005\], got -0.01$",
    ):
        CollisionConfig(contact_clearance_m=-0.01)
    with pytest.raises(
        CollisionConfigError, match=r"^CollisionConfig.max_check_step_m must be a finite number > 0 \[m\], got 0.0$"
    ):
        CollisionConfig(max_check_step_m=0.0)
    with pytest.raises(
        CollisionConfigError, match=r"^CollisionConfig.cylinder_sides must be an integer in \[6, 256\], got 3$"
    ):
        CollisionConfig(cylinder_sides=3)


# ------------------------------------------------------------------ single configurations
def test_ready_and_zero_configurations_are_free(scene):
    for q in (VIPER_S850_READY_Q, np.zeros(6)):
        for mode in MODES:
            assert scene.check(q, mode) == []
    rows = scene.clearances(VIPER_S850_READY_Q, "carry")
    assert rows[0]["distance_m"] > rows[0]["clearance_m"] and rows == sorted(rows, key=lambda r: r["distance_m"])
    assert {r["category"] for r in rows} == {
        "self",
        "robot-table",
        "robot-area",
        "finger-table",
        "finger-area",
        "held-robot",
        "held-table",
        "held-area",
    }


def test_gripper_inside_a_rack_wire_is_a_collision(scene, ik):
    """Acceptance: a pose that puts the gripper inside a rack wire is caught as a collision."""
    wire = _wire_centre_base("rim_x+")  # the rim wire across the rack's +x end, 7 cm above the table
    T = make_pose(DOWN, wire + [0.0, 0.0, 0.01])  # the tcp 1 cm above the wire: the fingertips reach 1 cm below it
    q = ik.solve(T, VIPER_S850_READY_Q)
    hits = scene.check(q, "free")
    pairs = {(c.first, c.second) for c in hits}
    assert ("finger_left_0", "area:rack-1:rim_x+") in pairs and ("finger_right_0", "area:rack-1:rim_x+") in pairs
    c = next(c for c in hits if c.first == "finger_left_0")
    assert c.distance_m < 0 and c.clearance_m == 0.005
    assert c.describe().startswith("collision between finger_left_0 and area:rack-1:rim_x+ (distance -")
    # 3 cm higher the fingertips are 2 cm above the wire: free
    q_up = ik.solve(make_pose(DOWN, wire + [0.0, 0.0, 0.04]), q)
    assert scene.check(q_up, "free") == []


def test_arm_into_the_table_and_self_collision(robot, ik):
    sc = CollisionScene(robot)  # the arm and the table only
    q = ik.solve(make_pose(DOWN, [0.6, 0.0, 0.0]), VIPER_S850_READY_Q)  # the fingertips 2 cm into the table
    assert {(c.first, c.second) for c in sc.check(q, "free")} == {
        ("finger_left_0", "table"),
        ("finger_right_0", "table"),
    }
    # the forearm folded back onto the upper arm: link_1 against link_3 is a checked pair
    folded = np.radians([0.0, -90.0, -29.0, 0.0, 0.0, 0.0])
    assert any(c.first.startswith("link_") and c.second.startswith("link_") for c in sc.check(folded, "free"))
    with pytest.raises(
        JointError, match=r"^q: joint 'joint_5' = 130.00 deg is outside its limits \[-120.00, 120.00\] deg$"
    ):
        sc.check(np.radians([0, -90, 180, 0, 130, 0]), "free")


def test_area_must_stand_on_the_table_clear_of_the_base(robot):
    sc = CollisionScene(robot, get_shape("flat", "area"))
    with pytest.raises(
        CollisionError,
        match=r"^the area at T_base_area sinks into the table: area:flat:top and table are "
        r"30.0 mm into each other",
    ):
        sc.set_area_pose(make_pose(t=[0.6, 0.0, 0.0]))  # 'flat' has its top at z = 0 of its frame
    sc.set_area_pose(make_pose(t=[0.6, 0.0, 0.03]))
    rack = CollisionScene(robot, get_shape("rack-1", "area"))
    with pytest.raises(CollisionError, match=r"^the area at T_base_area intersects the robot's base: area:rack-1:"):
        rack.set_area_pose(make_pose(t=[0.2, 0.0, 0.0]))
    with pytest.raises(PoseError, match=r"^T_base_area has non-finite entries"):
        rack.set_area_pose(make_pose(t=[np.nan, 0.0, 0.0]))
    with pytest.raises(PoseError, match=r"^T_base_area rotation is not rigid"):
        rack.set_area_pose(np.diag([1.0, 2.0, 1.0, 1.0]))


def test_scene_inputs_and_order_of_set_up(robot, plate):
    with pytest.raises(CollisionConfigError, match=r"^the area must be a shape of kind 'area', got 'object'$"):
        CollisionScene(robot, plate)
    sc = CollisionScene(robot, get_shape("rack-1", "area"), plate)
    with pytest.raises(CollisionConfigError, match=r"^set the area's pose \(set_area_pose\) before checking$"):
        sc.check(VIPER_S850_READY_Q, "free")
    sc.set_area_pose(T_BASE_AREA)
    with pytest.raises(
        CollisionConfigError, match=r"^mode 'carry' holds the object: set the grasp \(set_grasp\) first$"
    ):
        sc.check(VIPER_S850_READY_Q, "carry")
    with pytest.raises(
        CollisionConfigError, match=r"^unknown collision mode 'hold'; valid: 'free', 'carry', 'insert', 'release'$"
    ):
        sc.check(VIPER_S850_READY_Q, "hold")
    with pytest.raises(
        CollisionConfigError, match=r"^gripper opening must be a number of metres in \[0, 0.05\], got 0.08$"
    ):
        sc.set_grasp(plate.grasp.T_object_tcp, 0.08)
    inside = plate.grasp.T_object_tcp.copy()
    inside[:3, 3] += inside[:3, 2] * 0.08  # the tcp 8 cm further in: the plate's rim inside the gripper's body
    with pytest.raises(
        CollisionError,
        match=r"^the grasp puts the object inside the gripper: held:plate:\w+ and "
        r"gripper_base_0 are \d+\.\d mm into each other",
    ):
        sc.set_grasp(inside, plate.grasp.width_m)


def test_held_object_is_checked_against_the_area_not_the_fingers(scene, ik, plate):
    # the tcp 2 cm above the rack's grid wire at y = 0: the held plate (rim pinched, hanging down
    # along the tcp's z) cuts through the grid
    grid = _wire_centre_base("grid_05")
    q = ik.solve(make_pose(DOWN, grid + [0.05, 0.0, 0.02]), VIPER_S850_READY_Q)
    carry = scene.check(q, "carry")
    assert any(c.first.startswith("held:plate:") and c.second.startswith("area:rack-1:") for c in carry)
    assert not any("finger" in c.first + c.second and "held:" in c.first + c.second for c in carry)
    assert not any(c.first.startswith("held:") for c in scene.check(q, "free"))  # nothing held in 'free'


# ------------------------------------------------------------------ paths
def test_path_check_agrees_with_pinocchio_full_check(scene, robot):
    rng = np.random.default_rng(7)
    q = rng.uniform(robot.limits.lower, robot.limits.upper, size=(60, 6))
    q[:20] = VIPER_S850_READY_Q + rng.normal(0.0, 0.3, size=(20, 6))  # some free ones
    q = np.clip(q, robot.limits.lower, robot.limits.upper)
    for mode in ("free", "carry", "release"):
        seen = {True: 0, False: 0}
        for row in q:
            full = scene.check(row, mode)
            got = first_collision(scene, row[None], mode)
            assert (got is None) == (not full), (mode, row)
            if got is not None:
                assert (got.first, got.second) in {(c.first, c.second) for c in full}
            seen[got is None] += 1
        assert seen[True] > 0 and seen[False] > 0


def test_checkpoints_bound_every_step(scene):
    reach = scene.reach_bounds("carry")
    assert np.all(np.diff(reach) <= 1e-12) and reach[0] > 1.0  # joint 1 carries everything, 1.6 m out
    q0, q1 = VIPER_S850_READY_Q, VIPER_S850_READY_Q + np.radians([90.0, 0.0, 0.0, 0.0, 0.0, 30.0])
    path = np.stack([q0, q1])  # one long step: subdivided
    t = np.array([0.0, 2.0])
    qs, ts = checkpoints(path, reach, 0.01, math.radians(1.0), t)
    steps = np.abs(np.diff(qs, axis=0))
    assert np.all(steps @ reach <= 0.01 + 1e-12) and np.all(steps.max(axis=1) <= math.radians(1.0) + 1e-12)
    assert np.allclose(qs[0], q0) and np.allclose(qs[-1], q1) and ts[0] == 0.0 and ts[-1] == 2.0
    bound = math.radians(90.0) * reach[0] + math.radians(30.0) * reach[5]  # [m], joints 1 and 6
    assert len(qs) == math.ceil(bound / 0.01) + 1
    assert np.all(np.diff(ts) > 0)


def test_sampled_path_reports_the_first_collision_with_its_time(scene, ik):
    wire = _wire_centre_base("rim_x+")
    q_above = ik.solve(make_pose(DOWN, wire + [0.0, 0.0, 0.10]), VIPER_S850_READY_Q)
    q_into = ik.solve(make_pose(DOWN, wire + [0.0, 0.0, 0.0]), q_above)
    traj = joint_trajectory(q_above, q_into, MotionLimits())
    s = traj.sample(500.0)
    hit = check_path(scene, s.q, "free", s.t)
    assert hit is not None and hit.second == "area:rack-1:rim_x+" and hit.first.startswith("finger_")
    assert 0.0 < hit.t_s < traj.duration_s and hit.distance_m < hit.clearance_m
    # every sample before the reported one is clear by the clearance, at full resolution
    before = s.q[s.t < hit.t_s - 0.01]
    assert all(scene.check(q, "free") == [] for q in before[:: max(1, len(before) // 20)])
    assert check_path(scene, s.q[:1], "free", s.t[:1]) is None
    with pytest.raises(CollisionError, match=r"^a path must be joint vectors \(K, 6\), got shape \(6,\)$"):
        check_path(scene, q_above, "free")


def test_straight_sweep_is_exact_for_thin_gaps(robot, ik):
    """A 30 cm line down onto the flat area's top: stopping 0.5 mm above it passes with the
    0.2 mm contact clearance and fails with 1 mm; going 1 mm further is a contact, however
    long the line (one swept volume, no sampling)."""
    mug = get_shape("mug", "object")
    T_base_flat = make_pose(t=[0.6, 0.0, 0.03])

    def scene_with(config: CollisionConfig | None) -> CollisionScene:
        sc = CollisionScene(robot, get_shape("flat", "area"), mug, config=config)
        sc.set_area_pose(T_base_flat)
        sc.set_grasp(mug.grasp.T_object_tcp, mug.grasp.width_m)
        return sc

    T_goal = T_base_flat @ make_pose(t=[0.0, 0.0, 0.0005]) @ mug.grasp.T_object_tcp  # upright, 0.5 mm above the top
    T_start = T_goal.copy()
    T_start[2, 3] += 0.30
    q_start = ik.solve(T_start, VIPER_S850_READY_Q)
    down = np.array([0.0, 0.0, -0.30])
    sc = scene_with(None)
    assert check_translation(sc, q_start, down, "insert") is None
    hit = check_translation(scene_with(CollisionConfig(contact_clearance_m=0.001)), q_start, down, "insert")
    assert hit is not None and hit.first.startswith("held:mug:") and hit.second == "area:flat:top"
    assert hit.s == pytest.approx(1.0 - 0.0005 / 0.30, abs=0.0002 / 0.30 + 1e-9)  # located on a 0.2 mm grid
    assert (
        hit.describe()
        == f"collision between {hit.first} and area:flat:top at s={hit.s:.3f} of the line (distance 0.90 mm, clearance 1.00 mm)"
    )
    deeper = check_translation(sc, q_start, down - [0.0, 0.0, 0.001], "insert")
    assert deeper is not None and deeper.distance_m < 0.0002 and deeper.s > 0.99
    with pytest.raises(CollisionError, match=r"^a translation must be 3 finite numbers \[m\], got"):
        check_translation(sc, q_start, [0.0, np.nan, 0.0], "insert")
