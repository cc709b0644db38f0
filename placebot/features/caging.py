"""Caging (features 3-23): the area's points in the 3x3x3 zones around the object's box
(paper: Features, Fig. 4b-c).

The zones split the object's axis-aligned box (area frame, at the placement) scaled by
``cage_scale`` about its centre; along each axis the middle third is the box scaled by
``cage_centre_scale``. Index i is vertical (0 bottom, 1 middle, 2 top), j is along x (0: -x,
1: middle, 2: +x), k along y.

Every feature is an extreme coordinate of the area points in a union of zones: the highest
point of each column (j, k), and per layer i the highest x of zones (i, 0, *), the lowest x of
(i, 2, *), the highest y of (i, *, 0) and the lowest y of (i, *, 2). Per candidate, a compiled
loop walks the area's kd-tree as a branch and bound: a node is entered only while its box
meets the cage and could still beat the best known value of an extreme it overlaps; the points
of the leaves reached are tested one by one, exactly as the reference tests them. A point's
zone and its offset from the centre are monotone functions of each coordinate (and rounding is
monotone), so a box's corners bound its points' tests exactly: the result is the reference's
(``tests/features_reference.py``) to the last bit.
"""

from __future__ import annotations

import numba
import numpy as np

from placebot.features.tree import PointTree, heap_arrays


@numba.njit(cache=True, inline="always")
def _zone(d: float, inner: float) -> int:
    """Zone index 0/1/2 of an offset d [m], as the reference's ``(d > -inner) + (d > inner)``."""
    return (1 if d > -inner else 0) + (1 if d > inner else 0)


@numba.njit(cache=True, inline="always")
def _range_min(best: np.ndarray, base: int, stride: int, a: int, b: int) -> float:
    """The least of ``best[base + stride * i]`` for i in a..b."""
    m = np.inf
    for i in range(a, b + 1):
        m = min(m, best[base + stride * i])
    return m


@numba.njit(cache=True)
def _caging(
    node_lo: np.ndarray,
    node_hi: np.ndarray,
    ranges: np.ndarray,
    first_leaf: int,
    xyz: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    outer: float,
    centre: float,
    empty: float,
) -> np.ndarray:
    n = len(lo)
    out = np.empty((n, 21))
    top = np.empty(9)
    sides = np.empty(12)  # side s, layer i at 3s + i: x of (i,0,*), -x of (i,2,*), y of (i,*,0), -y of (i,*,2)
    stack = np.empty(2 * 64, dtype=np.int64)
    mid, half, inner = np.empty(3), np.empty(3), np.empty(3)
    dl, dh, zl, zh = np.empty(3), np.empty(3), np.empty(3, dtype=np.int64), np.empty(3, dtype=np.int64)
    X, Y, Z = xyz[0], xyz[1], xyz[2]
    for c in range(n):
        for a in range(3):
            mid[a] = (lo[c, a] + hi[c, a]) / 2.0
            e = max((hi[c, a] - lo[c, a]) / 2.0, 1e-9)
            half[a], inner[a] = outer * e, centre * e
        top[:] = -np.inf
        sides[:] = -np.inf
        stack[0], size = 0, 1
        while size:
            size -= 1
            h = stack[size]
            meets = True
            for a in range(3):
                dl[a], dh[a] = node_lo[h, a] - mid[a], node_hi[h, a] - mid[a]
                if dh[a] < -half[a] or dl[a] > half[a]:
                    meets = False
            if not meets:
                continue
            if h >= first_leaf:
                for pt in range(ranges[h, 0], ranges[h, 1]):
                    x, y, z = X[pt], Y[pt], Z[pt]
                    dx, dy, dz = x - mid[0], y - mid[1], z - mid[2]
                    if abs(dx) <= half[0] and abs(dy) <= half[1] and abs(dz) <= half[2]:
                        zj, zk, zi = _zone(dx, inner[0]), _zone(dy, inner[1]), _zone(dz, inner[2])
                        col = zj * 3 + zk
                        top[col] = max(top[col], dz)
                        if zj == 0:
                            sides[zi] = max(sides[zi], x)
                        elif zj == 2:
                            sides[3 + zi] = max(sides[3 + zi], -x)
                        if zk == 0:
                            sides[6 + zi] = max(sides[6 + zi], y)
                        elif zk == 2:
                            sides[9 + zi] = max(sides[9 + zi], -y)
                continue
            for a in range(3):
                zl[a], zh[a] = _zone(dl[a], inner[a]), _zone(dh[a], inner[a])
            # could a point of the box beat the best value of an extreme it overlaps?
            useful = False
            bound = min(dh[2], half[2])
            for j in range(zl[0], zh[0] + 1):
                if bound > _range_min(top, 3 * j, 1, zl[1], zh[1]):
                    useful = True
            il, ih = zl[2], zh[2]
            if not useful and zl[0] == 0 and node_hi[h, 0] > _range_min(sides, 0, 1, il, ih):
                useful = True
            if not useful and zh[0] == 2 and -node_lo[h, 0] > _range_min(sides, 3, 1, il, ih):
                useful = True
            if not useful and zl[1] == 0 and node_hi[h, 1] > _range_min(sides, 6, 1, il, ih):
                useful = True
            if not useful and zh[1] == 2 and -node_lo[h, 1] > _range_min(sides, 9, 1, il, ih):
                useful = True
            if useful:
                stack[size], stack[size + 1] = 2 * h + 1, 2 * h + 2
                size += 2
        for col in range(9):
            out[c, col] = top[col] if np.isfinite(top[col]) else empty
        for i in range(3):
            v = (lo[c, 0] - sides[i], -sides[3 + i] - hi[c, 0], lo[c, 1] - sides[6 + i], -sides[9 + i] - hi[c, 1])
            for s in range(4):
                out[c, 9 + 4 * i + s] = v[s] if np.isfinite(v[s]) else empty
    return out


def caging_features(
    tree: PointTree, lo: np.ndarray, hi: np.ndarray, outer: float, centre: float, empty: float
) -> np.ndarray:
    """(C,21) for object boxes ``lo``/``hi`` (C,3) [m] and the area's tree: 9 column heights
    (highest area point in column (j,k), relative to the box centre, j-major), then for each
    layer i the side distances to the -x, +x, -y, +y zones [m]."""
    node_lo, node_hi, ranges = heap_arrays(tree)
    return _caging(
        node_lo,
        node_hi,
        ranges,
        (1 << tree.depth) - 1,
        np.ascontiguousarray(tree.xyz),
        np.ascontiguousarray(lo),
        np.ascontiguousarray(hi),
        float(outer),
        float(centre),
        float(empty),
    )
