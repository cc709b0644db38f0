"""Segments: the points above the table clustered by DBSCAN (Open3D), largest first."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from placebot.perception.config import PerceptionConfig


@dataclass(frozen=True, eq=False)
class Segment:
    """One cluster: its base-frame points (N,3) [m] and their indices in the cloud."""

    index: int
    points: np.ndarray
    cloud_indices: np.ndarray

    @property
    def centroid(self) -> np.ndarray:
        return self.points.mean(axis=0)

    @property
    def bounds(self) -> np.ndarray:
        return np.stack([self.points.min(axis=0), self.points.max(axis=0)])


def voxel_indices(points: np.ndarray, voxel_m: float) -> np.ndarray:
    """Indices of one point per ``voxel_m`` voxel (the first), sorted: a deterministic down-sampling."""
    if len(points) == 0:
        return np.zeros(0, dtype=np.int64)
    v = np.floor(points / voxel_m).astype(np.int64)
    v -= v.min(axis=0)
    span = v.max(axis=0) + 1
    keys = (v[:, 0] * span[1] + v[:, 1]) * span[2] + v[:, 2]
    _, first = np.unique(keys, return_index=True)
    return np.sort(first)


def cluster(points: np.ndarray, cfg: PerceptionConfig) -> list[Segment]:
    """DBSCAN clusters of ``points`` (N,3) with at least ``min_cluster_points`` points, largest first."""
    if len(points) < cfg.min_cluster_points:
        return []
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    labels = np.asarray(pc.cluster_dbscan(eps=cfg.cluster_eps_m, min_points=8, print_progress=False))
    out = []
    for lab in range(labels.max() + 1 if len(labels) else 0):
        idx = np.nonzero(labels == lab)[0]
        if len(idx) >= cfg.min_cluster_points:
            out.append(idx)
    out.sort(key=lambda i: (-len(i), int(i[0])))
    return [Segment(k, points[i], i) for k, i in enumerate(out)]
