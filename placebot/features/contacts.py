"""Supporting contacts (features 0-2): the vertical distance from each object point down to
the placing area, and the min, max and variance of the k smallest (paper: Features).

Only the k smallest distances matter, so most object points need no search. The object's
points are grouped in small clusters (the leaves of its kd-tree); a cluster's lowest point
minus the highest area point the search can find in the grid cells under it bounds every
distance in it from below. The clusters are measured in the order of their bounds, a few per
round: after each round the k-th smallest distance so far bounds the answer from above, and a
candidate stops at the first cluster whose lower bound exceeds it. Each measured point is
measured exactly as in the reference (the same :class:`~placebot.features.below.BelowIndex`
search, mostly by :class:`~placebot.features.below_table.BelowTable` look-up), so the k smallest
are the same numbers.
"""

from __future__ import annotations

import numpy as np

from placebot.features.below_table import BelowTable
from placebot.features.range_max import RangeMax2D

ROUND = 4
"""Clusters measured per candidate and round after the first."""


def _distances(below: BelowTable, q: tuple[np.ndarray, np.ndarray, np.ndarray], m: int, members: np.ndarray,
               valid: np.ndarray, rot: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Vertical distances (P, S) [m] of the points ``members`` (P, S) of the rotated object
    (``q``: x, y, z (R*M,) of R rotations of m points) at rotation ``rot`` (P,) translated by
    t (P,3) [m]; inf where not ``valid``."""
    idx = (rot[:, None] * m + members).ravel()
    x, y, z = ((q[k].take(idx).reshape(members.shape) + t[:, k:k + 1]).ravel() for k in range(3))
    return np.where(valid, below.drop(x, y, z).reshape(members.shape), np.inf)


def contact_features(
    below: BelowTable, top: RangeMax2D, starts: np.ndarray, q: np.ndarray, cluster_lo: np.ndarray,
    cluster_hi: np.ndarray, rot: np.ndarray, t: np.ndarray, k: int,
) -> np.ndarray:
    """(C,3): min, max and variance [m, m, m^2] of the k smallest vertical distances from the
    object points down to the area, for C placements: rotation ``rot`` (C,) (an index into the
    rotated points q (R,M,3) and their cluster boxes ``cluster_lo``/``cluster_hi`` (R,K,3)
    [m]; cluster j holds the points ``starts[j]:starts[j + 1]``) and translation t (C,3) [m].
    A point with no area below it measures its height above the area's lowest point."""
    n = len(rot)
    m_points = q.shape[1]
    qs = tuple(np.ascontiguousarray(q[..., k]).ravel() for k in range(3))
    sizes = np.diff(starts)
    n_clusters, width = len(sizes), int(sizes.max())
    members = starts[:-1, None] + np.arange(width)
    valid = np.arange(width) < sizes[:, None]
    members = np.where(valid, members, starts[:-1, None])
    lo = cluster_lo[rot] + t[:, None, :]  # (C,K,3), the boxes' extremes as the points have them
    hi = cluster_hi[rot] + t[:, None, :]
    c0, c1 = below.below.cell_of(lo[..., :2]), below.below.cell_of(hi[..., :2])
    bound = lo[..., 2] - top.query(c0[..., 0], c1[..., 0], c0[..., 1], c1[..., 1])  # (C,K)
    # the clusters in the order of their bounds, a few at a time: after each round the k-th
    # smallest distance so far bounds the answer, and a candidate stops at the first cluster
    # whose lower bound exceeds it
    order = np.argsort(bound, axis=1, kind="stable")
    bounds = np.take_along_axis(bound, order, axis=1)
    kept = np.full((n, k), np.inf)  # the k smallest distances so far
    upper = np.full(n, np.inf)
    active = np.arange(n)
    at, m = 0, min(n_clusters, -(-k // int(sizes.min())))  # the first round measures k points at least
    while len(active):
        span = np.arange(at, min(at + m, n_clusters))
        pick = order[active[:, None], span]  # (A, m) clusters
        use = valid[pick] & (bounds[active[:, None], span] <= upper[active, None])[..., None]
        rows = np.repeat(active, len(span))
        d = _distances(below, qs, m_points, members[pick.ravel()], use.reshape(-1, width), rot[rows], t[rows])
        merged = np.concatenate([kept[active], d.reshape(len(active), -1)], axis=1)
        kept[active] = np.partition(merged, k - 1, axis=1)[:, :k]
        upper[active] = kept[active].max(axis=1)
        at += len(span)
        if at >= n_clusters:
            break
        active = active[bounds[active, at] <= upper[active]]
        m = ROUND
    return np.stack([kept.min(axis=1), kept.max(axis=1), kept.var(axis=1)], axis=1)
