"""Supporting contacts (features 0-2): the vertical distance from each object point down to
the placing area, and the min, max and variance of the k smallest (paper: Features).

Only the k smallest distances matter, so most object points need no search. The object's
points are grouped in small clusters (the leaves of its kd-tree); a cluster's lowest point
minus the highest area point the search can find in the grid cells under it bounds every
distance in it from below (rounding is monotone, so the bound is exact). Per candidate, a
compiled loop measures the clusters from the lowest up, skipping those whose bound exceeds the
k-th smallest distance so far and stopping at the first whose lowest point is above it by more
than the highest area point under the whole object. Each measured point is measured exactly as
in the reference (the same :class:`~placebot.features.below.BelowIndex` search, mostly by
:class:`~placebot.features.below_table.BelowTable` look-up, with the same floating-point
operations in the same order), so the k smallest are the same numbers.
"""

from __future__ import annotations

import numba
import numpy as np

from placebot.features.below_table import BelowTable
from placebot.features.range_max import RangeMax2D


@numba.njit(cache=True, inline="always")
def _count_at_or_below(keys: np.ndarray, key: float, lo: int, hi: int) -> int:
    """``np.searchsorted(keys, key, side="right")`` for sorted keys, the number at or below key,
    known to lie in lo..hi."""
    while lo < hi:
        mid = (lo + hi) >> 1
        if keys[mid] <= key:
            lo = mid + 1
        else:
            hi = mid
    return lo


@numba.njit(cache=True, inline="always")
def _top_query(table: np.ndarray, block: int, fill: float, i0: int, i1: int, j0: int, j1: int) -> float:
    """``RangeMax2D.query`` of one rectangle."""
    nx, ny = table.shape[2], table.shape[3]
    i0, i1, j0, j1 = i0 // block, i1 // block, j0 // block, j1 // block
    if i1 < 0 or i0 > nx - 1 or j1 < 0 or j0 > ny - 1:
        return fill
    i0, i1 = min(max(i0, 0), nx - 1), min(max(i1, 0), nx - 1)
    j0, j1 = min(max(j0, 0), ny - 1), min(max(j1, 0), ny - 1)
    a, n = 0, i1 - i0 + 1
    while (2 << a) <= n:
        a += 1
    b, n = 0, j1 - j0 + 1
    while (2 << b) <= n:
        b += 1
    ia, jb = i1 - (1 << a) + 1, j1 - (1 << b) + 1
    m = max(max(table[a, b, i0, j0], table[a, b, ia, j0]), max(table[a, b, i0, jb], table[a, b, ia, jb]))
    return max(m, fill)


@numba.njit(cache=True, inline="always")
def _cells(x: float, y: float, ox: float, oy: float, cell_m: float) -> tuple[int, int]:
    """``BelowIndex.cell_of`` of one position."""
    return np.int64(np.floor((x - ox) / cell_m)), np.int64(np.floor((y - oy) / cell_m))


@numba.njit(cache=True)
def _contacts(
    q: np.ndarray,
    starts: np.ndarray,
    cluster_lo: np.ndarray,
    cluster_hi: np.ndarray,
    z_order: np.ndarray,
    rot: np.ndarray,
    t: np.ndarray,
    k: int,
    ox: float,
    oy: float,
    cell_m: float,
    nx: int,
    ny: int,
    z_min: float,
    span: float,
    bin_m: float,
    nbins: int,
    last: np.ndarray,
    keys: np.ndarray,
    cells: np.ndarray,
    heights: np.ndarray,
    table: np.ndarray,
    block: int,
    fill: float,
) -> np.ndarray:
    """(C,k) the k smallest vertical distances of each placement, sorted."""
    n, n_clusters = len(rot), len(starts) - 1
    out = np.empty((n, k))
    kept = np.empty(k)
    width = 0
    for j in range(n_clusters):
        width = max(width, starts[j + 1] - starts[j])
    buf_z, buf_rel = np.empty(width), np.empty(width)
    buf_cell, buf_b = np.empty(width, dtype=np.int64), np.empty(width, dtype=np.int64)
    buf_pos, buf_upper = np.empty(width, dtype=np.int32), np.empty(width, dtype=np.int32)
    for c in range(n):
        r = rot[c]
        tx, ty, tz = t[c, 0], t[c, 1], t[c, 2]
        # the highest area point the search can find under the whole object
        lx, ly, hx, hy = np.inf, np.inf, -np.inf, -np.inf
        for j in range(n_clusters):
            lx, ly = min(lx, cluster_lo[r, j, 0]), min(ly, cluster_lo[r, j, 1])
            hx, hy = max(hx, cluster_hi[r, j, 0]), max(hy, cluster_hi[r, j, 1])
        i0, j0 = _cells(lx + tx, ly + ty, ox, oy, cell_m)
        i1, j1 = _cells(hx + tx, hy + ty, ox, oy, cell_m)
        under = _top_query(table, block, fill, i0, i1, j0, j1)
        filled, worst, at = 0, 0, np.inf  # kept[:filled] so far; kept[worst] = at, the largest
        for o in range(n_clusters):  # the clusters from the lowest up
            j = z_order[r, o]
            lz = cluster_lo[r, j, 2] + tz
            if filled == k:
                if lz - under > at:  # and so are those of every cluster after it
                    break
                i0, j0 = _cells(cluster_lo[r, j, 0] + tx, cluster_lo[r, j, 1] + ty, ox, oy, cell_m)
                i1, j1 = _cells(cluster_hi[r, j, 0] + tx, cluster_hi[r, j, 1] + ty, ox, oy, cell_m)
                if lz - _top_query(table, block, fill, i0, i1, j0, j1) > at:
                    continue
            first, size = starts[j], starts[j + 1] - starts[j]
            for i in range(size):  # the table look-ups, without branches (vectorized)
                x, y, z = q[r, first + i, 0] + tx, q[r, first + i, 1] + ty, q[r, first + i, 2] + tz
                ci, cj = np.int64(np.floor((x - ox) / cell_m)), np.int64(np.floor((y - oy) / cell_m))
                inside = (ci >= 0) & (ci < nx) & (cj >= 0) & (cj < ny)
                cell = ci * ny + cj if inside else np.int64(-1)
                rel = min(max(z - z_min, -1.0), span - 1.0)
                b = min(max(np.int64(np.floor(rel / bin_m)), 0), nbins - 1)
                b -= np.int64((np.float64(b) * bin_m > rel) & (b > 0))
                b += np.int64((np.float64(b + 1) * bin_m < rel) & (b < nbins - 1))
                flat = max(cell, 0) * (nbins + 1) + b
                buf_z[i], buf_rel[i], buf_cell[i], buf_b[i] = z, rel, cell, b
                buf_pos[i], buf_upper[i] = last[flat], last[flat + 1]
            for i in range(size):
                z, rel, cell, b = buf_z[i], buf_rel[i], buf_cell[i], buf_b[i]
                pos, upper = np.int64(buf_pos[i]), np.int64(buf_upper[i])
                if upper != pos:
                    key = np.float64(cell) * span + rel
                    base = np.float64(max(cell, 0)) * span
                    if cell >= 0 and base + np.float64(b) * bin_m <= key <= base + np.float64(b + 1) * bin_m:
                        pos = _count_at_or_below(keys, key, pos + 1, upper + 1) - 1
                    else:
                        pos = _count_at_or_below(keys, key, 0, len(keys)) - 1
                pos_c = min(max(pos, 0), len(keys) - 1)
                if cell >= 0 and pos >= 0 and cells[pos_c] == cell and rel >= 0.0:
                    d = z - heights[pos_c]
                else:
                    d = z - z_min
                if filled < k:
                    kept[filled] = d
                    filled += 1
                elif d < at:
                    kept[worst] = d
                else:
                    continue
                if filled == k:
                    worst = 0
                    for s in range(1, k):
                        if kept[s] > kept[worst]:
                            worst = s
                    at = kept[worst]
        out[c] = np.sort(kept)
    return out


def contact_features(
    below: BelowTable,
    top: RangeMax2D,
    starts: np.ndarray,
    q: np.ndarray,
    cluster_lo: np.ndarray,
    cluster_hi: np.ndarray,
    rot: np.ndarray,
    t: np.ndarray,
    k: int,
) -> np.ndarray:
    """(C,3): min, max and variance [m, m, m^2] of the k smallest vertical distances from the
    object points down to the area, for C placements: rotation ``rot`` (C,) (an index into the
    rotated points q (R,M,3) and their cluster boxes ``cluster_lo``/``cluster_hi`` (R,K,3)
    [m]; cluster j holds the points ``starts[j]:starts[j + 1]``) and translation t (C,3) [m].
    A point with no area below it measures its height above the area's lowest point."""
    bw = below.below
    kept = _contacts(
        np.ascontiguousarray(q),
        np.ascontiguousarray(starts, dtype=np.int64),
        np.ascontiguousarray(cluster_lo),
        np.ascontiguousarray(cluster_hi),
        np.argsort(cluster_lo[..., 2], axis=1, kind="stable"),
        np.ascontiguousarray(rot, dtype=np.int64),
        np.ascontiguousarray(t),
        int(k),
        float(bw.origin_xy[0]),
        float(bw.origin_xy[1]),
        float(bw.cell_m),
        int(bw.nx),
        int(bw.ny),
        float(bw.z_min),
        float(bw.span),
        float(below.bin_m),
        int(below.nbins),
        below.last,
        bw.keys,
        bw.cells,
        bw.heights,
        top.table,
        int(top.block),
        float(top.fill),
    )
    return np.stack([kept.min(axis=1), kept.max(axis=1), kept.var(axis=1)], axis=1)
