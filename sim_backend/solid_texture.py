"""A procedural solid texture: an albedo in [0, 1] for any 3D point of a body's frame.

Stereo matching needs texture, and a texture both cameras see the same way is one that belongs
to the surface's 3D points, not to the image: here the albedo of a point is value
noise of its coordinates in its body's frame (random lattice values, smooth trilinear
interpolation), so a point has the same albedo in the left and the right image, and the texture
moves with its body. The lattice table is periodic with a prime size (97 cells, 0.49 m), longer
than the stereo search range at the working distance. Pure numpy; the same seed gives the same albedo, bit for
bit.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

FINE_CELL_M = 0.005
"""The fine octave's lattice step [m]: about 2.5 px at 1 m with the 3.8 mm lens."""
_SIZES = (97,)


@lru_cache(maxsize=8)
def _table(seed: int, octave: int) -> np.ndarray:
    n = _SIZES[octave]
    rng = np.random.default_rng([seed, octave])
    return rng.random(n * n * n, dtype=np.float32)


def value_noise(points: np.ndarray, cell_m: float, seed: int, octave: int = 0) -> np.ndarray:
    """Smoothly interpolated lattice noise (N,) in [0, 1) of ``points`` (N,3) [m] on a
    lattice of ``cell_m`` [m]."""
    n = _SIZES[octave]
    tab = _table(seed, octave)
    q = np.asarray(points, dtype=np.float32).T / np.float32(cell_m)  # (3,N): contiguous rows
    base = np.floor(q)
    f = q - base
    f *= f * (3.0 - 2.0 * f)  # smoothstep: no creases at the lattice planes
    i = np.mod(base.astype(np.int32), n)
    j = i + 1
    j[j == n] = 0
    ix = (i[0], j[0])
    iy = (i[1] * n, j[1] * n)
    iz = (i[2] * (n * n), j[2] * (n * n))
    fx, fy, fz = f[0], f[1], f[2]
    gx = 1.0 - fx
    out = np.zeros(q.shape[1], dtype=np.float32)
    for dz, wz in ((0, 1.0 - fz), (1, fz)):
        for dy, wy in ((0, 1.0 - fy), (1, fy)):
            row = iz[dz] + iy[dy]
            out += (wz * wy) * (gx * tab.take(row + ix[0]) + fx * tab.take(row + ix[1]))
    return out


def albedo(points: np.ndarray, seed: int) -> np.ndarray:
    """The solid texture's albedo (N,) in [0.08, 0.92] at ``points`` (N,3) [m] of a body's
    frame, contrast stretched."""
    if len(points) == 0:
        return np.zeros(0, dtype=np.float32)
    v = value_noise(points, FINE_CELL_M, seed, 0)
    return np.clip(0.5 + 2.0 * (v - 0.5), 0.08, 0.92)
