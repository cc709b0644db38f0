"""Eye-to-hand calibration at the cell: drive the arm through the generated poses (or read
recorded ones), capture the board at each, solve ``T_base_camera`` and ``T_tool_board``.

The camera the solution is in: for raw frames (the real Bumblebee2) the left camera's own
optical frame, with the stereo calibration's ``K1``, ``D1``; for rectified frames (the simulated
camera: an ideal pinhole pair) the frame's intrinsics and no distortion, and an ideal stereo
calibration of that pair is what the files record.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
from tqdm import tqdm

from calibration.capture import capture_frame
from calibration.recorded import PoseView, write_view
from placebot.calibration.board import BoardSpec
from placebot.calibration.detection import BoardDetector, Detection
from placebot.calibration.errors import DegenerateInputError
from placebot.calibration.hand_eye import HandEyeResult, refine_eye_to_hand
from placebot.calibration.held_board import BoardMount
from placebot.calibration.poses import PoseGoals, calibration_visits
from placebot.calibration.stereo import CameraModel, StereoCalibration, check_image_sizes
from placebot.calibration.stereo_views import StereoPair, reasons_summary
from placebot.calibration.views import ViewFilter, ViewVerdict, select_views
from placebot.devices.camera import StereoFrame, StereoIntrinsics
from placebot.devices.camera_protocol import CameraKeys
from placebot.devices.zenoh_arm import ZenohArm
from placebot.motion.collision.scene import CollisionScene
from placebot.motion.robot_model import RobotModel

log = logging.getLogger(__name__)


def ideal_stereo(k: StereoIntrinsics, size: tuple[int, int]) -> StereoCalibration:
    """The calibration of an ideal rectified pair (what the simulated camera reports): both
    cameras ``K``, no distortion, the right one ``baseline_m`` along the left's x axis."""
    K = k.K()
    D = np.zeros(5)
    R = np.eye(3)
    T = np.array([-k.baseline_m, 0.0, 0.0])
    R1, R2, P1, P2, Q, _, _ = cv2.stereoRectify(
        K, D, K, D, size, R, T.reshape(3, 1), flags=cv2.CALIB_ZERO_DISPARITY, alpha=0
    )
    tx = np.array([[0.0, -T[2], T[1]], [T[2], 0.0, -T[0]], [-T[1], T[0], 0.0]])
    E = tx @ R
    Kinv = np.linalg.inv(K)
    F = Kinv.T @ E @ Kinv
    cam = CameraModel(K, D, size, 0.0)
    return StereoCalibration(cam, cam, R, T, E, F, R1, R2, P1, P2, Q, 0.0)


@dataclass(frozen=True, eq=False)
class HandEyeRun:
    """The solution, the verdict on every view, and the views' names and detections used."""

    result: HandEyeResult
    verdicts: list[ViewVerdict]


def solve_views(views: list[PoseView], board: BoardSpec, K: np.ndarray, D: np.ndarray, filt: ViewFilter) -> HandEyeRun:
    """Hand-eye from views with their tool poses: the board in each left image, views rejected
    with a reason, then :func:`refine_eye_to_hand`; :class:`DegenerateInputError` saying what to do."""
    names = [v.pair.name for v in views]
    check_image_sizes([(v.pair.left.shape[1], v.pair.left.shape[0]) for v in views], names)
    detector = BoardDetector(board)
    dets: list[Detection] = [
        detector.detect(v.pair.left) for v in tqdm(views, desc="detecting", unit="view", disable=True)
    ]
    if not any(d.count for d in dets):
        raise DegenerateInputError(
            f"the board was never seen in any of the {len(views)} views; check the board definition "
            f"({board.kind}, {board.squares_x}x{board.squares_y} squares of {board.square_m * 1e3:g} mm, "
            f"{board.dictionary}), that it faces the camera and is lit"
        )
    no_duplicates = filt.model_copy(update={"duplicate_px": 0.0})  # the robot's pose tells views apart
    verdicts = select_views([v.pair.left for v in views], dets, names, no_duplicates)
    keep = [v.index for v in verdicts if v.kept]
    if not keep:
        raise DegenerateInputError(f"all {len(views)} views were rejected ({reasons_summary(verdicts)})")
    result = refine_eye_to_hand(
        [names[i] for i in keep], [views[i].T_base_tool for i in keep], [dets[i] for i in keep], K, D
    )
    return HandEyeRun(result, verdicts)


@dataclass(frozen=True)
class CellLinks:
    """What a run talks to: an open Zenoh ``session``, the arm node's client, the camera's keys."""

    session: Any
    arm: ZenohArm
    camera: CameraKeys
    capture_timeout_s: float = 10.0
    settle_s: float = 0.3


def frame_intrinsics(frame: StereoFrame, stereo: StereoCalibration | None) -> tuple[np.ndarray, np.ndarray]:
    """K, D of the left image of ``frame``: its own for a rectified frame, else the stereo
    calibration's (needed: raw frames are distorted)."""
    if frame.rectified:
        if frame.intrinsics is None:
            raise DegenerateInputError("the camera sent a rectified frame without intrinsics")
        return frame.intrinsics.K(), np.zeros(5)
    if stereo is None:
        raise DegenerateInputError(
            "the camera sends raw (unrectified) frames: give the stereo calibration (--stereo FILE from "
            "'placebot calibrate stereo') so that hand-eye knows its intrinsics"
        )
    return stereo.left.K, stereo.left.D


def drive_and_capture(
    links: CellLinks,
    robot: RobotModel,
    scene: CollisionScene,
    T_base_camera_guess: np.ndarray,
    mount: BoardMount,
    goals: PoseGoals,
    stereo: StereoCalibration | None,
    record_dir: str | None = None,
    progress: bool = True,
) -> tuple[list[PoseView], StereoFrame]:
    """Visit the generated poses and capture the board at each; returns the views (tool pose
    from the arm's joint state at capture) and the first frame (for its intrinsics)."""
    first = capture_frame(links.session, links.camera, links.capture_timeout_s)
    K, _ = frame_intrinsics(first, stereo)
    size = (first.left.shape[1], first.left.shape[0])
    q0 = np.asarray(links.arm.joint_state().position_rad, float)
    visits = calibration_visits(robot, scene, T_base_camera_guess, K, size, mount, q0, goals)
    log.info("%d calibration poses planned", len(visits))
    views = []
    for i, visit in enumerate(tqdm(visits, desc="calibration poses", unit="pose", disable=not progress)):
        links.arm.execute(visit.trajectory)
        time.sleep(links.settle_s)
        q = np.asarray(links.arm.joint_state().position_rad, float)
        frame = capture_frame(links.session, links.camera, links.capture_timeout_s)
        view = PoseView(StereoPair(f"pose-{i:03d}", frame.left, frame.right), robot.fk(q, "tcp"), q)
        if record_dir:
            write_view(record_dir, view)
        views.append(view)
    return views, first
