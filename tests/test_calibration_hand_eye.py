"""The eye-to-hand solver (Park & Martin, then reprojection refinement) against the truth and
against OpenCV's own calibrateHandEye / calibrateRobotWorldHandEye on the same data."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from calibration.synthetic import BoardRenderer, PinholeCamera, board_in_view
from placebot.calibration.board import BoardSpec
from placebot.calibration.detection import BoardDetector
from placebot.calibration.errors import DegenerateInputError
from placebot.calibration.hand_eye import (
    exp_rotation,
    refine_eye_to_hand,
    solve_eye_to_hand,
)
from placebot.geometry.transforms import invert, make_pose, rot_x, rot_y, rotation_angle

# The camera 1.2 m in front of the base, 0.7 m up, looking back and down at the arm.
T_BASE_CAMERA = make_pose(
    np.array([[0.0, -0.5, 0.8660254], [-1.0, 0.0, 0.0], [0.0, -0.8660254, -0.5]]), [1.2, 0.1, 0.7]
)
T_BASE_CAMERA[:3, :3] = np.linalg.qr(T_BASE_CAMERA[:3, :3])[0] * np.sign(
    np.diag(np.linalg.qr(T_BASE_CAMERA[:3, :3])[1])
)
T_TOOL_BOARD = make_pose(rot_y(np.pi) @ rot_x(0.1), [-0.10, -0.14, 0.05])
K = np.array([[493.0, 0.0, 324.0], [0.0, 493.0, 244.0], [0.0, 0.0, 1.0]])
CAMERA = PinholeCamera(K, np.zeros(5), (648, 488))
BOARD = BoardSpec()


def _rigid(R: np.ndarray) -> np.ndarray:
    U, _, Vt = np.linalg.svd(R)
    return U @ Vt


def tool_poses(count: int, seed: int, T_base_camera: np.ndarray = T_BASE_CAMERA) -> list[np.ndarray]:
    """Tool poses that show the whole board to the camera, turned up to 35 deg (seeded)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        # the board faces the camera: its z axis (into the board) along the camera's optical axis
        T_camera_board = make_pose(
            exp_rotation(rng.normal(size=3) * np.deg2rad(18)), [rng.uniform(-0.2, 0.05), rng.uniform(-0.15, 0.0), 0.75]
        )
        A = T_base_camera @ T_camera_board @ invert(T_TOOL_BOARD)
        if board_in_view(CAMERA, BOARD, T_camera_board, 10):
            out.append(A)
    return out


def noisy(T: np.ndarray, rng: np.random.Generator, t_std_m: float, r_std_rad: float) -> np.ndarray:
    return make_pose(exp_rotation(rng.normal(size=3) * r_std_rad) @ T[:3, :3], T[:3, 3] + rng.normal(size=3) * t_std_m)


def error(T_a: np.ndarray, T_b: np.ndarray) -> tuple[float, float]:
    """Translation [mm] and rotation [deg] between two poses."""
    return 1e3 * float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3])), float(
        np.rad2deg(rotation_angle(T_a[:3, :3], T_b[:3, :3]))
    )


def test_the_test_camera_is_rigid() -> None:
    R = T_BASE_CAMERA[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.linalg.det(R) > 0


def test_closed_form_recovers_exact_poses() -> None:
    A = tool_poses(8, seed=1)
    B = [invert(T_BASE_CAMERA) @ a @ T_TOOL_BOARD for a in A]
    Y, X = solve_eye_to_hand(A, B)
    assert np.abs(Y - T_BASE_CAMERA).max() < 1e-9
    assert np.abs(X - T_TOOL_BOARD).max() < 1e-9


def test_agrees_with_opencv_calibrate_hand_eye() -> None:
    """OpenCV 5.1's wheel has calibrateHandEye (the 5.0 wheels lacked it): this test fails if
    it goes missing again, so that the cross-check cannot silently disappear."""
    assert hasattr(cv2, "calibrateHandEye"), "cv2.calibrateHandEye is missing from this OpenCV build"
    rng = np.random.default_rng(2)
    A = [noisy(a, rng, 0.0003, 0.0005) for a in tool_poses(15, seed=2)]
    B = [noisy(invert(T_BASE_CAMERA) @ a @ T_TOOL_BOARD, rng, 0.0005, 0.001) for a in A]
    Y, _ = solve_eye_to_hand(A, B)
    # eye-to-hand with OpenCV: pass the base in the gripper's frame; it returns the camera in the base
    T_tool_base = [invert(a) for a in A]
    R, t = cv2.calibrateHandEye(
        [T[:3, :3] for T in T_tool_base],
        [T[:3, 3] for T in T_tool_base],
        [T[:3, :3] for T in B],
        [T[:3, 3] for T in B],
        method=cv2.CALIB_HAND_EYE_PARK,
    )
    cv_Y = make_pose(R, t.ravel())
    dt, dr = error(Y, cv_Y)
    assert dt < 0.5 and dr < 0.05  # the same method: the same answer, up to how the translation is averaged
    assert error(Y, T_BASE_CAMERA)[0] < 5.0
    R, t = cv2.calibrateHandEye(
        [T[:3, :3] for T in T_tool_base],
        [T[:3, 3] for T in T_tool_base],
        [T[:3, :3] for T in B],
        [T[:3, 3] for T in B],
        method=cv2.CALIB_HAND_EYE_TSAI,
    )
    dt, dr = error(Y, make_pose(R, t.ravel()))
    assert dt < 5.0 and dr < 0.3


def test_agrees_with_opencv_robot_world_hand_eye() -> None:
    """calibrateRobotWorldHandEye solves both unknowns at once: with the board as its 'camera' and
    our camera as its 'world', its base-to-world is our T_camera_base."""
    assert hasattr(cv2, "calibrateRobotWorldHandEye"), (
        "cv2.calibrateRobotWorldHandEye is missing from this OpenCV build"
    )
    A = tool_poses(10, seed=3)
    B = [invert(T_BASE_CAMERA) @ a @ T_TOOL_BOARD for a in A]
    Y, X = solve_eye_to_hand(A, B)
    T_board_camera = [invert(b) for b in B]
    T_tool_base = [invert(a) for a in A]
    R_bw, t_bw, R_gc, t_gc = cv2.calibrateRobotWorldHandEye(
        [T[:3, :3] for T in T_board_camera],
        [T[:3, 3].reshape(3, 1) for T in T_board_camera],
        [T[:3, :3] for T in T_tool_base],
        [T[:3, 3].reshape(3, 1) for T in T_tool_base],
        method=cv2.CALIB_ROBOT_WORLD_HAND_EYE_SHAH,
    )
    assert error(invert(make_pose(R_bw, t_bw.ravel())), Y)[0] < 1e-3
    assert error(invert(make_pose(R_gc, t_gc.ravel())), X)[0] < 1e-3


def test_fewer_than_three_rotations_is_refused_with_what_to_do() -> None:
    A0 = tool_poses(1, seed=4)[0]
    A = [A0, A0 @ make_pose(t=[0.01, 0, 0]), A0 @ make_pose(rot_x(0.3)), A0 @ make_pose(rot_x(0.3), [0, 0.02, 0])]
    B = [invert(T_BASE_CAMERA) @ a @ T_TOOL_BOARD for a in A]
    with pytest.raises(DegenerateInputError) as exc:
        solve_eye_to_hand(A, B)
    assert str(exc.value) == (
        "only 2 distinct tool rotations among 4 poses (differing by at least 5 deg); hand-eye needs at least 3: "
        "add poses that tilt the board about different axes (15 or more, turned by 20-40 deg, are best)"
    )


def test_rotations_about_one_axis_are_refused() -> None:
    A0 = tool_poses(1, seed=5)[0]
    A = [A0 @ make_pose(rot_x(a), [0.01 * k, 0, 0]) for k, a in enumerate((0.0, 0.2, 0.4, 0.6))]
    B = [invert(T_BASE_CAMERA) @ a @ T_TOOL_BOARD for a in A]
    with pytest.raises(DegenerateInputError, match="the tool turned about one axis only"):
        solve_eye_to_hand(A, B)


def test_refinement_from_rendered_views_meets_the_goal() -> None:
    """15 rendered views with pixel noise, the robot's poses with 0.1 mm / 0.01 deg of noise:
    T_base_camera within 1 mm and 0.2 deg (the issue's goal), every pose's residual reported."""
    renderer, detector = BoardRenderer(BOARD), BoardDetector(BOARD)
    rng = np.random.default_rng(6)
    A_true = tool_poses(15, seed=6)
    dets = []
    for i, a in enumerate(A_true):
        img = renderer.render(CAMERA, invert(T_BASE_CAMERA) @ a @ T_TOOL_BOARD, supersample=2, noise_std=2.0, seed=i)
        dets.append(detector.detect(img))
    A = [noisy(a, rng, 1e-4, np.deg2rad(0.01)) for a in A_true]
    names = [f"pose-{i:02d}" for i in range(len(A))]
    result = refine_eye_to_hand(names, A, dets, K, np.zeros(5))
    dt, dr = error(result.T_base_camera, T_BASE_CAMERA)
    assert dt < 1.0 and dr < 0.2, (dt, dr)
    assert [r.name for r in result.residuals] == names
    # a single view's PnP depth is the weakest: a few mm at 0.75 m
    assert all(r.reprojection_px < 1.0 and r.translation_mm < 5.0 and r.rotation_deg < 0.5 for r in result.residuals)
    assert result.rms_px < 0.5
