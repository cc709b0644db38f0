"""The object at the distinct rotations of a batch of placements.

Candidates come from few orientations (18 per location), and everything that depends only on
the object's rotated points (the points themselves, their box, the clusters' boxes of the
contacts, the regions of the object's signature) is computed once per distinct rotation. The
rotated points are exactly those of the reference (``np.matmul`` of the same arrays), so a
placement's points are bit for bit the reference's once its translation is added.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from placebot.features.object_signature import ObjectRegions
from placebot.features.tree import PointTree


def rotation_groups(T: np.ndarray) -> np.ndarray:
    """(N,) an index of each placement's rotation among the distinct rotations of T (N,4,4)
    (equal when the nine numbers are equal)."""
    _, inverse = np.unique(T[:, :3, :3].reshape(len(T), 9), axis=0, return_inverse=True)
    return inverse.reshape(-1)


@dataclass(frozen=True)
class RotatedObject:
    """The object's points, in the order of its kd-tree (``clusters``), under each distinct
    rotation of a set of placements."""

    rot: np.ndarray  # (C,) index of each placement's rotation
    points: np.ndarray  # (R,M,3) [m] the rotated points, in tree order
    lo: np.ndarray  # (R,3) [m] their box
    hi: np.ndarray  # (R,3) [m]
    cluster_lo: np.ndarray  # (R,K,3) [m] the boxes of the tree's leaves
    cluster_hi: np.ndarray  # (R,K,3) [m]
    regions: tuple[ObjectRegions, ...]  # (R,) the signature regions

    @staticmethod
    def build(object_points: np.ndarray, clusters: PointTree, T: np.ndarray, margin: float) -> RotatedObject:
        """For object points (M,3) [m, model frame] with their tree, placements T (C,4,4) and
        the ``margin`` [m] of the object's signature (see ``ObjectRegions``)."""
        _, first, rot = np.unique(T[:, :3, :3].reshape(len(T), 9), axis=0, return_index=True, return_inverse=True)
        rot = rot.reshape(-1)  # first: a placement of each rotation
        q = np.stack([np.matmul(object_points, T[i, :3, :3].T)[clusters.order] for i in first])
        lo, hi = q.min(axis=1), q.max(axis=1)
        level = clusters.depth
        b = clusters.starts[level][:-1]
        cluster_lo = np.minimum.reduceat(q, b, axis=1)
        cluster_hi = np.maximum.reduceat(q, b, axis=1)
        regions = tuple(ObjectRegions.build(q[r], lo[r], hi[r], margin) for r in range(len(first)))
        return RotatedObject(rot, q, lo, hi, cluster_lo, cluster_hi, regions)
