"""Rigid transforms as 4x4 homogeneous matrices.

Naming: ``T_a_b`` is the pose of frame b in frame a, so ``p_a = T_a_b @ p_b``.
Quaternions follow PyBullet's order ``(x, y, z, w)``.
"""

from __future__ import annotations

import numpy as np

from placebot.geometry.errors import PoseError

ORTHONORMAL_TOL = 1e-6


def validate_pose(T: object, name: str = "pose") -> np.ndarray:
    """Return ``T`` as a float64 (4,4) array, or raise :class:`PoseError` naming what is wrong.

    Accepted: a finite 4x4 matrix whose top-left 3x3 block is a rotation (orthonormal,
    determinant +1, to 1e-6) and whose last row is ``[0, 0, 0, 1]``.
    """
    try:
        A = np.asarray(T, dtype=float)
    except (TypeError, ValueError) as exc:
        raise PoseError(f"{name} is not numeric: {exc}; expected a 4x4 homogeneous matrix") from exc
    if A.shape != (4, 4):
        raise PoseError(f"{name} has shape {A.shape}; expected a 4x4 homogeneous matrix")
    if not np.all(np.isfinite(A)):
        raise PoseError(f"{name} has non-finite entries (NaN or inf); expected finite numbers")
    if not np.allclose(A[3], [0.0, 0.0, 0.0, 1.0], atol=ORTHONORMAL_TOL):
        raise PoseError(f"{name} last row is {A[3].tolist()}; expected [0, 0, 0, 1]")
    R = A[:3, :3]
    err = np.abs(R.T @ R - np.eye(3)).max()
    if err > ORTHONORMAL_TOL or np.linalg.det(R) < 0.0:
        raise PoseError(
            f"{name} rotation is not rigid (|R^T R - I| = {err:.2e}, det = {np.linalg.det(R):.3f}); "
            "expected an orthonormal rotation with determinant +1"
        )
    return A


def make_pose(R: np.ndarray | None = None, t: np.ndarray | None = None) -> np.ndarray:
    """Build a 4x4 pose from a 3x3 rotation and a translation [m]."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if t is not None:
        T[:3, 3] = t
    return T


def rot_x(angle_rad: float) -> np.ndarray:
    """Rotation about x by ``angle_rad`` [rad]."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle_rad: float) -> np.ndarray:
    """Rotation about y by ``angle_rad`` [rad]."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle_rad: float) -> np.ndarray:
    """Rotation about z by ``angle_rad`` [rad]."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def transform_points(T_a_b: np.ndarray, p_b: np.ndarray) -> np.ndarray:
    """Map points (N,3) from frame b to frame a."""
    return p_b @ T_a_b[:3, :3].T + T_a_b[:3, 3]


def invert(T_a_b: np.ndarray) -> np.ndarray:
    """Return ``T_b_a``."""
    R = T_a_b[:3, :3]
    T = np.eye(4)
    T[:3, :3] = R.T
    T[:3, 3] = -R.T @ T_a_b[:3, 3]
    return T


def rotation_angle(R_a: np.ndarray, R_b: np.ndarray) -> np.ndarray:
    """Angle [rad] of the relative rotation ``R_a^T R_b``; broadcasts over leading axes."""
    R_rel = np.swapaxes(R_a, -1, -2) @ R_b
    tr = np.trace(R_rel, axis1=-2, axis2=-1)
    return np.arccos(np.clip((tr - 1.0) / 2.0, -1.0, 1.0))


def quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion ``(x, y, z, w)`` of a rotation matrix (Shepperd's method)."""
    m = np.asarray(R, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0.0:
        s = np.sqrt(tr + 1.0) * 2.0
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2.0
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2.0
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2.0
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    qv = np.asarray(q)
    return qv / np.linalg.norm(qv)


def matrix_from_quat(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a quaternion ``(x, y, z, w)``."""
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
