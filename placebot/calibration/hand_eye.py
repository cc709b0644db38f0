"""Eye-to-hand calibration: the camera is fixed, the board is on the gripper.

For every pose i, the robot reports ``A_i = T_base_tool`` and the camera sees
``B_i = T_camera_board``; the unknowns are ``Y = T_base_camera`` and ``X = T_tool_board``:

    A_i X = Y B_i   (the board's pose in the base frame, two ways)

Relative motions eliminate Y: ``(A_j^-1 A_i) X = X (B_j^-1 B_i)``, the classic ``AX = XB``,
solved in closed form by Park & Martin (1994): the rotation from the rotation vectors of the
motions, ``R_X = (M^T M)^(-1/2) M^T`` with ``M = sum beta alpha^T``, then the translation by
linear least squares. Y follows from every pose (its rotations projected onto SO(3), its
translations averaged). :func:`refine_eye_to_hand` then minimises the reprojection error of the
board's corners over both unknowns (the closed form weights a pose's rotation and translation
errors arbitrarily; pixels are what was measured).

Degenerate input (raised as :class:`DegenerateInputError`): fewer than 3 distinct tool
rotations, or all the rotations about one axis (then X's rotation about that axis, or its
translation along it, is not determined).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.optimize import least_squares

from placebot.calibration.detection import Detection
from placebot.calibration.errors import DegenerateInputError
from placebot.geometry.transforms import invert, make_pose, rotation_angle

MIN_DISTINCT_ROTATIONS = 3
DISTINCT_ROTATION_DEG = 5.0
MIN_AXIS_SPREAD_DEG = 10.0


@dataclass(frozen=True)
class PoseResidual:
    """How well pose ``name`` fits the solution: the board's pose in the base frame through the
    robot (``A X``) against through the camera (``Y B``): ``translation_mm`` [mm], ``rotation_deg``
    [deg]; and the RMS reprojection error of its corners ``reprojection_px`` [px] (NaN without
    detections)."""

    name: str
    translation_mm: float
    rotation_deg: float
    reprojection_px: float = float("nan")


@dataclass(frozen=True, eq=False)
class HandEyeResult:
    """The solution: ``T_base_camera``, ``T_tool_board`` [m], one residual per pose and the RMS
    reprojection error over all corners [px] (NaN for the closed form alone)."""

    T_base_camera: np.ndarray
    T_tool_board: np.ndarray
    residuals: list[PoseResidual]
    rms_px: float = float("nan")


def log_rotation(R: np.ndarray) -> np.ndarray:
    """The rotation vector (3,) [rad] of a rotation matrix."""
    return cv2.Rodrigues(np.ascontiguousarray(R, dtype=np.float64))[0].ravel()


def exp_rotation(w: np.ndarray) -> np.ndarray:
    """The rotation matrix of a rotation vector [rad]."""
    return cv2.Rodrigues(np.asarray(w, dtype=np.float64).reshape(3, 1))[0]


def project_to_so3(M: np.ndarray) -> np.ndarray:
    """The rotation nearest to ``M`` (3,3) in the Frobenius norm."""
    U, _, Vt = np.linalg.svd(M)
    return U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt


def distinct_rotations(T_base_tool: list[np.ndarray], min_deg: float = DISTINCT_ROTATION_DEG) -> list[int]:
    """Indices of poses whose tool rotations differ from every earlier one's by ``min_deg`` [deg]."""
    picked: list[int] = []
    for i, T in enumerate(T_base_tool):
        if all(np.rad2deg(rotation_angle(T_base_tool[k][:3, :3], T[:3, :3])) >= min_deg for k in picked):
            picked.append(i)
    return picked


def check_rotations(T_base_tool: list[np.ndarray]) -> None:
    """:class:`DegenerateInputError` unless the tool turned enough, about more than one axis."""
    picked = distinct_rotations(T_base_tool)
    if len(picked) < MIN_DISTINCT_ROTATIONS:
        raise DegenerateInputError(
            f"only {len(picked)} distinct tool rotations among {len(T_base_tool)} poses (differing by at least "
            f"{DISTINCT_ROTATION_DEG:g} deg); hand-eye needs at least {MIN_DISTINCT_ROTATIONS}: add poses that tilt "
            "the board about different axes (15 or more, turned by 20-40 deg, are best)"
        )
    R0 = T_base_tool[picked[0]][:3, :3]
    axes = []
    for i in picked[1:]:
        w = log_rotation(R0.T @ T_base_tool[i][:3, :3])
        axes.append(w / np.linalg.norm(w))
    cross = max(np.linalg.norm(np.cross(a, b)) for a in axes for b in axes) if len(axes) > 1 else 0.0
    if np.rad2deg(np.arcsin(min(cross, 1.0))) < MIN_AXIS_SPREAD_DEG:
        raise DegenerateInputError(
            "the tool turned about one axis only: hand-eye is not determined along it; add poses that tilt "
            f"the board about a second axis (their axes at least {MIN_AXIS_SPREAD_DEG:g} deg apart)"
        )


def park_martin(A: list[np.ndarray], B: list[np.ndarray]) -> np.ndarray:
    """X (4,4) solving ``A_k X = X B_k`` for relative motions A_k, B_k, by Park & Martin."""
    M = np.zeros((3, 3))
    for a, b in zip(A, B):
        M += np.outer(log_rotation(b[:3, :3]), log_rotation(a[:3, :3]))
    w, V = np.linalg.eigh(M.T @ M)
    if w.min() <= 1e-12 * max(w.max(), 1e-300):
        raise DegenerateInputError(
            "the motions do not determine the rotation (their rotation axes are parallel); "
            "add poses that tilt the board about different axes"
        )
    R = V @ np.diag(w**-0.5) @ V.T @ M.T
    R = project_to_so3(R)
    C = np.concatenate([a[:3, :3] - np.eye(3) for a in A])
    d = np.concatenate([R @ b[:3, 3] - a[:3, 3] for a, b in zip(A, B)])
    t = np.linalg.lstsq(C, d, rcond=None)[0]
    return make_pose(R, t)


def average_pose(poses: list[np.ndarray]) -> np.ndarray:
    """A mean of nearby poses: rotations summed and projected onto SO(3), translations averaged."""
    R = project_to_so3(np.sum([T[:3, :3] for T in poses], axis=0))
    return make_pose(R, np.mean([T[:3, 3] for T in poses], axis=0))


def solve_eye_to_hand(T_base_tool: list[np.ndarray], T_camera_board: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(T_base_camera, T_tool_board) in closed form from matched poses (see the module)."""
    if len(T_base_tool) != len(T_camera_board):
        raise DegenerateInputError(
            f"{len(T_base_tool)} tool poses but {len(T_camera_board)} board poses; each pose needs both"
        )
    check_rotations(T_base_tool)
    A_rel, B_rel = [], []
    n = len(T_base_tool)
    for i in range(n):
        for j in range(i + 1, n):
            A_rel.append(invert(T_base_tool[j]) @ T_base_tool[i])
            B_rel.append(invert(T_camera_board[j]) @ T_camera_board[i])
    X = park_martin(A_rel, B_rel)
    Y = average_pose([A @ X @ invert(B) for A, B in zip(T_base_tool, T_camera_board)])
    return Y, X


def board_pose(detection: Detection, K: np.ndarray, D: np.ndarray) -> np.ndarray:
    """T_camera_board [m] of a detection (planar PnP, IPPE, then Levenberg-Marquardt)."""
    obj = detection.object_points.astype(np.float64)
    img = detection.image_points.astype(np.float64)
    ok, rvec, tvec = cv2.solvePnP(obj, img, K, D, flags=cv2.SOLVEPNP_IPPE)
    if not ok:  # pragma: no cover - IPPE solves any 4+ non-collinear planar points
        raise DegenerateInputError("the board's pose could not be found from its corners")
    rvec, tvec = cv2.solvePnPRefineLM(obj, img, K, D, rvec, tvec)
    return make_pose(exp_rotation(rvec), tvec.ravel())


def pose_residuals(
    names: list[str], T_base_tool: list[np.ndarray], T_camera_board: list[np.ndarray], Y: np.ndarray, X: np.ndarray
) -> list[PoseResidual]:
    """Each pose's disagreement between ``A X`` and ``Y B`` (the board in the base frame)."""
    out = []
    for name, A, B in zip(names, T_base_tool, T_camera_board):
        via_robot, via_camera = A @ X, Y @ B
        dt = 1e3 * float(np.linalg.norm(via_robot[:3, 3] - via_camera[:3, 3]))
        dr = float(np.rad2deg(rotation_angle(via_robot[:3, :3], via_camera[:3, :3])))
        out.append(PoseResidual(name, dt, dr))
    return out


def _pack(Y: np.ndarray, X: np.ndarray) -> np.ndarray:
    Tcb = invert(Y)
    return np.concatenate([log_rotation(Tcb[:3, :3]), Tcb[:3, 3], log_rotation(X[:3, :3]), X[:3, 3]])


def _unpack(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    T_camera_base = make_pose(exp_rotation(p[:3]), p[3:6])
    return invert(T_camera_base), make_pose(exp_rotation(p[6:9]), p[9:12])


def _reprojection(p: np.ndarray, T_base_tool: list[np.ndarray], dets: list[Detection], K, D) -> np.ndarray:
    Y, X = _unpack(p)
    T_camera_base = invert(Y)
    res = []
    for A, det in zip(T_base_tool, dets):
        T = T_camera_base @ A @ X
        uv, _ = cv2.projectPoints(det.object_points, log_rotation(T[:3, :3]), T[:3, 3], K, D)
        res.append((uv.reshape(-1, 2) - det.image_points).ravel())
    return np.concatenate(res)


def refine_eye_to_hand(
    names: list[str],
    T_base_tool: list[np.ndarray],
    detections: list[Detection],
    K: np.ndarray,
    D: np.ndarray,
    initial: tuple[np.ndarray, np.ndarray] | None = None,
) -> HandEyeResult:
    """The solution minimising the corners' reprojection error [px] in the camera (K, D), from the
    closed form (or ``initial``), with each pose's residuals."""
    poses = [board_pose(d, K, D) for d in detections]
    Y0, X0 = initial if initial is not None else solve_eye_to_hand(T_base_tool, poses)
    fit = least_squares(_reprojection, _pack(Y0, X0), args=(T_base_tool, detections, K, D), method="lm", xtol=1e-12)
    Y, X = _unpack(fit.x)
    T_camera_base = invert(Y)
    residuals = []
    for r, A, det in zip(pose_residuals(names, T_base_tool, poses, Y, X), T_base_tool, detections):
        T = T_camera_base @ A @ X
        uv, _ = cv2.projectPoints(det.object_points, log_rotation(T[:3, :3]), T[:3, 3], K, D)
        rms = float(np.sqrt(np.mean(np.sum((uv.reshape(-1, 2) - det.image_points) ** 2, axis=1))))
        residuals.append(PoseResidual(r.name, r.translation_mm, r.rotation_deg, rms))
    n = sum(d.count for d in detections)
    rms_all = float(np.sqrt(np.sum(fit.fun**2) / n))
    return HandEyeResult(Y, X, residuals, rms_all)
