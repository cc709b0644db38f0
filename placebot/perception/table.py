"""The table: its plane found by RANSAC (Open3D) among the points near z = 0 (the robot stands
on it), and the points above it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from placebot.perception.config import PerceptionConfig
from placebot.perception.errors import NoPointsError

TABLE_BAND_M = 0.02
"""The table is looked for among points within this of z = 0 [m] (a 3 cm slab stays out)."""
MIN_TABLE_POINTS = 50


@dataclass(frozen=True, eq=False)
class TablePlane:
    """The plane ``n . p + d = 0`` (n (3,) unit, pointing up) and its inlier count."""

    normal: np.ndarray
    d: float
    inliers: int

    def height(self, points: np.ndarray) -> np.ndarray:
        """Signed heights (N,) of ``points`` above the plane [m]."""
        return points @ self.normal + self.d


def fit_table(points: np.ndarray, cfg: PerceptionConfig) -> TablePlane:
    """RANSAC plane of the points near z = 0; ``NoPointsError`` when the table is not seen."""
    near = points[np.abs(points[:, 2]) < TABLE_BAND_M]
    if len(near) < MIN_TABLE_POINTS:
        raise NoPointsError(f"the table is not seen: {len(near)} points near z = 0 (need {MIN_TABLE_POINTS})")
    o3d.utility.random.seed(cfg.seed)
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(near))
    (a, b, c, d), inl = pc.segment_plane(cfg.plane_distance_m, 3, 200)
    n = np.array([a, b, c])
    s = 1.0 if c >= 0 else -1.0
    norm = np.linalg.norm(n)
    return TablePlane(normal=s * n / norm, d=float(s * d / norm), inliers=len(inl))


def above_table(points: np.ndarray, plane: TablePlane, cfg: PerceptionConfig) -> np.ndarray:
    """Mask (N,) of points more than ``above_table_m`` above the plane."""
    return plane.height(points) > cfg.above_table_m
