"""Caging (features 3-23): the area's points in the 3x3x3 zones around the object's box
(paper: Features, Fig. 4b-c).

The zones split the object's axis-aligned box (area frame, at the placement) scaled by
``cage_scale`` about its centre; along each axis the middle third is the box scaled by
``cage_centre_scale``. Index i is vertical (0 bottom, 1 middle, 2 top), j is along x (0: -x,
1: middle, 2: +x), k along y.
"""

from __future__ import annotations

import numpy as np


def _zone(d: np.ndarray, e: np.ndarray, centre: float) -> np.ndarray:
    """Zone index 0/1/2 of offsets d along one axis, for half-extents e (same shape)."""
    return (d > -centre * e).astype(np.int64) + (d > centre * e)


def caging_features(
    lo: np.ndarray, hi: np.ndarray, area: np.ndarray, outer: float, centre: float, empty: float
) -> np.ndarray:
    """(C,21) for object boxes ``lo``/``hi`` (C,3) [m] and area points (P,3):
    9 column heights (highest area point in column (j,k), relative to the box centre, j-major),
    then for each layer i the side distances to the -x, +x, -y, +y zones [m]."""
    n = len(lo)
    c = (lo + hi) / 2.0
    e = np.maximum((hi - lo) / 2.0, 1e-9)
    d = area[None, :, :] - c[:, None, :]  # (C,P,3)
    inside = np.all(np.abs(d) <= outer * e[:, None, :], axis=2)
    ci, pi = np.nonzero(inside)  # only the (candidate, point) pairs in the cage are zoned
    dd = d[ci, pi]
    ee = e[ci]
    zi, zj, zk = _zone(dd[:, 2], ee[:, 2], centre), _zone(dd[:, 0], ee[:, 0], centre), _zone(dd[:, 1], ee[:, 1], centre)
    out = np.full((n, 21), empty)
    top = np.full(n * 9, -np.inf)
    np.maximum.at(top, ci * 9 + zj * 3 + zk, dd[:, 2])
    top = top.reshape(n, 9)
    out[:, 0:9] = np.where(np.isfinite(top), top, empty)
    x, y = area[pi, 0], area[pi, 1]
    sides = (
        (zj == 0, x, np.maximum, -np.inf, lambda v: lo[:, 0:1] - v),
        (zj == 2, x, np.minimum, np.inf, lambda v: v - hi[:, 0:1]),
        (zk == 0, y, np.maximum, -np.inf, lambda v: lo[:, 1:2] - v),
        (zk == 2, y, np.minimum, np.inf, lambda v: v - hi[:, 1:2]),
    )
    for s, (sel, coord, ufunc, init, dist) in enumerate(sides):
        ext = np.full(n * 3, init)
        ufunc.at(ext, ci[sel] * 3 + zi[sel], coord[sel])
        v = dist(ext.reshape(n, 3))  # (n, layer)
        for i in range(3):
            out[:, 9 + 4 * i + s] = np.where(np.isfinite(v[:, i]), v[:, i], empty)
    return out
