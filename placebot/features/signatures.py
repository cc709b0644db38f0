"""Signatures of geometry (features 24-119): points binned by spherical angles about the
placing point (paper: Features, Fig. 4d).

Inclination theta in [0, 180] deg from +z and azimuth phi in [0, 360) deg from +x (area frame)
give 4 x 8 regions Omega_ab, a = floor(theta / 45), b = floor(phi / 45), flattened as a*8+b.
The bins are found by comparisons (cos theta against cos 45 deg, the signs and relative sizes
of dx and dy) rather than by arccos and arctan2: the same regions, an order of magnitude
faster. A point on a boundary goes to the higher bin.
"""

from __future__ import annotations

import numpy as np

BINS = 32
STEP = np.pi / 4.0


COS45 = float(np.cos(STEP))


def region_index(rel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rho, region a*8+b) of offsets rel (...,3) from the placing point."""
    dx, dy, dz = rel[..., 0], rel[..., 1], rel[..., 2]
    rho = np.sqrt(dx * dx + dy * dy + dz * dz)
    # theta >= 45, 90, 135 deg  <=>  dz <= rho cos 45, dz <= 0, dz <= -rho cos 45
    c = rho * COS45
    a = (dz <= c).astype(np.int64) + (dz <= 0.0) + (dz <= -c)
    a = np.where(rho > 0, a, 0)
    # quadrant of phi, then which half of it
    up, right = dy >= 0.0, dx >= 0.0
    quadrant = np.where(up, np.where(right, 0, 1), np.where(right, 3, 2))
    second_half = np.select(
        [quadrant == 0, quadrant == 1, quadrant == 2],
        [dy >= dx, dy <= -dx, dy <= dx],
        default=-dy <= dx,
    )
    b = 2 * quadrant + second_half
    return rho, a * 8 + b


def signature_features(
    obj_world: np.ndarray, p: np.ndarray, area: np.ndarray, radius_factor: float, empty: float
) -> np.ndarray:
    """(C,96) for object points (C,M,3), placing points p (C,3) and area points (P,3): object
    counts per region, counts of area points within ``radius_factor`` x rho_max, and
    c_ab / t_ab (the farthest object point over the nearest such area point per region)."""
    n = len(p)
    rows = np.arange(n)[:, None]
    rho_o, reg_o = region_index(obj_world - p[:, None, :])
    flat_o = (rows * BINS + reg_o).ravel()
    obj_counts = np.bincount(flat_o, minlength=n * BINS).reshape(n, BINS)
    c_ab = np.full(n * BINS, -np.inf)
    np.maximum.at(c_ab, flat_o, rho_o.ravel())
    rho_max = rho_o.max(axis=1)
    rel_e = area[None, :, :] - p[:, None, :]
    r2 = np.einsum("cpk,cpk->cp", rel_e, rel_e)
    ci, pi = np.nonzero(r2 < (radius_factor * rho_max[:, None]) ** 2)  # only the near points get binned
    rho_e, reg_e = region_index(rel_e[ci, pi])
    flat_e = ci * BINS + reg_e
    env_counts = np.bincount(flat_e, minlength=n * BINS).reshape(n, BINS)
    t_ab = np.full(n * BINS, np.inf)
    np.minimum.at(t_ab, flat_e, rho_e)
    c_ab, t_ab = c_ab.reshape(n, BINS), t_ab.reshape(n, BINS)
    ok = np.isfinite(c_ab) & np.isfinite(t_ab) & (t_ab > 0)
    ratio = np.where(ok, c_ab / np.where(ok, t_ab, 1.0), empty)
    return np.concatenate([obj_counts, env_counts, ratio], axis=1).astype(np.float64)
