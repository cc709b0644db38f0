"""The Viper s850 URDFs of robot/urdf/: up to date, loadable in Pinocchio and PyBullet, and the
same kinematics as the DH table of the hardware spec."""

from __future__ import annotations

import importlib.util
import math
import sys

import numpy as np
import pinocchio as pin
import pytest
from dh_reference import dh_fk

from placebot.geometry.transforms import matrix_from_quat
from placebot.motion.kinematics import VIPER_S850_DH
from placebot.motion.limits import VIPER_S850_JOINT_LIMITS, VIPER_S850_JOINT_NAMES
from placebot.motion.robot_model import URDF_DIR, VIPER_S850_READY_Q
from placebot.physics._pybullet import connect_direct, pb

FILES = ("viper_s850.urdf", "gripper.urdf", "viper_s850_gripper.urdf")


def _generator():
    spec = importlib.util.spec_from_file_location("viper_urdf_generate", URDF_DIR / "generate.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # its dataclasses look their module up while the file runs
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def gen():
    return _generator()


@pytest.fixture(scope="module")
def arm():
    return pin.buildModelFromUrdf(str(URDF_DIR / "viper_s850.urdf"))


@pytest.fixture(scope="module")
def bullet():
    cid = connect_direct()
    assert cid >= 0
    yield cid
    pb.disconnect(cid)


def _random_q(n: int, seed: int) -> np.ndarray:
    L = VIPER_S850_JOINT_LIMITS
    return np.random.default_rng(seed).uniform(L.lower, L.upper, size=(n, 6))


def test_committed_files_are_what_the_generator_writes(gen, tmp_path):
    for name, make in gen.FILES.items():
        assert (URDF_DIR / name).read_text(encoding="utf-8") == make(), f"{name} is stale: run robot/urdf/generate.py"
    assert gen.main(["--check"]) == 0
    (tmp_path / "viper_s850.urdf").write_text("<robot/>", encoding="utf-8")
    assert gen.main(["--check", "--out", str(tmp_path)]) == 1
    assert gen.main(["--out", str(tmp_path)]) == 0
    assert gen.main(["--check", "--out", str(tmp_path)]) == 0


def test_joint_origins_fold_the_theta_offsets(gen):
    o = gen.joint_origins()
    assert np.allclose(o[0], np.eye(4))
    # joint 3: a2 along x, then the -pi offset about z
    assert np.allclose(o[2][:3, 3], [0.365, 0, 0]) and np.allclose(o[2][:3, :3], np.diag([-1.0, -1.0, 1.0]))
    # joint 6: alpha5 = -pi/2 about x, then the -pi offset about z
    Rx = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])
    assert np.allclose(o[5][:3, :3], Rx @ np.diag([-1.0, -1.0, 1.0]))
    assert np.allclose(o[6], [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.08], [0, 0, 0, 1]])
    R = o[5][:3, :3]
    assert np.allclose(gen._rot(gen.rpy_from_matrix(R)), R, atol=1e-15)


def test_loads_in_pinocchio_with_collision_geometry():
    for name in FILES:
        path = str(URDF_DIR / name)
        model = pin.buildModelFromUrdf(path)
        geom = pin.buildGeomFromUrdf(model, path, pin.GeometryType.COLLISION)
        visual = pin.buildGeomFromUrdf(model, path, pin.GeometryType.VISUAL)
        assert geom.ngeoms == visual.ngeoms > 0
        frames = {f.name for f in model.frames}
        if name != "gripper.urdf":
            assert tuple(model.names)[1:7] == VIPER_S850_JOINT_NAMES and "tool0" in frames
        if name != "viper_s850.urdf":
            assert {"tcp", "gripper_base", "finger_left", "finger_right"} <= frames
    model = pin.buildModelFromUrdf(str(URDF_DIR / "viper_s850_gripper.urdf"))
    assert model.nq == 8 and tuple(model.names)[7:] == ("finger_left_joint", "finger_right_joint")
    assert model.lowerPositionLimit[6:].tolist() == [0.0, 0.0]
    assert model.upperPositionLimit[6:].tolist() == [0.025, 0.025]


def test_limits_and_masses(arm):
    L = VIPER_S850_JOINT_LIMITS
    assert np.allclose(np.degrees(arm.lowerPositionLimit), [-170, -190, -29, -190, -120, -360], atol=1e-12)
    assert np.allclose(np.degrees(arm.upperPositionLimit), [170, 45, 256, 190, 120, 360], atol=1e-12)
    assert np.allclose(np.degrees(arm.velocityLimit), [250, 250, 250, 375, 375, 600], atol=1e-12)
    assert np.array_equal(arm.lowerPositionLimit, L.lower) and np.array_equal(arm.velocityLimit, L.velocity)
    assert np.all(arm.effortLimit > 0)
    # the moving links (base_link is fixed to the universe): 6.5 + 5.5 + 3.5 + 2.5 + 1.2 + 0.3 kg + 1 g for tool0
    masses = [arm.inertias[i].mass for i in range(1, arm.njoints)]
    assert sum(masses) == pytest.approx(19.501)
    for I in arm.inertias[1:]:
        assert np.all(np.linalg.eigvalsh(I.inertia) > 0)


@pytest.mark.parametrize("name", ["viper_s850.urdf", "viper_s850_gripper.urdf"])
def test_pinocchio_fk_equals_dh_fk(name):
    model = pin.buildModelFromUrdf(str(URDF_DIR / name))
    data = model.createData()
    fid = model.getFrameId("tool0", pin.FrameType.BODY)
    Q = _random_q(300, seed=11)
    dh = dh_fk(Q)
    for q, T in zip(Q, dh):
        full = np.concatenate([q, np.zeros(model.nq - 6)])
        pin.framesForwardKinematics(model, data, full)
        assert np.abs(data.oMf[fid].homogeneous - T).max() < 1e-9
    # the table is the spec's, and known poses come out by hand: q = 0 has the forearm up
    assert VIPER_S850_DH.a_m == (0.075, 0.365, 0.090, 0.0, 0.0, 0.0)
    assert VIPER_S850_DH.d_m == (0.335, 0.0, 0.0, 0.405, 0.0, 0.0)
    assert np.allclose(dh_fk(np.zeros(6))[:3, 3], [0.075 + 0.365 - 0.090, 0.0, 0.335 + 0.405 + 0.080])


def _bullet_links(cid: int, body: int) -> dict[str, int]:
    return {
        pb.getJointInfo(body, j, physicsClientId=cid)[12].decode(): j
        for j in range(pb.getNumJoints(body, physicsClientId=cid))
    }


def _bullet_pose(cid: int, body: int, link: int) -> np.ndarray:
    s = pb.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=cid)
    T = np.eye(4)
    T[:3, :3] = matrix_from_quat(s[5])
    T[:3, 3] = s[4]
    return T


def test_pybullet_loads_and_agrees_with_pinocchio(bullet):
    model = pin.buildModelFromUrdf(str(URDF_DIR / "viper_s850_gripper.urdf"))
    data = model.createData()
    body = pb.loadURDF(str(URDF_DIR / "viper_s850_gripper.urdf"), useFixedBase=True, physicsClientId=bullet)
    links = _bullet_links(bullet, body)
    assert set(links) == {
        "link_1",
        "link_2",
        "link_3",
        "link_4",
        "link_5",
        "link_6",
        "tool0",
        "gripper_base",
        "tcp",
        "finger_left",
        "finger_right",
    }
    joints = {pb.getJointInfo(body, j, physicsClientId=bullet)[1].decode(): j for j in links.values()}
    # frame links keep their 1 g (PyBullet gives a link without <inertial> 1 kg)
    assert pb.getDynamicsInfo(body, links["tool0"], physicsClientId=bullet)[0] == pytest.approx(0.001)
    info = pb.getJointInfo(body, joints["joint_2"], physicsClientId=bullet)
    assert (info[8], info[9], info[11]) == pytest.approx((math.radians(-190), math.radians(45), math.radians(250)))
    info = pb.getJointInfo(body, joints["finger_left_joint"], physicsClientId=bullet)
    assert info[2] == pb.JOINT_PRISMATIC and (info[8], info[9]) == pytest.approx((0.0, 0.025))
    fids = {n: model.getFrameId(n, pin.FrameType.BODY) for n in ("tool0", "tcp", "finger_left", "link_3")}
    for q in np.vstack([_random_q(60, seed=12), VIPER_S850_READY_Q]):
        fingers = (0.01, 0.02)
        for j, v in zip(VIPER_S850_JOINT_NAMES, q):
            pb.resetJointState(body, joints[j], v, physicsClientId=bullet)
        for j, v in zip(("finger_left_joint", "finger_right_joint"), fingers):
            pb.resetJointState(body, joints[j], v, physicsClientId=bullet)
        pin.framesForwardKinematics(model, data, np.concatenate([q, fingers]))
        for name, fid in fids.items():
            assert np.abs(_bullet_pose(bullet, body, links[name]) - data.oMf[fid].homogeneous).max() < 1e-6, name
        T_tool0 = data.oMf[fids["tool0"]].homogeneous
        assert np.allclose(
            np.linalg.inv(T_tool0) @ data.oMf[fids["tcp"]].homogeneous,
            [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.12], [0, 0, 0, 1]],
            atol=1e-12,
        )
        # the left finger's frame has moved 0.01 m along the gripper's +y
        assert np.allclose(
            (np.linalg.inv(T_tool0) @ data.oMf[fids["finger_left"]].homogeneous)[:3, 3], [0, 0.01, 0], atol=1e-12
        )
    for name in ("viper_s850.urdf", "gripper.urdf"):
        assert pb.loadURDF(str(URDF_DIR / name), useFixedBase=True, physicsClientId=bullet) >= 0


def _non_adjacent_collisions(q: np.ndarray) -> list[tuple[str, str]]:
    path = str(URDF_DIR / "viper_s850_gripper.urdf")
    model = pin.buildModelFromUrdf(path)
    geom = pin.buildGeomFromUrdf(model, path, pin.GeometryType.COLLISION)
    bodies = [g.parentJoint for g in geom.geometryObjects]
    for i in range(geom.ngeoms):
        for j in range(i + 1, geom.ngeoms):
            if abs(bodies[i] - bodies[j]) > 1 and max(bodies[i], bodies[j]) <= 6:
                geom.addCollisionPair(pin.CollisionPair(i, j))
    data, gdata = model.createData(), pin.GeometryData(geom)
    pin.computeCollisions(model, data, geom, gdata, np.concatenate([q, [0.025, 0.025]]), False)
    names = [g.name for g in geom.geometryObjects]
    return [
        (names[p.first], names[p.second])
        for p, r in zip(geom.collisionPairs, gdata.collisionResults)
        if r.isCollision()
    ]


def test_collision_geometry_is_clear_where_the_arm_is_and_hits_where_it_folds():
    for q_deg in (
        [0, 0, 0, 0, 0, 0],
        [0, -90, 180, 0, 90, 0],
        [0, -90, 180, 0, -120, 0],
        [0, -90, 180, 0, 120, 0],
        [0, -45, 135, 0, 90, 0],
    ):
        assert _non_adjacent_collisions(np.radians(q_deg)) == [], q_deg
    # the forearm folded down into the turret and the base
    hits = _non_adjacent_collisions(np.radians([0, 30, 256, 0, 0, 0]))
    assert ("base_link_0", "link_4_0") in hits and ("link_1_0", "link_4_0") in hits
