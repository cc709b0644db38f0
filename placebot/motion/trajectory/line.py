"""Straight-line tool motions: poses along the line from one pose to another, the position
interpolated linearly and the orientation by spherical linear interpolation (the shortest
rotation), both in the same parameter ``s`` in [0, 1]."""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from placebot.geometry.transforms import rotation_angle


def line_steps(T_start: np.ndarray, T_goal: np.ndarray, step_m: float, step_rad: float) -> int:
    """The number of equal steps N that keeps each under ``step_m`` [m] of travel and
    ``step_rad`` [rad] of rotation (0 when the poses are the same)."""
    distance = float(np.linalg.norm(T_goal[:3, 3] - T_start[:3, 3]))
    angle = float(rotation_angle(T_start[:3, :3], T_goal[:3, :3]))
    return max(math.ceil(distance / step_m - 1e-9), math.ceil(angle / step_rad - 1e-9), 0)


def interpolate_line(T_start: np.ndarray, T_goal: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Poses (K, 4, 4) at path parameters ``s`` (K,) in [0, 1] of the line from ``T_start``
    (s = 0) to ``T_goal`` (s = 1); both poses are expected valid."""
    s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, 1.0)
    slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([T_start[:3, :3], T_goal[:3, :3]])))
    T = np.tile(np.eye(4), (len(s), 1, 1))
    T[:, :3, :3] = slerp(s).as_matrix()
    T[:, :3, 3] = T_start[:3, 3] + s[:, None] * (T_goal[:3, 3] - T_start[:3, 3])
    return T
