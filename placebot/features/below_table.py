"""The below-search of :class:`~placebot.features.below.BelowIndex` answered mostly by table
look-up: the same answers, bit for bit, without most of its binary searches.

The index's keys are sorted by (cell, height). For every cell and every height bin edge the
table holds the position of the last key at or below the edge; a query between two edges of
its cell whose positions agree has its answer there, since no key lies between. Only the
queries with keys in their own bin (a surface within ``bin_m`` of the point) are searched.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from placebot.features.below import BelowIndex

BIN_M = 0.00005
"""The finest height bins [m]; coarser where the table would exceed ``MAX_ENTRIES`` (2 MB)."""
MAX_ENTRIES = 500_000


@dataclass(frozen=True)
class BelowTable:
    """``last[cell * (nbins + 1) + b]``: the position of the last key of ``below`` not above
    ``cell * span + b * bin_m`` (-1 if none)."""

    below: BelowIndex
    bin_m: float
    nbins: int
    last: np.ndarray  # (nx * ny * (nbins + 1),) int32

    @staticmethod
    def build(below: BelowIndex) -> BelowTable:
        """The table of ``below``: bins of ``BIN_M``, coarser if the grid is large."""
        cells = below.nx * below.ny
        height = below.span - 1.0  # the keys' heights above z_min span [0, height]
        bin_m = max(BIN_M, height * (cells + 1) / MAX_ENTRIES)
        nbins = int(np.ceil(height / bin_m)) + 1  # nbins * bin_m > height
        edges = np.arange(cells)[:, None] * below.span + np.arange(nbins + 1) * bin_m
        last = (np.searchsorted(below.keys, edges.ravel(), side="right") - 1).astype(np.int32)
        return BelowTable(below, float(bin_m), nbins, last)

    def drop(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        """The vertical distance [m] from points (x, y, z) (1-D, [m]) down to the highest area
        point ``below.height_below`` finds, or down to the area's lowest point where it finds
        none: ``z - height_below``, as the reference computes it, bit for bit."""
        bw = self.below
        i = np.floor((x - bw.origin_xy[0]) / bw.cell_m).astype(np.int64)
        j = np.floor((y - bw.origin_xy[1]) / bw.cell_m).astype(np.int64)
        inside = (i >= 0) & (i < bw.nx) & (j >= 0) & (j < bw.ny)
        cell = (i * bw.ny + j) * inside - ~inside  # -1 off the grid
        rel = np.clip(z - bw.z_min, -1.0, bw.span - 1.0)
        key = cell * bw.span + rel
        # the bin of rel, so that b * bin_m <= rel <= (b + 1) * bin_m as floats
        b = np.clip(np.floor(rel / self.bin_m).astype(np.int64), 0, self.nbins - 1)
        b -= (b * self.bin_m > rel) & (b > 0)
        b += ((b + 1) * self.bin_m < rel) & (b < self.nbins - 1)
        flat = np.maximum(cell, 0) * (self.nbins + 1) + b
        pos, upper = self.last.take(flat).astype(np.int64), self.last.take(flat + 1)
        search = np.flatnonzero(upper != pos)
        if len(search):
            pos[search] = np.searchsorted(bw.keys, key.take(search), side="right") - 1
        pos_c = np.clip(pos, 0, len(bw.keys) - 1)
        found = inside & (pos >= 0) & (bw.cells.take(pos_c) == cell) & (rel >= 0.0)
        return z - np.where(found, bw.heights.take(pos_c), bw.z_min)
