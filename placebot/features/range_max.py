"""An upper bound of the maximum of a 2-D grid over any rectangle of cells, in four look-ups (a
sparse table); exact for grids of up to ``MAX_CELLS`` cells, over blocks of cells beyond."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MAX_CELLS = 65536
"""Larger grids are first reduced to the maxima of square blocks of cells (then a rectangle's
maximum is bounded by that of the blocks it touches): the table stays below 20 MB."""


@dataclass(frozen=True)
class RangeMax2D:
    """``table[a, b, i, j]`` is the maximum of ``grid[i:i + 2**a, j:j + 2**b]`` (``-inf`` past
    the grid's end), ``grid`` the blocks of ``block`` x ``block`` cells: a rectangle is covered by
    four such entries."""

    table: np.ndarray  # (A, B, nx, ny)
    block: int
    fill: float  # the value of a rectangle off the grid, and the least of every answer

    @staticmethod
    def build(grid: np.ndarray, fill: float) -> RangeMax2D:
        """For ``grid`` (nx, ny); ``fill`` is what a rectangle off the grid gives."""
        block = 1
        while grid.size > MAX_CELLS:
            nx, ny = grid.shape
            padded = np.full((nx + nx % 2, ny + ny % 2), -np.inf)
            padded[:nx, :ny] = grid
            grid = padded.reshape(padded.shape[0] // 2, 2, padded.shape[1] // 2, 2).max(axis=(1, 3))
            block *= 2
        nx, ny = grid.shape
        levels_x, levels_y = int(nx).bit_length(), int(ny).bit_length()
        table = np.full((levels_x, levels_y, nx, ny), -np.inf)
        table[0, 0] = grid
        for a in range(levels_x):
            if a > 0:
                h = 1 << (a - 1)
                table[a, 0, : nx - h] = np.maximum(table[a - 1, 0, : nx - h], table[a - 1, 0, h:])
            for b in range(1, levels_y):
                h = 1 << (b - 1)
                table[a, b, :, : ny - h] = np.maximum(table[a, b - 1, :, : ny - h], table[a, b - 1, :, h:])
        return RangeMax2D(table, block, float(fill))

    def query(self, i0: np.ndarray, i1: np.ndarray, j0: np.ndarray, j1: np.ndarray) -> np.ndarray:
        """At least the maximum over the cells ``i0..i1`` x ``j0..j1`` of the grid (inclusive,
        any shape, clipped to the grid; the maximum itself unless the grid was reduced to
        blocks), and at least ``fill``; ``fill`` for a rectangle wholly off the grid."""
        _, _, nx, ny = self.table.shape
        i0, i1, j0, j1 = (np.floor_divide(v, self.block) for v in (i0, i1, j0, j1))
        off = (i1 < 0) | (i0 > nx - 1) | (j1 < 0) | (j0 > ny - 1)
        i0, i1 = np.clip(i0, 0, nx - 1), np.clip(i1, 0, nx - 1)
        j0, j1 = np.clip(j0, 0, ny - 1), np.clip(j1, 0, ny - 1)
        a = np.log2(i1 - i0 + 1).astype(np.int64)
        b = np.log2(j1 - j0 + 1).astype(np.int64)
        ia, jb = i1 - (1 << a) + 1, j1 - (1 << b) + 1
        flat = self.table.ravel()
        base = (a * self.table.shape[1] + b) * nx
        row0, row1 = (base + i0) * ny, (base + ia) * ny
        m = np.maximum(
            np.maximum(flat.take(row0 + j0), flat.take(row1 + j0)),
            np.maximum(flat.take(row0 + jb), flat.take(row1 + jb)),
        )
        return np.where(off, self.fill, np.maximum(m, self.fill))
