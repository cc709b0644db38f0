"""Flat-surface upright (paper: objects "placed with pre-defined upright orientation on the
surface when flat surfaces exist in a placing area such as a table or a pen holder. When no flat
surface can be found, such as for racks or stemware holder, this method would pick placements
randomly").

Flat surfaces are detected in the area's point cloud, not taken from its model:

1. A top-down height map: the area points are binned in ``cell_m`` squares in x, y; each cell
   keeps its highest point.
2. A cell is *flat* when no neighbour in its 3x3 neighbourhood is more than ``flat_tol_m``
   higher and at least 4 of its 8 neighbours are within ``flat_tol_m`` of it. (A cell that
   caught no top point shows a lower surface, e.g. the underside of a table: it is not flat
   itself but does not spoil its neighbours.)
3. A candidate is *on a flat surface* when it is upright (orientation 0 or 1: the object's
   model z up, its pre-defined upright pose), at least ``coverage`` of the cells under its
   footprint (the x-y box of its points) hold points, at least ``coverage`` of those are flat
   cells, their heights span at most ``flat_tol_m``, and its lowest point is within
   ``contact_tol_m`` above them. The 2 cm cells hold a few points each at the study's 5000
   area points (a 60 cm table top gets about 2300).

Candidates on a flat surface rank first, in random order; the rest follow in random order.
With none on a flat surface, the ranking is random (chance). Seeded.
"""

from __future__ import annotations

import warnings

import numpy as np

from placebot.baselines.base import Baseline, CandidateSet

UPRIGHT = (0, 1)


def height_map(area_points: np.ndarray, cell_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Top-down heights (X,Y) [m] (NaN for empty cells) and the map's x-y origin (2,) [m]."""
    A = np.asarray(area_points, dtype=np.float64)
    origin = A[:, :2].min(axis=0)
    ij = np.floor((A[:, :2] - origin) / cell_m).astype(np.int64)
    shape = tuple(ij.max(axis=0) + 1)
    H = np.full(shape, -np.inf)
    np.maximum.at(H, (ij[:, 0], ij[:, 1]), A[:, 2])
    H[np.isinf(H)] = np.nan
    return H, origin


def flat_cells(H: np.ndarray, flat_tol_m: float) -> np.ndarray:
    """Flat cells of a height map (see the module doc)."""
    X, Y = H.shape
    P = np.pad(H, 1, constant_values=np.nan)
    nb = np.stack([P[i : i + X, j : j + Y] for i in range(3) for j in range(3) if (i, j) != (1, 1)])
    with warnings.catch_warnings():  # all-empty neighbourhoods give NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        higher = np.nanmax(nb, axis=0) - H
    near = (np.abs(nb - H[None]) <= flat_tol_m).sum(axis=0)
    return np.isfinite(H) & ~(higher > flat_tol_m) & (near >= 4)


class FlatUpright(Baseline):
    name = "flat-upright"
    random = True

    def __init__(
        self, cell_m: float = 0.02, flat_tol_m: float = 0.003, coverage: float = 0.7, contact_tol_m: float = 0.01
    ) -> None:
        self.cell_m, self.flat_tol_m, self.coverage, self.contact_tol_m = cell_m, flat_tol_m, coverage, contact_tol_m

    def on_flat(self, cands: CandidateSet) -> np.ndarray:
        """(N,) whether each candidate is upright on a detected flat surface."""
        H, origin = height_map(cands.area_points, self.cell_m)
        F = flat_cells(H, self.flat_tol_m)
        P = np.asarray(cands.object_points, dtype=np.float64)
        out = np.zeros(len(cands.poses), dtype=bool)
        for n in np.flatnonzero(np.isin(cands.orientation_index, UPRIGHT)):
            T = cands.poses[n]
            w = P @ T[:3, :3].T + T[:3, 3]
            lo = np.floor((w[:, :2].min(axis=0) - origin) / self.cell_m).astype(int)
            hi = np.floor((w[:, :2].max(axis=0) - origin) / self.cell_m).astype(int)
            if np.any(hi < 0) or np.any(lo >= H.shape):
                continue
            lo, hi = np.maximum(lo, 0), np.minimum(hi, np.array(H.shape) - 1)
            f = F[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1]
            filled = np.isfinite(H[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1])
            h = H[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1][f]
            if (
                filled.mean() < self.coverage
                or f.sum() < self.coverage * filled.sum()
                or len(h) == 0
                or np.ptp(h) > self.flat_tol_m
            ):
                continue
            out[n] = 0.0 <= w[:, 2].min() - h.max() <= self.contact_tol_m
        return out

    def scores(self, cands: CandidateSet, seed: int) -> np.ndarray:
        u = np.random.default_rng(seed).random(len(cands.poses))
        return self.on_flat(cands).astype(np.float64) + u
