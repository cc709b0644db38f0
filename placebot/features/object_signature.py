"""The object's side of the signatures (features 24-55, and the c_ab and rho_max of 88-119):
its points binned about the placing point, the centre of its box at the placement.

The offsets of the placed points from the placing point do not depend on the placement's
translation, so they are binned once per distinct rotation. Only the points that the
translation's rounding could move to another region (closer than ``margin`` to a boundary:
usually none) and the farthest points of each region (those that can be its c_ab) are computed
per placement, exactly as the reference computes them; the counts, c_ab and rho_max are then
the reference's to the last bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from placebot.features.regions import BINS, near_boundary, region_index


@dataclass(frozen=True)
class ObjectRegions:
    """The regions of one rotated object's points about the centre of its box, valid for every
    translation up to rounding: the counts of the points far from every boundary, and the points
    to recompute per placement (``exact``): those near a boundary (``uncertain``) and those
    that may be the farthest of their region."""

    counts: np.ndarray  # (32,) points per region, of the points far from every boundary
    exact: np.ndarray  # (S,) point indices recomputed per placement
    uncertain: np.ndarray  # (S,) bool: its region, too, is decided per placement

    @staticmethod
    def build(q: np.ndarray, lo: np.ndarray, hi: np.ndarray, margin: float) -> ObjectRegions:
        """For rotated object points q (M,3) [m] with box lo, hi (3,) [m]; ``margin`` [m] bounds
        what the translation's rounding can change."""
        rel = q - (lo + hi) / 2.0
        rho, reg = region_index(rel)
        uncertain = near_boundary(rel, margin)
        sure = ~uncertain
        counts = np.bincount(reg[sure], minlength=BINS)
        top = np.full(BINS, -np.inf)
        np.maximum.at(top, reg[sure], rho[sure])
        exact = np.flatnonzero(uncertain | (sure & (rho >= top[reg] - 2.0 * margin)))
        return ObjectRegions(counts, exact, uncertain[exact])


def object_signatures(
    regions: list[ObjectRegions], q: np.ndarray, rot: np.ndarray, t: np.ndarray, p: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For C placements with rotation ``rot`` (C,) (an index into ``regions`` and the rotated
    points ``q`` (R,M,3)), translation t (C,3) and placing point p (C,3) [m]: object counts
    (C,32), c_ab (C,32) [m] (-inf where empty) and rho_max (C,) [m], as the reference has them."""
    n = len(rot)
    width = max(len(r.exact) for r in regions)
    idx = np.zeros((len(regions), width), dtype=np.int64)
    valid = np.zeros((len(regions), width), dtype=bool)
    uncertain = np.zeros((len(regions), width), dtype=bool)
    base = np.zeros((len(regions), BINS))
    for r, reg in enumerate(regions):
        s = len(reg.exact)
        idx[r, :s], valid[r, :s], uncertain[r, :s] = reg.exact, True, reg.uncertain
        base[r] = reg.counts
    pts = idx[rot]  # (C,S)
    world = q[rot[:, None], pts] + t[:, None, :]  # as the reference: rotated points plus translation
    rho, region = region_index(world - p[:, None, :])
    flat = (np.arange(n)[:, None] * BINS + region)[valid[rot]]
    counts = base[rot] + np.bincount(flat, weights=uncertain[rot][valid[rot]], minlength=n * BINS).reshape(n, BINS)
    c_ab = np.full(n * BINS, -np.inf)
    np.maximum.at(c_ab, flat, rho[valid[rot]])
    rho_max = np.where(valid[rot], rho, -np.inf).max(axis=1)
    return counts, c_ab.reshape(n, BINS), rho_max
