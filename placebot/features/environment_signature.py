"""The environment's side of the signatures (features 56-87, and the t_ab of 88-119): the area
points within ``radius_factor`` x rho_max of the placing point, binned by region, and the
distance of the nearest of each region.

The area's kd-tree is walked for all candidates at once. A node whose box lies within the
radius and on one side of every region boundary adds its point count to its region; one whose
box lies across one of the planes dx = 0, dy = 0, dy = dx, dy = -dx, dz = 0 (and on one side of
everything else) is split between the two regions by a binary search in its points' sorted
values along the plane's normal; one wholly outside the radius is dropped. The points of the
leaves that remain are binned one by one, exactly as the reference bins them. The box tests
are exact where they can be (the signs of the planes' linear forms at a box's corners bound
those of its points) and take a margin where the reference's own arithmetic could decide
otherwise (the cones dz = +-r_h, the sphere, and the split along dy = +-dx, whose sorted values
y - x, x + y round otherwise than the reference's dy - dx, dx + dy: the points within the margin
are binned one by one); so counts and distances are the reference's to the last bit.

t_ab is looked for afterwards, in the boxes counted whole: starting from the nearest points the
first walk met, a box stays while it could hold a point nearer than the nearest known point of
its region, and one of its own points is a known point.
"""

from __future__ import annotations

import numpy as np

from placebot.features.regions import (
    AZIMUTH,
    BINS,
    ROUNDING,
    regions,
    squared_norm,
    within,
)
from placebot.features.tree import PointTree, children, expand_ranges, rank

POINT_BATCH = 1 << 16
"""Points binned per step: keeps the temporaries small (and in cache) whatever the walk leaves."""

def _box_region(x: np.ndarray, y: np.ndarray, u: np.ndarray, v: np.ndarray, z_low: np.ndarray,
                above: np.ndarray, below: np.ndarray) -> np.ndarray:
    """The region of boxes on one side of every boundary, from the sides: dx > 0, dy > 0,
    dy - dx > 0, dx + dy > 0, dz <= 0, above the cone dz = r_h, below the cone dz = -r_h."""
    u8 = np.uint8
    bits = (y.view(u8) | (x.view(u8) << 1) | (u.view(u8) << 2) | ((~u).view(u8) << 3)
            | (v.view(u8) << 4) | ((~v).view(u8) << 5))
    a = (~above).view(u8) + z_low.view(u8) + below.view(u8)
    return AZIMUTH.take(bits) + 8 * a.astype(np.int64)


def _points(tree: PointTree, ci: np.ndarray, point: np.ndarray, p: tuple[np.ndarray, ...], r2: np.ndarray,
            counts: np.ndarray | None, nearest: np.ndarray) -> None:
    """Bin the tree's points ``point`` (tree order) for candidates ``ci``, exactly as the
    reference: those within the radius add to ``counts`` (unless None) and ``nearest``."""
    X, Y, Z = tree.xyz
    for s in range(0, len(point), POINT_BATCH):
        c, pt = ci[s:s + POINT_BATCH], point[s:s + POINT_BATCH]
        dx, dy, dz = X.take(pt) - p[0].take(c), Y.take(pt) - p[1].take(c), Z.take(pt) - p[2].take(c)
        sel = np.flatnonzero(within(dx, dy, dz, r2.take(c)))
        rho, reg = regions(dx.take(sel), dy.take(sel), dz.take(sel))
        flat = c.take(sel) * BINS + reg
        if counts is not None:
            counts += np.bincount(flat, minlength=len(counts))
        np.minimum.at(nearest, flat, rho)


def _leaves(tree: PointTree, cand: np.ndarray, node: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(candidate, point) of every point of the leaves ``node`` of candidates ``cand``."""
    start = tree.starts[tree.depth]
    which, point = expand_ranges(start.take(node), np.diff(start).take(node))
    return cand.take(which), point


def environment_signatures(
    tree: PointTree, p: np.ndarray, r2: np.ndarray, margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """For C placing points p (C,3) [m] and squared radii r2 (C,) [m^2]: the area points within
    the radius per region (C,32) and the distance of the nearest of them t_ab (C,32) [m] (inf
    where none), as the reference has them. ``margin`` [m] is the slack of the tests that
    rounding could decide otherwise (the cones, and the planes dy = +-dx).

    Two walks: the first counts (and bins the points of the leaves it reaches one by one); the
    second looks for each region's nearest point in the boxes the first counted whole, starting
    from the nearest points the first found."""
    n = len(p)
    pc = tuple(np.ascontiguousarray(p[:, k]) for k in range(3))
    px, py, pz = pc
    pu, pv = py - px, px + py
    counts = np.zeros(n * BINS)
    nearest = np.full(n * BINS, np.inf)
    inside_f = 1.0 - ROUNDING
    r2_in, r2_out = r2 * (1.0 - 2.0 * ROUNDING), r2 * (1.0 + 2.0 * ROUNDING)  # surely within, surely beyond
    counted: list[list[tuple[np.ndarray, np.ndarray, np.ndarray]]] = []  # per level: (cand, node, region)
    loose_c, loose_p = [], []  # points to bin one by one
    fc, fn = np.arange(n), np.zeros(n, dtype=np.int64)
    for level in range(tree.depth):
        lo, hi, start = tree.lo[level], tree.hi[level], tree.starts[level]
        size = np.diff(start)
        qx, qy, qz = px.take(fc), py.take(fc), pz.take(fc)
        ax, bx = lo[0].take(fn) - qx, hi[0].take(fn) - qx  # the box, relative to p
        ay, by = lo[1].take(fn) - qy, hi[1].take(fn) - qy
        az, bz = lo[2].take(fn) - qz, hi[2].take(fn) - qz
        gx = np.minimum(np.maximum(ax, 0.0), bx)  # the nearest offset along x (0 across)
        gy = np.minimum(np.maximum(ay, 0.0), by)
        gz = np.minimum(np.maximum(az, 0.0), bz)
        near_h = gx * gx + gy * gy
        far_h = np.maximum(ax * ax, bx * bx) + np.maximum(ay * ay, by * by)
        keep = near_h + gz * gz < r2_out.take(fc)
        rh_min, rh_max = np.sqrt(near_h), np.sqrt(far_h)
        # the side of each boundary the box is on, and whether it straddles it: the planes dx = 0,
        # dy = 0, dy = dx, dy = -dx, dz = 0 (exact: the box's corners have its points' signs) and
        # the cones dz = +-r_h (with the margin)
        sx, sy, sz = ax > 0.0, ay > 0.0, bz < 0.0
        su, sv = ay - bx > 0.0, ax + ay > 0.0
        cut = [~(sx | (bx < 0.0)), ~(sy | (by < 0.0)), ~(su | (by - ax < 0.0)), ~(sv | (bx + by < 0.0)),
               ~(sz | (az > 0.0))]
        above, below = az - rh_max > margin, bz + rh_max < -margin
        ok = ((far_h + np.maximum(az * az, bz * bz) < r2_in.take(fc)) & (above | (bz - rh_min < -margin))
              & (below | (az + rh_min > margin)))
        cuts = cut[0].view(np.uint8) + cut[1].view(np.uint8) + cut[2].view(np.uint8) + cut[3].view(np.uint8) \
            + cut[4].view(np.uint8)
        whole = np.flatnonzero(ok & (cuts == 0))
        single = ok & (cuts == 1)
        split = np.flatnonzero(keep & ~ok | (ok & (cuts > 1)))
        # a box on one side of every boundary: its points, all in one region
        wr = _box_region(*(f.take(whole) for f in (sx, sy, su, sv, sz, above, below)))
        wc, wn = fc.take(whole), fn.take(whole)
        counts += np.bincount(wc * BINS + wr, weights=size.take(wn), minlength=n * BINS)
        here = [(wc, wn, wr)]
        # a box across one plane: its points on either side, by the plane's sorted values
        values, index = tree.sorted_forms[level]
        for f, (cf, q) in enumerate(zip(cut, (px, py, pu, pv, pz))):
            e = np.flatnonzero(single & cf)
            if len(e) == 0:
                continue
            c, node = fc.take(e), fn.take(e)
            sizes = size.take(node)
            if f in (2, 3):  # dy - dx, dx + dy: the points within the margin are binned one by one
                neg = rank(values[f], node, q.take(c) - margin, right=False)
                pos = sizes - rank(values[f], node, q.take(c) + margin, right=True)
                which, slot = expand_ranges(node * values.shape[2] + neg, sizes - neg - pos)
                loose_c.append(c.take(which))
                loose_p.append(index[f].ravel().take(slot))
            else:  # dx >= 0, dy >= 0 take the points on the plane, and so does dz <= 0
                neg = rank(values[f], node, q.take(c), right=f == 4)
                pos = sizes - neg
            flags = [g.take(e) for g in (sx, sy, su, sv, sz, above, below)]
            for side, number in ((False, neg), (True, pos)):
                flags[f] = np.full(len(e), side != (f == 4))  # the side dz <= 0 is the first
                r = _box_region(*flags)
                counts += np.bincount(c * BINS + r, weights=number, minlength=n * BINS)
                has = np.flatnonzero(number > 0)
                here.append((c.take(has), node.take(has), r.take(has)))
        counted.append(here)
        fc, fn = np.repeat(fc.take(split), 2), children(fn.take(split))
    # the leaves reached and the loose points, point by point
    ci, point = _leaves(tree, fc, fn)
    _points(tree, np.concatenate([ci] + loose_c), np.concatenate([point] + loose_p), pc, r2, counts, nearest)
    # t_ab: a box counted whole stays while it may hold a point nearer than the nearest known
    # point of its region; a point of each box is a known point
    X, Y, Z = tree.xyz
    nc = nn = nr = np.zeros(0, dtype=np.int64)
    for level in range(tree.depth):
        lo, hi, start = tree.lo[level], tree.hi[level], tree.starts[level]
        nc = np.concatenate([nc] + [a for a, _, _ in counted[level]])
        nn = np.concatenate([nn] + [b for _, b, _ in counted[level]])
        nr = np.concatenate([nr] + [r for _, _, r in counted[level]])
        qx, qy, qz = px.take(nc), py.take(nc), pz.take(nc)
        first = start.take(nn)
        rho, reg = regions(X.take(first) - qx, Y.take(first) - qy, Z.take(first) - qz)
        np.minimum.at(nearest, nc * BINS + reg, rho)
        g = [np.minimum(np.maximum(lo[k].take(nn) - q, 0.0), hi[k].take(nn) - q) for k, q in enumerate((qx, qy, qz))]
        b = nearest.take(nc * BINS + nr)
        still = np.flatnonzero(squared_norm(*g) * inside_f <= b * b)
        nc, nn, nr = np.repeat(nc.take(still), 2), children(nn.take(still)), np.repeat(nr.take(still), 2)
    ci, point = _leaves(tree, nc, nn)
    _points(tree, ci, point, pc, r2, None, nearest)
    return counts.reshape(n, BINS), nearest.reshape(n, BINS)
