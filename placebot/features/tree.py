"""A balanced kd-tree over a point cloud, stored level by level.

Level ``l`` has ``2**l`` nodes; node ``n`` of level ``l`` holds the points
``starts[l][n]:starts[l][n + 1]`` (in tree order) and its children are nodes ``2n`` and
``2n + 1`` of level ``l + 1``. Each node is split at the median of its widest axis, so the nodes
of a level differ in size by at most one point and every node's box (the tight bounds of its
points) is compact. The features' compiled walks (caging, the environment's signature) take
the nodes in heap order (:func:`heap_arrays`): a node that lies wholly inside or outside of
what a candidate asks about is settled from its box and its point count; only the leaves that
straddle a boundary are looked at point by point.

Coordinates are stored axis by axis (``xyz[0]`` holds every x). A tree may also keep each
node's values along the five directions of the signature's planes, sorted (``sort_forms``), so
that a node across one plane is split by a binary search (:func:`rank`); the area's trees do
not (the compiled walks split such nodes instead).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PointTree:
    """Points [m] in tree order, with every level's node ranges and boxes."""

    xyz: np.ndarray  # (3,n) [m] the points in tree order, axis by axis
    order: np.ndarray  # (n,) index of each tree-ordered point in the points given to build
    starts: tuple[np.ndarray, ...]  # per level l: (2**l + 1,) the node ranges
    lo: tuple[np.ndarray, ...]  # per level l: (3, 2**l) the lowest coordinates of each node [m]
    hi: tuple[np.ndarray, ...]  # per level l: (3, 2**l) the highest [m]
    # per level: the values of x, y, y - x, x + y and z of each node's points, sorted, and the
    # points' indices (both (5, 2**l, width), +inf past a node's end)
    sorted_forms: tuple[tuple[np.ndarray, np.ndarray], ...]

    @property
    def depth(self) -> int:
        """The leaf level."""
        return len(self.starts) - 1

    @staticmethod
    def build(points: np.ndarray, leaf_size: int, sort_forms: bool = True) -> PointTree:
        """The tree of ``points`` (n,3) with leaves of at most ``leaf_size`` points (>= 2);
        ``sort_forms``: with the sorted values of :attr:`sorted_forms` (else that is empty)."""
        pts = np.asarray(points, dtype=np.float64)
        n = len(pts)
        depth = int(np.ceil(np.log2(n / leaf_size))) if n > leaf_size else 0
        order = np.arange(n)
        starts = [np.array([0, n], dtype=np.int64)]
        for _ in range(depth):
            b = starts[-1]
            node = np.repeat(np.arange(len(b) - 1), np.diff(b))
            p = pts[order]
            extent = np.maximum.reduceat(p, b[:-1], axis=0) - np.minimum.reduceat(p, b[:-1], axis=0)
            key = p[np.arange(n), np.argmax(extent, axis=1)[node]]
            # sort within each node by its widest axis (node-major: the offsets keep the nodes
            # apart; any order would give a valid tree, this one gives compact boxes)
            order = order[np.argsort(node * (2.0 * float(np.abs(key).max()) + 1.0) + key, kind="stable")]
            nb = np.empty(2 * (len(b) - 1) + 1, dtype=np.int64)
            nb[0::2] = b
            nb[1::2] = (b[:-1] + b[1:]) // 2
            starts.append(nb)
        tp = pts[order]
        lo = tuple(np.ascontiguousarray(np.minimum.reduceat(tp, b[:-1], axis=0).T) for b in starts)
        hi = tuple(np.ascontiguousarray(np.maximum.reduceat(tp, b[:-1], axis=0).T) for b in starts)
        forms = np.stack([tp[:, 0], tp[:, 1], tp[:, 1] - tp[:, 0], tp[:, 0] + tp[:, 1], tp[:, 2]])
        sorted_forms = tuple(_sorted_rows(forms, b) for b in starts) if sort_forms else ()
        return PointTree(np.ascontiguousarray(tp.T), order, tuple(starts), lo, hi, sorted_forms)


def _sorted_rows(forms: np.ndarray, starts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each node's values of each form, sorted: (F, nodes, width) values (+inf past a node's
    end) and (F, nodes, width) the tree-order index of each value's point."""
    n = forms.shape[1]
    size = np.diff(starts)
    node = np.repeat(np.arange(len(size)), size)
    slot = np.arange(n) - starts[node]
    values = np.full((len(forms), len(size), int(size.max())), np.inf)
    index = np.zeros(values.shape, dtype=np.int64)
    values[:, node, slot] = forms
    index[:, node, slot] = np.arange(n)
    by = np.argsort(values, axis=2, kind="stable")
    return np.take_along_axis(values, by, axis=2), np.take_along_axis(index, by, axis=2)


def rank(
    values: np.ndarray, rows: np.ndarray, x: np.ndarray, right: bool, offset: np.ndarray | None = None
) -> np.ndarray:
    """For rows (R, W) of sorted ``values``: the number of values v of row ``rows[i]`` below
    ``x[i]`` (``right``: at or below), or of ``v - offset[i]`` if given (as floats: monotone in
    v), by a binary search of all rows at once."""
    width = values.shape[1]
    flat = values.ravel()
    base = rows * width
    lo = np.zeros(len(rows), dtype=np.int64)
    hi = np.full(len(rows), width, dtype=np.int64)
    for _ in range(int(width).bit_length()):
        mid = (lo + hi) >> 1
        v = flat.take(base + np.minimum(mid, width - 1))
        if offset is not None:
            v = v - offset
        go = ((v <= x) if right else (v < x)) & (mid < hi)
        lo = np.where(go, mid + 1, lo)
        hi = np.where(go, hi, mid)
    return lo


def heap_arrays(tree: PointTree) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The tree's nodes in heap order, for the compiled walks: node ``2**l - 1 + n`` is node n of
    level l (children of heap node h: ``2h + 1``, ``2h + 2``; leaves from ``2**depth - 1``).
    Returns boxes lo, hi (H,3) [m] and point ranges (H,2) (tree order)."""
    lo = np.ascontiguousarray(np.concatenate(tree.lo, axis=1).T)
    hi = np.ascontiguousarray(np.concatenate(tree.hi, axis=1).T)
    ranges = np.concatenate([np.stack([b[:-1], b[1:]], axis=1) for b in tree.starts]).astype(np.int64)
    return lo, hi, ranges
