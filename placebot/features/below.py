"""The area below a point: "the highest area point at most one grid cell away horizontally and
not above q" (the vertical distances of the supporting contacts, features 0-2)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NEIGHBOURS = [(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1)]


@dataclass(frozen=True)
class BelowIndex:
    """The area's points bucketed on a horizontal grid, each cell also holding its eight
    neighbours' points, sorted by (cell, height): "the highest area point below q within about
    a cell" is then one binary search."""

    origin_xy: np.ndarray  # (2,) [m]
    cell_m: float
    ny: int
    nx: int
    z_min: float
    span: float
    keys: np.ndarray  # (K,) cell * span + (z - z_min), sorted
    cells: np.ndarray  # (K,) the cell of each key
    heights: np.ndarray  # (K,) z of each key [m]

    @staticmethod
    def build(area_points: np.ndarray, cell_m: float) -> BelowIndex:
        """For area points (P,3) [m] and the grid's cell ``cell_m`` [m]."""
        xy = area_points[:, :2]
        origin = xy.min(axis=0) - cell_m
        ij = np.floor((xy - origin) / cell_m).astype(np.int64)
        nx, ny = int(ij[:, 0].max()) + 2, int(ij[:, 1].max()) + 2
        z = area_points[:, 2].astype(np.float64)
        z_min = float(z.min())
        span = float(z.max() - z_min) + 1.0
        cells, heights = [], []
        for di, dj in NEIGHBOURS:
            ci, cj = ij[:, 0] + di, ij[:, 1] + dj
            ok = (ci >= 0) & (ci < nx) & (cj >= 0) & (cj < ny)
            cells.append(ci[ok] * ny + cj[ok])
            heights.append(z[ok])
        c = np.concatenate(cells)
        h = np.concatenate(heights)
        keys = c * span + (h - z_min)
        order = np.argsort(keys, kind="stable")
        return BelowIndex(origin, cell_m, ny, nx, z_min, span, keys[order], c[order], h[order])

    def cell_of(self, xy: np.ndarray) -> np.ndarray:
        """Grid cell (i, j) (..., 2) of horizontal positions ``xy`` (..., 2) [m]; may lie off the
        grid (valid cells: 0 <= i < nx, 0 <= j < ny)."""
        return np.floor((xy - self.origin_xy) / self.cell_m).astype(np.int64)

    def cell_top(self) -> np.ndarray:
        """(nx, ny): the height [m] of the highest area point in each cell's 3x3 neighbourhood
        (the highest ``height_below`` can return there), ``z_min`` where it holds none."""
        top = np.full(self.nx * self.ny, self.z_min)
        np.maximum.at(top, self.cells, self.heights)
        return top.reshape(self.nx, self.ny)

    def height_below(self, q: np.ndarray) -> np.ndarray:
        """For points q (...,3) [m]: the height of the highest area point at most one cell away
        horizontally and not above q, or NaN where there is none."""
        shape = q.shape[:-1]
        q = q.reshape(-1, 3)
        ij = np.floor((q[:, :2] - self.origin_xy) / self.cell_m).astype(np.int64)
        inside = (ij[:, 0] >= 0) & (ij[:, 0] < self.nx) & (ij[:, 1] >= 0) & (ij[:, 1] < self.ny)
        cell = np.where(inside, ij[:, 0] * self.ny + ij[:, 1], -1)
        rel = np.clip(q[:, 2] - self.z_min, -1.0, self.span - 1.0)
        pos = np.searchsorted(self.keys, cell * self.span + rel, side="right") - 1
        pos_c = np.clip(pos, 0, len(self.keys) - 1)
        found = inside & (pos >= 0) & (self.cells[pos_c] == cell) & (rel >= 0.0)
        return np.where(found, self.heights[pos_c], np.nan).reshape(shape)
