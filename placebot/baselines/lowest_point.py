"""Lowest placing point (paper: "chooses the placing point with the lowest height").

The placing point is the centre of the object's bounding box at the placement, as in the
features (:mod:`placebot.features`); the lower it is in the area's frame, the higher the score.
Deterministic; ties go by candidate index (the metrics' rule).
"""

from __future__ import annotations

import numpy as np

from placebot.baselines.base import Baseline, CandidateSet


def placing_points(cands: CandidateSet) -> np.ndarray:
    """(N,3) bounding-box centres of the object at each placement [area frame, m]."""
    P = np.asarray(cands.object_points, dtype=np.float64)
    T = np.asarray(cands.poses, dtype=np.float64)
    world = np.matmul(P[None], np.swapaxes(T[:, :3, :3], 1, 2)) + T[:, None, :3, 3]
    return (world.min(axis=1) + world.max(axis=1)) / 2.0


class LowestPoint(Baseline):
    name = "lowest-point"
    random = False

    def scores(self, cands: CandidateSet, seed: int) -> np.ndarray:
        return -placing_points(cands)[:, 2]
