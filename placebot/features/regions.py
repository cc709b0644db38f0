"""The 32 regions of the signatures of geometry (paper: Features, Fig. 4d): offsets from the
placing point binned by inclination and azimuth.

Inclination theta in [0, 180] deg from +z and azimuth phi in [0, 360) deg from +x (area frame)
give 4 x 8 regions Omega_ab, a = floor(theta / 45), b = floor(phi / 45), flattened as a*8+b.
The bins are found by comparisons (dz against rho cos 45 deg, the signs of dx, dy, dy - dx and
dx + dy) rather than by arccos and arctan2; a point on a boundary goes to the higher bin, as in
``region_index_reference`` (the test oracle ``tests/features_reference.py``). Everything here works on the three
coordinates as separate one-dimensional arrays.
"""

from __future__ import annotations

import numpy as np

BINS = 32
COS45 = float(np.cos(np.pi / 4.0))
ROUNDING = 1e-9
"""Relative slack [1] of every test that stands in for the reference's own arithmetic (a box's
corners for its points, translation-free offsets for placed ones): far above the rounding of
float64 (1e-16), so only what is closer than that to a boundary is decided point by point."""


def _azimuth_table() -> np.ndarray:
    """b for each 6-bit pattern of (dy >= 0, dx >= 0, dy - dx >= 0, dy - dx <= 0, dx + dy >= 0,
    dx + dy <= 0): the quadrant, then the half of it (the higher bin on a boundary)."""
    table = np.zeros(64, dtype=np.int64)
    for bits in range(64):
        up, right, d_ge, d_le, s_ge, s_le = ((bits >> i) & 1 for i in range(6))
        if up and right:
            quadrant, second_half = 0, d_ge  # dy >= dx
        elif up:
            quadrant, second_half = 1, s_le  # dy <= -dx
        elif not right:
            quadrant, second_half = 2, d_le  # dy <= dx
        else:
            quadrant, second_half = 3, s_ge  # -dy <= dx
        table[bits] = 2 * quadrant + second_half
    return table


AZIMUTH = _azimuth_table()


def regions(dx: np.ndarray, dy: np.ndarray, dz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rho [m], region a*8+b) of offsets (dx, dy, dz) [m] (same shapes) from the placing point.

    ``dy - dx`` and ``dx + dy`` have the signs of the comparisons ``dy >= dx`` and
    ``dy <= -dx`` (a float difference is zero only for equal numbers), so the regions are
    exactly those of ``region_index_reference`` (the test oracle ``tests/features_reference.py``)."""
    rho = np.sqrt(dx * dx + dy * dy + dz * dz)
    c = rho * COS45
    d, s = dy - dx, dx + dy
    u8 = np.uint8
    bits = (
        (dy >= 0.0).view(u8)
        | ((dx >= 0.0).view(u8) << 1)
        | ((d >= 0.0).view(u8) << 2)
        | ((d <= 0.0).view(u8) << 3)
        | ((s >= 0.0).view(u8) << 4)
        | ((s <= 0.0).view(u8) << 5)
    )
    # theta >= 45, 90, 135 deg  <=>  dz <= rho cos 45, dz <= 0, dz <= -rho cos 45; 0 at rho = 0
    a = ((dz <= c).view(u8) + (dz <= 0.0).view(u8) + (dz <= -c).view(u8)) * (rho > 0.0).view(u8)
    return rho, AZIMUTH.take(bits) + 8 * a.astype(np.int64)


def region_index(rel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rho [m], region a*8+b) of offsets rel (...,3) [m] from the placing point."""
    return regions(rel[..., 0], rel[..., 1], rel[..., 2])


def squared_norm(dx: np.ndarray, dy: np.ndarray, dz: np.ndarray) -> np.ndarray:
    """dx^2 + dy^2 + dz^2 [m^2], summed in the order of the reference's ``np.einsum`` (x, z,
    then y: checked in the tests); the environment's walk settles the rare near ties with einsum
    itself (``placebot.features.environment_signature``)."""
    return (dx * dx + dz * dz) + dy * dy


def near_boundary(rel: np.ndarray, margin: float) -> np.ndarray:
    """Whether offsets rel (...,3) [m] lie within ``margin`` [m] of a region boundary (or of
    the placing point itself)."""
    dx, dy, dz = rel[..., 0], rel[..., 1], rel[..., 2]
    c = np.sqrt(dx * dx + dy * dy + dz * dz) * COS45
    near = np.abs(dx) <= margin
    for v in (dy, dz, dy - dx, dx + dy, dz - c, dz + c):
        near |= np.abs(v) <= margin
    return near
