"""The poses the arm is driven through for eye-to-hand calibration: diverse, reachable,
collision-free, with the whole board in the camera's view.

Candidates are drawn (seeded) in the camera's frame: the board's centre at ``distance_m`` [m]
in front of the camera, spread over the image, the board facing the camera turned by
``min_tilt_deg`` .. ``max_tilt_deg`` [deg] about a random axis, upside down (its handle up, so
that the gripper holds it from above) and spun about its normal by up to ``max_spin_deg``. Each candidate's tcp pose is solved by the arm's inverse kinematics (the joint
solution nearest the previous pose) and kept when the configuration (the arm, the table, the
placing area and the held board) is free of collisions. From the kept ones, ``count`` are chosen
greedily (twice ``count``), each the farthest in rotation from those already chosen (diverse
rotations make hand-eye well conditioned), then visited in nearest-neighbour order; every joint motion between two is a
Ruckig trajectory checked for collisions along its path (a pose whose motion collides is dropped); the first ``count`` planned are the tour.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from placebot.calibration.errors import DegenerateInputError
from placebot.calibration.hand_eye import exp_rotation
from placebot.calibration.held_board import BoardMount
from placebot.devices.trajectory import JointTrajectory
from placebot.geometry.transforms import make_pose, rotation_angle
from placebot.motion.collision.path import check_path
from placebot.motion.collision.scene import CollisionScene
from placebot.motion.errors import MotionError
from placebot.motion.ik import InverseKinematics
from placebot.motion.limits_config import MotionLimits
from placebot.motion.robot_model import RobotModel
from placebot.motion.trajectory import joint_trajectory

log = logging.getLogger(__name__)
MODE = "carry"


class PoseGoals(BaseModel):
    """How the calibration poses are drawn."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    count: int = Field(default=20, ge=3, le=200, description="poses to visit")
    candidates: int = Field(default=300, ge=10, le=10000, description="candidates drawn")
    seed: int = Field(default=0, ge=0)
    distance_m: tuple[float, float] = Field(default=(0.6, 0.85), description="board centre from the camera [m]")
    min_tilt_deg: float = Field(default=10.0, ge=0.0, le=80.0)
    max_tilt_deg: float = Field(default=35.0, ge=0.0, le=80.0)
    max_spin_deg: float = Field(default=30.0, ge=0.0, le=180.0)
    image_fraction: float = Field(default=0.5, gt=0.0, le=1.0, description="share of the image the centres spread over")
    speed_scale: float = Field(default=0.5, gt=0.0, le=1.0, description="of the arm's speed limits")


@dataclass(frozen=True, eq=False)
class CalibrationPose:
    """One pose: joints ``q`` (6,) [rad], the tcp pose and the board's expected pose in the camera."""

    q: np.ndarray
    T_base_tool: np.ndarray
    T_camera_board: np.ndarray


def _candidate(rng: np.random.Generator, goals: PoseGoals, K: np.ndarray, size: tuple[int, int], mount: BoardMount):
    w, h = size
    z = rng.uniform(*goals.distance_m)
    f = goals.image_fraction
    u = rng.uniform((0.5 - f / 2) * w, (0.5 + f / 2) * w)
    v = rng.uniform((0.5 - f / 2) * h, (0.5 + f / 2) * h)
    centre = np.array([(u - K[0, 2]) / K[0, 0] * z, (v - K[1, 2]) / K[1, 1] * z, z])
    axis = rng.normal(size=3)
    axis[2] = 0.0
    tilt = np.deg2rad(rng.uniform(goals.min_tilt_deg, goals.max_tilt_deg))
    spin = np.pi + np.deg2rad(rng.uniform(-goals.max_spin_deg, goals.max_spin_deg))  # the handle up: held from above
    R = exp_rotation(axis / np.linalg.norm(axis) * tilt) @ exp_rotation(np.array([0.0, 0.0, spin]))
    bw, bh = mount.board.size_m
    return make_pose(R, centre - R @ np.array([bw / 2, bh / 2, 0.0]))


def in_view(
    T_camera_board: np.ndarray, K: np.ndarray, size: tuple[int, int], mount: BoardMount, margin_px: float
) -> bool:
    """Whether the board's pattern lies ``margin_px`` [px] inside the image, in front of the camera."""
    bw, bh = mount.board.size_m
    corners = np.array([[0, 0, 0], [bw, 0, 0], [bw, bh, 0], [0, bh, 0]], float)
    p = corners @ T_camera_board[:3, :3].T + T_camera_board[:3, 3]
    if np.any(p[:, 2] < 0.1):
        return False
    uv = (p[:, :2] / p[:, 2:3]) * np.diag(K)[:2] + K[:2, 2]
    return bool(np.all((uv >= margin_px) & (uv <= np.array(size) - margin_px)))


def reachable_poses(
    robot: RobotModel,
    scene: CollisionScene,
    T_base_camera: np.ndarray,
    K: np.ndarray,
    size: tuple[int, int],
    mount: BoardMount,
    q_start: np.ndarray,
    goals: PoseGoals,
) -> list[CalibrationPose]:
    """Every drawn candidate that is in view, reachable and collision-free (see the module)."""
    ik = InverseKinematics(robot)
    rng = np.random.default_rng(goals.seed)
    T_board_tcp = mount.T_board_tcp()
    out: list[CalibrationPose] = []
    for _ in range(goals.candidates):
        T_camera_board = _candidate(rng, goals, K, size, mount)
        if not in_view(T_camera_board, K, size, mount, 15.0):
            continue
        T_base_tool = T_base_camera @ T_camera_board @ T_board_tcp
        try:
            q = ik.solve(T_base_tool, q_start, frame="tcp")
        except MotionError:
            continue
        if scene.check(q, MODE):
            continue
        out.append(CalibrationPose(q, robot.fk(q, "tcp"), T_camera_board))
    return out


def diverse(poses: list[CalibrationPose], count: int) -> list[CalibrationPose]:
    """``count`` poses, each chosen farthest in rotation (then position) from those chosen."""
    if not poses:
        return []
    R = np.stack([p.T_base_tool[:3, :3] for p in poses])
    t = np.stack([p.T_base_tool[:3, 3] for p in poses])
    chosen = [0]
    dist = rotation_angle(R[0], R) + 0.5 * np.linalg.norm(t - t[0], axis=1)
    while len(chosen) < min(count, len(poses)):
        k = int(np.argmax(dist))
        chosen.append(k)
        dist = np.minimum(dist, rotation_angle(R[k], R) + 0.5 * np.linalg.norm(t - t[k], axis=1))
    return [poses[i] for i in chosen]


def visiting_order(poses: list[CalibrationPose], q_start: np.ndarray) -> list[CalibrationPose]:
    """Nearest neighbour in joint space from ``q_start``."""
    left, order, q = list(poses), [], q_start
    while left:
        k = int(np.argmin([np.abs(p.q - q).max() for p in left]))
        order.append(left.pop(k))
        q = order[-1].q
    return order


@dataclass(frozen=True, eq=False)
class PlannedVisit:
    """A pose and the trajectory that brings the arm there from the previous one."""

    pose: CalibrationPose
    trajectory: JointTrajectory


def plan_visits(
    robot: RobotModel, scene: CollisionScene, poses: list[CalibrationPose], q_start: np.ndarray, goals: PoseGoals
) -> list[PlannedVisit]:
    """The trajectories through ``poses`` in order, each collision-checked; poses whose motion
    collides or fails are skipped."""
    limits = MotionLimits(speed_scale=goals.speed_scale)
    lo, hi = robot.limits.lower, robot.limits.upper
    visits, q = [], np.asarray(q_start, float)
    for pose in poses:
        try:
            traj = joint_trajectory(q, pose.q, limits, q_min=lo, q_max=hi)
        except MotionError as exc:
            log.info("pose skipped: %s", exc)
            continue
        s = traj.sample(limits.rate_hz)
        hit = check_path(scene, s.q, MODE, s.t)
        if hit is not None:
            log.info("pose skipped: its motion collides (%s)", hit.describe())
            continue
        visits.append(PlannedVisit(pose, JointTrajectory(tuple(robot.joint_names), s.t, s.q, s.qd)))
        q = pose.q
    return visits


def calibration_visits(
    robot: RobotModel,
    scene: CollisionScene,
    T_base_camera: np.ndarray,
    K: np.ndarray,
    size: tuple[int, int],
    mount: BoardMount,
    q_start: np.ndarray,
    goals: PoseGoals,
) -> list[PlannedVisit]:
    """The planned tour of calibration poses; :class:`DegenerateInputError` when fewer than 3
    poses can be reached (move the camera, or widen the goals)."""
    found = reachable_poses(robot, scene, T_base_camera, K, size, mount, q_start, goals)
    # twice as many as needed, in case some motions collide; the first ``count`` planned are kept
    tour = visiting_order(diverse(found, 2 * goals.count), q_start)
    visits = plan_visits(robot, scene, tour, q_start, goals)[: goals.count]
    if len(visits) < 3:
        raise DegenerateInputError(
            f"only {len(visits)} of {goals.candidates} candidate poses show the board to the camera and can be "
            "reached without collision; check [camera] T_base_camera (roughly right is enough) and the board "
            "mount, or widen the pose goals (distance_m, max_tilt_deg)"
        )
    return visits
