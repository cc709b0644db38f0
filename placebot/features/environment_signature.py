"""The environment's side of the signatures (features 56-87, and the t_ab of 88-119): the area
points within ``radius_factor`` x rho_max of the placing point, binned by region, and the
distance of the nearest of each region.

Per candidate, a compiled loop walks the area's kd-tree. A node wholly beyond the radius is
dropped; one wholly within it whose box lies on one side of every test that bins a point (the
signs of dx, dy, dy - dx, dx + dy, dz, and dz against +-rho cos 45 deg) adds its point count to
that region and is searched for the region's nearest point only while it could hold one nearer
than the nearest known; every other node is split, and the points of the leaves reached are
binned one by one, exactly as the reference bins them. Every box test is exact: each quantity a
test compares is computed from the box's corners with the same floating-point operations, in
the same order, as from a point (the squared distance in the order of the reference's
``np.einsum``, see :func:`~placebot.features.regions.squared_norm`), and rounding is monotone,
so the corners bound the points. Whether a point is within the radius is the one test whose
order of operations is the reference's ``np.einsum``'s and not written out here: the box tests
keep a slack of ``TIE`` about the radius, and a candidate with a point that close to it is done
again with the reference's einsum (rare: none in the benchmark). Counts and distances are the
reference's to the last bit.
"""

from __future__ import annotations

import numba
import numpy as np

from placebot.features.regions import BINS, COS45, region_index
from placebot.features.tree import PointTree, heap_arrays

TIE = 1e-12
"""Relative band [1] about a candidate's r2 within which the order of the sum of squares could
decide whether a point is within the radius (rounding changes it by some 1e-16): box tests keep
that slack, and a point in it sends its candidate to the reference's arithmetic."""
REDO_CHUNK = 64
"""Candidates per block of the reference's arithmetic: bounds its memory (64 x the area's points)."""


@numba.njit(cache=True, inline="always")
def _region(up: bool, right: bool, d_ge: bool, d_le: bool, s_ge: bool, s_le: bool, a: int) -> int:
    """Region a*8+b from the azimuth's tests (dy >= 0, dx >= 0, dy - dx >= 0, dy - dx <= 0,
    dx + dy >= 0, dx + dy <= 0; the higher bin on a boundary) and a."""
    if up and right:
        b = 0 + (1 if d_ge else 0)
    elif up:
        b = 2 + (1 if s_le else 0)
    elif not right:
        b = 4 + (1 if d_le else 0)
    else:
        b = 6 + (1 if s_ge else 0)
    return 8 * a + b


@numba.njit(cache=True, inline="always")
def _point_region(dx: float, dy: float, dz: float) -> tuple[float, int]:
    """(rho [m], region) of one offset, as ``placebot.features.regions.regions``."""
    rho = np.sqrt(dx * dx + dy * dy + dz * dz)
    c = rho * COS45
    d, s = dy - dx, dx + dy
    up, right = dy >= 0.0, dx >= 0.0
    # the quadrant 0 (+x, +y), 1, 2, 3 counter-clockwise, then which half of it (the higher bin on
    # a boundary): as ``AZIMUTH``, without the look-up (so that the loops over points vectorize)
    quadrant = 2 * np.int64(not up) + np.int64(up != right)
    if up:
        second = (d >= 0.0) if right else (s <= 0.0)
    else:
        second = (s >= 0.0) if right else (d <= 0.0)
    a = (np.int64(dz <= c) + np.int64(dz <= 0.0) + np.int64(dz <= -c)) * np.int64(rho > 0.0)
    return rho, 2 * quadrant + np.int64(second) + 8 * a


@numba.njit(cache=True, inline="always")
def _least(best: np.ndarray, r: int) -> float:
    """The nearest distance known of region r, over the four histograms."""
    return min(min(best[r], best[BINS + 1 + r]), min(best[2 * BINS + 2 + r], best[3 * BINS + 3 + r]))


@numba.njit(cache=True, inline="always")
def _settled(lo: float, hi: float, at_least: float) -> int:
    """Whether v >= at_least for every v in [lo, hi]: 1 yes, 0 for none, -1 undecided."""
    if lo >= at_least:
        return 1
    if hi < at_least:
        return 0
    return -1


@numba.njit(cache=True, inline="always")
def _below(lo: float, hi: float, t_lo: float, t_hi: float) -> int:
    """Whether v <= t for every v in [lo, hi] and t in [t_lo, t_hi]: 1 yes, 0 for none, -1
    undecided."""
    if hi <= t_lo:
        return 1
    if lo > t_hi:
        return 0
    return -1


@numba.njit(cache=True)
def _environment(
    node_lo: np.ndarray,
    node_hi: np.ndarray,
    ranges: np.ndarray,
    first_leaf: int,
    xyz: np.ndarray,
    p: np.ndarray,
    r2: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = len(p)
    counts = np.empty((n, BINS))
    nearest = np.empty((n, BINS))
    ties = np.empty(n, dtype=np.bool_)
    stack = np.empty(2 * 64, dtype=np.int64)
    mode = np.empty(2 * 64, dtype=np.int64)  # -1: count and bin; r >= 0: wholly in region r, nearest only
    X, Y, Z = xyz[0], xyz[1], xyz[2]
    width = 0
    for h in range(first_leaf, len(ranges)):
        width = max(width, ranges[h, 1] - ranges[h, 0])
    region = np.empty(width, dtype=np.int64)
    rho_buf = np.empty(width)
    cnt, best = np.empty(4 * (BINS + 1)), np.empty(4 * (BINS + 1))
    for c in range(n):
        px, py, pz, R2 = p[c, 0], p[c, 1], p[c, 2], r2[c]
        cnt[:] = 0.0
        best[:] = np.inf
        stack[0], mode[0], size = 0, -1, 1
        close = 0
        while size:
            size -= 1
            h, reg = stack[size], mode[size]
            ax, bx = node_lo[h, 0] - px, node_hi[h, 0] - px
            ay, by = node_lo[h, 1] - py, node_hi[h, 1] - py
            az, bz = node_lo[h, 2] - pz, node_hi[h, 2] - pz
            gx, gy, gz = min(max(ax, 0.0), bx), min(max(ay, 0.0), by), min(max(az, 0.0), bz)
            leaf = h >= first_leaf
            if reg >= 0:  # every point within the radius and in region reg: the nearest only
                if np.sqrt(gx * gx + gy * gy + gz * gz) >= _least(best, reg):
                    continue
                if leaf:
                    for pt in range(ranges[h, 0], ranges[h, 1]):
                        dx, dy, dz = X[pt] - px, Y[pt] - py, Z[pt] - pz
                        rho = np.sqrt(dx * dx + dy * dy + dz * dz)
                        best[reg] = min(best[reg], rho)
                else:
                    stack[size], stack[size + 1] = 2 * h + 1, 2 * h + 2
                    mode[size], mode[size + 1] = reg, reg
                    size += 2
                continue
            if (gx * gx + gz * gz) + gy * gy > R2 * (1.0 + TIE):  # no point within the radius
                continue
            if leaf:
                first, m = ranges[h, 0], ranges[h, 1] - ranges[h, 0]
                for i in range(m):  # no branches: vectorized
                    dx, dy, dz = X[first + i] - px, Y[first + i] - py, Z[first + i] - pz
                    rho, r = _point_region(dx, dy, dz)
                    d2 = (dx * dx + dz * dz) + dy * dy
                    region[i] = r if d2 < R2 else BINS  # BINS: beyond the radius, not counted
                    rho_buf[i] = rho
                    close += np.int64(abs(d2 - R2) <= TIE * R2)
                for i in range(m):  # four histograms in turn: no chain of updates to one region
                    r = region[i] + (i & 3) * (BINS + 1)
                    cnt[r] += 1.0
                    best[r] = min(best[r], rho_buf[i])
                continue
            fx, fy, fz = max(ax * ax, bx * bx), max(ay * ay, by * by), max(az * az, bz * bz)
            if (fx + fz) + fy < R2 * (1.0 - TIE):  # every point within the radius: in one region?
                rho_lo = np.sqrt(gx * gx + gy * gy + gz * gz)
                rho_hi = np.sqrt(fx + fy + fz)
                c_lo, c_hi = rho_lo * COS45, rho_hi * COS45
                up, right = _settled(ay, by, 0.0), _settled(ax, bx, 0.0)
                d_ge, s_ge = _settled(ay - bx, by - ax, 0.0), _settled(ax + ay, bx + by, 0.0)
                d_le, s_le = _settled(ax - by, bx - ay, 0.0), _settled(-(bx + by), -(ax + ay), 0.0)
                # dz <= c, dz <= 0, dz <= -c, for c in [c_lo, c_hi]
                a1 = _below(az, bz, c_lo, c_hi)
                a2 = _below(az, bz, 0.0, 0.0)
                a3 = _below(az, bz, -c_hi, -c_lo)
                if (
                    rho_lo > 0.0
                    and up >= 0
                    and right >= 0
                    and d_ge >= 0
                    and s_ge >= 0
                    and d_le >= 0
                    and s_le >= 0
                    and a1 >= 0
                    and a2 >= 0
                    and a3 >= 0
                ):
                    r = _region(up == 1, right == 1, d_ge == 1, d_le == 1, s_ge == 1, s_le == 1, a1 + a2 + a3)
                    cnt[r] += ranges[h, 1] - ranges[h, 0]
                    if rho_lo < _least(best, r):
                        stack[size], mode[size] = h, r
                        size += 1
                    continue
            stack[size], stack[size + 1] = 2 * h + 1, 2 * h + 2
            mode[size], mode[size + 1] = -1, -1
            size += 2
        ties[c] = close > 0
        for r in range(BINS):
            counts[c, r] = (cnt[r] + cnt[BINS + 1 + r]) + (cnt[2 * BINS + 2 + r] + cnt[3 * BINS + 3 + r])
            nearest[c, r] = min(min(best[r], best[BINS + 1 + r]), min(best[2 * BINS + 2 + r], best[3 * BINS + 3 + r]))
    return counts, nearest, ties


def _by_einsum(points: np.ndarray, p: np.ndarray, r2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`environment_signatures` of area points (P,3) [m] the reference's way: its offsets,
    its ``np.einsum``, every point against every placing point p (C,3)."""
    n = len(p)
    rel = points[None, :, :] - p[:, None, :]
    ci, pi = np.nonzero(np.einsum("cpk,cpk->cp", rel, rel) < r2[:, None])
    rho, reg = region_index(rel[ci, pi])
    flat = ci * BINS + reg
    nearest = np.full(n * BINS, np.inf)
    np.minimum.at(nearest, flat, rho)
    return np.bincount(flat, minlength=n * BINS).reshape(n, BINS).astype(np.float64), nearest.reshape(n, BINS)


def environment_signatures(tree: PointTree, p: np.ndarray, r2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For C placing points p (C,3) [m] and squared radii r2 (C,) [m^2]: the area points within
    the radius per region (C,32) and the distance of the nearest of them t_ab (C,32) [m] (inf
    where none), as the reference has them. A candidate with an area point whose squared
    distance lies within ``TIE`` of its r2 (where the order of the sum could decide) is done
    again by :func:`_by_einsum`, as the reference decides it."""
    node_lo, node_hi, ranges = heap_arrays(tree)
    p = np.ascontiguousarray(p, dtype=np.float64)
    r2 = np.ascontiguousarray(r2, dtype=np.float64)
    counts, nearest, ties = _environment(
        node_lo, node_hi, ranges, (1 << tree.depth) - 1, np.ascontiguousarray(tree.xyz), p, r2
    )
    redo = np.flatnonzero(ties)
    points = np.ascontiguousarray(tree.xyz.T)
    for s in range(0, len(redo), REDO_CHUNK):
        rows = redo[s : s + REDO_CHUNK]
        counts[rows], nearest[rows] = _by_einsum(points, p[rows], r2[rows])
    return counts, nearest
