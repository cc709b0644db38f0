"""The board in the simulated cell: the gripper holds it, the simulated Bumblebee2 paints its
pattern, the generated poses are reachable and collision-free, and hand-eye from the rendered
views finds the configured T_base_camera."""

from __future__ import annotations

import numpy as np
import pytest

from placebot.calibration.detection import BoardDetector
from placebot.calibration.errors import DegenerateInputError
from placebot.calibration.hand_eye import refine_eye_to_hand
from placebot.calibration.held_board import BOARD_OBJECT, BoardMount
from placebot.calibration.poses import PoseGoals, calibration_visits, diverse, reachable_poses
from placebot.geometry.transforms import invert, make_pose, rotation_angle
from placebot.motion.collision.scene import CollisionScene
from placebot.motion.robot_model import VIPER_S850_READY_Q, RobotModel
from placebot.perception.config import CameraConfig
from placebot.physics._pybullet import pb
from placebot.shapes.registry import get_shape
from sim_backend.camera_node import painted_bodies
from sim_backend.cell import SimCell
from sim_backend.config import SimConfig
from sim_backend.stereo_camera import render_stereo, whiten

MOUNT = BoardMount()
T_BASE_AREA = make_pose(t=[0.5, 0.0, 0.03])  # config/placebot.toml's [areas.flat]


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel()


@pytest.fixture(scope="module")
def scene(robot: RobotModel) -> CollisionScene:
    s = CollisionScene(robot, get_shape("flat", "area"), MOUNT.shape())
    s.set_area_pose(T_BASE_AREA)
    s.set_grasp(MOUNT.T_board_tcp(), MOUNT.thickness_m)
    return s


def camera() -> tuple[CameraConfig, np.ndarray]:
    cfg = CameraConfig()
    return cfg, np.array([[cfg.fx_px, 0.0, cfg.cx_px], [0.0, cfg.fx_px, cfg.cy_px], [0.0, 0.0, 1.0]])


def test_the_board_is_a_graspable_object_in_the_board_frame() -> None:
    shape = MOUNT.shape()
    assert shape.name == BOARD_OBJECT and shape.grasp.width_m == MOUNT.thickness_m
    assert np.allclose(shape.bounds, [[-0.01, -0.01, 0.0], [0.29, 0.26, 0.006]])
    assert np.allclose(MOUNT.T_tool_board() @ MOUNT.T_board_tcp(), np.eye(4))


def test_generated_poses_are_reachable_diverse_and_planned(robot: RobotModel, scene: CollisionScene) -> None:
    cfg, K = camera()
    size = (cfg.width_px, cfg.height_px)
    goals = PoseGoals(count=6, candidates=60, seed=1)
    found = reachable_poses(robot, scene, cfg.pose(), K, size, MOUNT, VIPER_S850_READY_Q, goals)
    assert len(found) >= 20
    for p in found:
        assert not scene.check(p.q, "carry")
        assert np.allclose(p.T_base_tool, cfg.pose() @ p.T_camera_board @ MOUNT.T_board_tcp(), atol=1e-6)
    chosen = diverse(found, 6)
    R = [p.T_base_tool[:3, :3] for p in chosen]
    closest = min(rotation_angle(a, b) for i, a in enumerate(R) for b in R[i + 1 :])
    assert np.rad2deg(closest) > 5.0
    visits = calibration_visits(robot, scene, cfg.pose(), K, size, MOUNT, VIPER_S850_READY_Q, goals)
    assert 3 <= len(visits) <= 6
    assert np.abs(visits[0].trajectory.position_rad[0] - VIPER_S850_READY_Q).max() < 1e-9
    for a, b in zip(visits, visits[1:]):
        assert np.abs(b.trajectory.position_rad[0] - a.pose.q).max() < 1e-9


def test_a_camera_that_sees_no_reachable_pose_is_told_what_to_check(robot: RobotModel, scene: CollisionScene) -> None:
    cfg, K = camera()
    away = make_pose(t=[3.0, 3.0, 3.0]) @ cfg.pose()  # 5 m away: nothing is reachable
    with pytest.raises(DegenerateInputError) as exc:
        calibration_visits(robot, scene, away, K, (648, 488), MOUNT, VIPER_S850_READY_Q, PoseGoals(candidates=20))
    assert str(exc.value).startswith("only 0 of 20 candidate poses show the board to the camera and can be reached")


@pytest.mark.slow
def test_hand_eye_from_the_simulated_camera_finds_its_pose(robot: RobotModel, scene: CollisionScene) -> None:
    cfg, K = camera()
    found = reachable_poses(robot, scene, cfg.pose(), K, (648, 488), MOUNT, VIPER_S850_READY_Q, PoseGoals(seed=2))
    cell = SimCell(SimConfig(object=BOARD_OBJECT, area="flat"), MOUNT.shape(), get_shape("flat", "area"), T_BASE_AREA)
    try:
        whiten(cell.client_id)
        paint = painted_bodies(cell)
        detector = BoardDetector(MOUNT.board)
        A, dets = [], []
        for i, pose in enumerate(diverse(found, 8)):
            for j, q in zip(cell._arm, pose.q):
                pb.resetJointState(cell.robot, j, float(q), 0.0, physicsClientId=cell.client_id)
            cell.world.set_pose(cell.object_body, cell.T_base_tcp() @ MOUNT.T_tool_board())
            det = detector.detect(render_stereo(cell.client_id, cfg, 0.0, i, paint).frame.left)
            assert det.count == MOUNT.board.num_corners, i
            A.append(robot.fk(pose.q, "tcp"))
            dets.append(det)
    finally:
        cell.close()
    result = refine_eye_to_hand([f"p{i}" for i in range(len(A))], A, dets, K, np.zeros(5))
    T = cfg.pose()
    assert np.linalg.norm(result.T_base_camera[:3, 3] - T[:3, 3]) < 1e-3
    assert np.rad2deg(rotation_angle(result.T_base_camera[:3, :3], T[:3, :3])) < 0.2
    assert np.abs(result.T_tool_board - invert(MOUNT.T_board_tcp())).max() < 1e-3
    assert result.rms_px < 0.3
