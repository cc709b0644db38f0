"""Caging (features 3-23): the area's points in the 3x3x3 zones around the object's box
(paper: Features, Fig. 4b-c).

The zones split the object's axis-aligned box (area frame, at the placement) scaled by
``cage_scale`` about its centre; along each axis the middle third is the box scaled by
``cage_centre_scale``. Index i is vertical (0 bottom, 1 middle, 2 top), j is along x (0: -x,
1: middle, 2: +x), k along y.

Every feature is an extreme coordinate of the area points in a union of zones: the highest
point of each column (j, k), and per layer i the highest x of zones (i, 0, *), the lowest x of
(i, 2, *), the highest y of (i, *, 0) and the lowest y of (i, *, 2). The area's kd-tree is
walked for all candidates at once, as a branch and bound: a node inside the cage whose box lies
in one column (or one layer's side zone) gives that extreme from its box; a node stays in the
walk only while its box could still beat the best known value of an extreme it overlaps, and
the leaves that remain are looked at point by point. A point's zone is a monotone function of
each coordinate, so a box's corners decide every test exactly: the result is the reference's
(``placebot.features.reference``) to the last bit.
"""

from __future__ import annotations

import numpy as np

from placebot.features.tree import PointTree, children, expand_ranges, rank

POINT_BATCH = 1 << 16
"""Points looked at per step, at the leaves."""
RANGES = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))
"""The zone ranges lo..hi a box can span along an axis."""
RANGE_OF = np.full(9, -1, dtype=np.int64)
for _r, (_lo, _hi) in enumerate(RANGES):
    RANGE_OF[_lo * 3 + _hi] = _r


def _zone(d: np.ndarray, inner: np.ndarray) -> np.ndarray:
    """Zone index 0/1/2 (uint8) of offsets d [m] along an axis, for the centre zone's half-widths
    ``inner`` [m]: as the reference's ``(d > -inner) + (d > inner)``."""
    return (d > -inner).view(np.uint8) + (d > inner).view(np.uint8)


def _range_min(best: np.ndarray, axis: int) -> np.ndarray:
    """The minimum of ``best`` over each zone range of ``axis`` (length 3), as a last axis of 6."""
    b0, b1, b2 = (np.take(best, i, axis=axis) for i in range(3))
    m01, m12 = np.minimum(b0, b1), np.minimum(b1, b2)
    return np.stack([b0, m01, np.minimum(m01, b2), b1, m12, b2], axis=-1)


class _Extremes:
    """The best values so far of C candidates, every one to be maximized: the highest z of each
    column (j, k) relative to the box centre (``top``, (C,9)), and per layer i (``sides``, 4 x
    (C,3)) x of zones (i, 0, *), -x of (i, 2, *), y of (i, *, 0) and -y of (i, *, 2) [m]."""

    def __init__(self, n: int) -> None:
        self.top = np.full(n * 9, -np.inf)
        self.sides = [np.full(n * 3, -np.inf) for _ in range(4)]

    def add(self, c: np.ndarray, zi: np.ndarray, zj: np.ndarray, zk: np.ndarray, top_z: np.ndarray,
            lo_x: np.ndarray, hi_x: np.ndarray, lo_y: np.ndarray, hi_y: np.ndarray) -> None:
        """Points or boxes of candidates c, each in zone (zi, zj, zk) (a box's zone along an axis
        counts only where it is one): highest z relative to the centre, lowest and highest x, y
        [m]."""
        np.maximum.at(self.top, c * 9 + zj * 3 + zk, top_z)
        layer = c * 3 + zi
        for s, (sel, v) in enumerate(((zj == 0, hi_x), (zj == 2, -lo_x), (zk == 0, hi_y), (zk == 2, -lo_y))):
            w = np.flatnonzero(sel)
            np.maximum.at(self.sides[s], layer.take(w), v.take(w))

    def bounds(self) -> tuple[np.ndarray, list[np.ndarray]]:
        """The best values' minima over zone ranges: (C*36,) of the columns (range of j, range
        of k), and for each side (C*6,) over layers."""
        n = len(self.top) // 9
        top = _range_min(_range_min(self.top.reshape(n, 3, 3), 2), 1)  # (C, range of k, range of j)
        return np.swapaxes(top, 1, 2).ravel(), [_range_min(s.reshape(n, 3), 1).ravel() for s in self.sides]

    def features(self, lo: np.ndarray, hi: np.ndarray, empty: float) -> np.ndarray:
        n = len(lo)
        out = np.full((n, 21), empty)
        top = self.top.reshape(n, 9)
        out[:, 0:9] = np.where(np.isfinite(top), top, empty)
        s0, s1, s2, s3 = (s.reshape(n, 3) for s in self.sides)
        gaps = (lo[:, 0:1] - s0, -s1 - hi[:, 0:1], lo[:, 1:2] - s2, -s3 - hi[:, 1:2])
        for s, v in enumerate(gaps):
            for i in range(3):
                out[:, 9 + 4 * i + s] = np.where(np.isfinite(v[:, i]), v[:, i], empty)
        return out


def _add_points(ext: _Extremes, tree: PointTree, ci: np.ndarray, point: np.ndarray, C: list[np.ndarray],
                O: list[np.ndarray], K: list[np.ndarray]) -> None:
    """Add the tree's points ``point`` (tree order) to the extremes of candidates ``ci``, exactly
    as the reference: their offsets from the box centre C, inside the cage O, zoned by K."""
    x, y, z = (tree.xyz[k].take(point) for k in range(3))
    d = [x - C[0].take(ci), y - C[1].take(ci), z - C[2].take(ci)]
    inside = (np.abs(d[0]) <= O[0].take(ci)) & (np.abs(d[1]) <= O[1].take(ci)) & (np.abs(d[2]) <= O[2].take(ci))
    sel = np.flatnonzero(inside)
    ci = ci.take(sel)
    zj, zk, zi = (_zone(d[k].take(sel), K[k].take(ci)).astype(np.int64) for k in range(3))
    x, y = x.take(sel), y.take(sel)
    ext.add(ci, zi, zj, zk, d[2].take(sel), x, x, y, y)


SIDES = ((0, 1, True), (0, 1, False), (1, 0, True), (1, 0, False))
"""Per side feature (-x, +x, -y, +y): its axis, the other horizontal axis, and whether it is the
low zone (0: the highest coordinate in it counts) or the high one (2: the lowest)."""


def caging_features(
    tree: PointTree, lo: np.ndarray, hi: np.ndarray, outer: float, centre: float, empty: float
) -> np.ndarray:
    """(C,21) for object boxes ``lo``/``hi`` (C,3) [m] and the area's tree: 9 column heights
    (highest area point in column (j,k), relative to the box centre, j-major), then for each
    layer i the side distances to the -x, +x, -y, +y zones [m]."""
    n = len(lo)
    c = (lo + hi) / 2.0
    e = np.maximum((hi - lo) / 2.0, 1e-9)
    oe, ce = outer * e, centre * e  # as the reference
    C, O, K = ([np.ascontiguousarray(a[:, k]) for k in range(3)] for a in (c, oe, ce))
    ext = _Extremes(n)
    fc, fn = np.arange(n), np.zeros(n, dtype=np.int64)
    for level in range(tree.depth):
        values = tree.sorted_forms[level][0]
        width = values.shape[2]
        low = [tree.lo[level][k].take(fn) for k in range(3)]  # the box
        high = [tree.hi[level][k].take(fn) for k in range(3)]
        mid, half, inner = ([a[k].take(fc) for k in range(3)] for a in (C, O, K))  # the cage
        dl = [low[k] - mid[k] for k in range(3)]  # relative to the cage's centre, as the reference
        dh = [high[k] - mid[k] for k in range(3)]
        meets = ((dh[0] >= -half[0]) & (dl[0] <= half[0]) & (dh[1] >= -half[1]) & (dl[1] <= half[1])
                 & (dh[2] >= -half[2]) & (dl[2] <= half[2]))
        inside = [(dl[k] >= -half[k]) & (dh[k] <= half[k]) for k in range(3)]
        (jl, jh), (kl, kh), (il, ih) = ((_zone(dl[k], inner[k]), _zone(dh[k], inner[k])) for k in range(3))
        # a box inside the cage across x and y and in one column: its highest point in the cage,
        # which is its highest point unless it reaches above (then a search in its sorted z)
        top_done = meets & inside[0] & inside[1] & (jl == jh) & (kl == kh)
        w = np.flatnonzero(top_done)
        v = dh[2].take(w)
        over = np.flatnonzero(v > half[2].take(w))
        if len(over):
            wo = w.take(over)
            node = fn.take(wo)
            r = rank(values[4], node, half[2].take(wo), right=True, offset=mid[2].take(wo))
            v[over] = values[4].ravel().take(node * width + r - 1) - mid[2].take(wo)
        v = np.where(v >= -half[2].take(w), v, -np.inf)
        np.maximum.at(ext.top, fc.take(w) * 9 + jl.take(w) * 3 + kl.take(w), v)
        # a box inside the cage across the other two axes and in one layer, reaching a side zone:
        # its point nearest the object in that zone (a search in its sorted coordinates, unless
        # the box lies wholly in the zone)
        zones = ((jl, jh), (kl, kh))
        side_done = []
        for s, (a, other, low_zone) in enumerate(SIDES):
            z_lo, z_hi = zones[a]
            done = meets & inside[other] & inside[2] & (il == ih) & ((z_lo == 0) if low_zone else (z_hi == 2))
            side_done.append(done)
            w = np.flatnonzero(done)
            v = (high[a] if low_zone else low[a]).take(w)
            part = np.flatnonzero(~(((z_hi == 0) if low_zone else (z_lo == 2)).take(w) & inside[a].take(w)))
            if len(part):
                wp = w.take(part)
                node = fn.take(wp)
                r = rank(values[a], node, (-inner[a] if low_zone else inner[a]).take(wp), right=True,
                         offset=mid[a].take(wp))
                v[part] = values[a].ravel().take(node * width + (r - 1 if low_zone else r))
            d = v - mid[a].take(w)
            ha = half[a].take(w)
            v = np.where((d >= -ha) & (d <= ha), v if low_zone else -v, -np.inf)
            np.maximum.at(ext.sides[s], fc.take(w) * 3 + il.take(w), v)
        # a box stays while it could beat the best value of an extreme it overlaps
        top_b, side_b = ext.bounds()
        jr, kr, ir = RANGE_OF.take(jl * 3 + jh), RANGE_OF.take(kl * 3 + kh), RANGE_OF.take(il * 3 + ih)
        useful = ~top_done & (np.minimum(dh[2], half[2]) > top_b.take(fc * 36 + jr * 6 + kr))
        layers = fc * 6 + ir
        for s, (sel, v) in enumerate(((jl == 0, high[0]), (jh == 2, -low[0]), (kl == 0, high[1]), (kh == 2, -low[1]))):
            useful |= ~side_done[s] & sel & (v > side_b[s].take(layers))
        split = np.flatnonzero(meets & useful)
        fc, fn = np.repeat(fc.take(split), 2), children(fn.take(split))
    start = tree.starts[tree.depth]
    which, point = expand_ranges(start.take(fn), np.diff(start).take(fn))
    ci = fc.take(which)
    for s in range(0, len(point), POINT_BATCH):  # small temporaries, in cache
        _add_points(ext, tree, ci[s:s + POINT_BATCH], point[s:s + POINT_BATCH], C, O, K)
    return ext.features(lo, hi, empty)
