"""Test oracle: the straightforward reference implementation of the 120 features (feature version 1).

This is the first implementation, kept unchanged as the definition the fast path in
``placebot.features.compute`` is tested against (``tests/test_features.py``) and timed against
(``bench/features.py``): every candidate's 1000 object points are transformed, and every area
point is tested against every candidate. The fast path must reproduce it: the same integer
counts, the same empty (-1) regions, every other value within float32 rounding. Not used by
library code; see ``placebot.features`` for the index map and the definitions.
"""

from __future__ import annotations

import numpy as np

from placebot.features.below import BelowIndex
from placebot.features.config import FeatureConfig

BINS = 32
COS45 = float(np.cos(np.pi / 4.0))
CHUNK = 128  # candidates per vectorized block: bounds memory at about CHUNK x area points


def region_index_reference(rel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rho [m], region a*8+b) of offsets rel (...,3) [m] from the placing point."""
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


def contact_features_reference(index: BelowIndex, obj_world: np.ndarray, k: int) -> np.ndarray:
    """(N,3): min, max and variance [m, m, m^2] of the k smallest vertical distances from the
    object points (N,M,3) [m] down to the area."""
    below = index.height_below(obj_world)
    z = obj_world[..., 2]
    c = z - np.where(np.isnan(below), index.z_min, below)
    smallest = np.partition(c, k - 1, axis=1)[:, :k]
    return np.stack([smallest.min(axis=1), smallest.max(axis=1), smallest.var(axis=1)], axis=1)


def _zone(d: np.ndarray, e: np.ndarray, centre: float) -> np.ndarray:
    """Zone index 0/1/2 of offsets d along one axis, for half-extents e (same shape)."""
    return (d > -centre * e).astype(np.int64) + (d > centre * e)


def caging_features_reference(
    lo: np.ndarray, hi: np.ndarray, area: np.ndarray, outer: float, centre: float, empty: float
) -> np.ndarray:
    """(C,21) for object boxes ``lo``/``hi`` (C,3) [m] and area points (P,3) [m]: 9 column
    heights, then for each layer i the side distances to the -x, +x, -y, +y zones [m]."""
    n = len(lo)
    c = (lo + hi) / 2.0
    e = np.maximum((hi - lo) / 2.0, 1e-9)
    d = area[None, :, :] - c[:, None, :]  # (C,P,3)
    inside = np.all(np.abs(d) <= outer * e[:, None, :], axis=2)
    ci, pi = np.nonzero(inside)
    dd = d[ci, pi]
    ee = e[ci]
    zi, zj, zk = _zone(dd[:, 2], ee[:, 2], centre), _zone(dd[:, 0], ee[:, 0], centre), _zone(dd[:, 1], ee[:, 1], centre)
    out = np.full((n, 21), empty)
    top = np.full(n * 9, -np.inf)
    np.maximum.at(top, ci * 9 + zj * 3 + zk, dd[:, 2])
    top = top.reshape(n, 9)
    out[:, 0:9] = np.where(np.isfinite(top), top, empty)
    x, y = area[pi, 0], area[pi, 1]
    sides = (
        (zj == 0, x, np.maximum, -np.inf, lambda v: lo[:, 0:1] - v),
        (zj == 2, x, np.minimum, np.inf, lambda v: v - hi[:, 0:1]),
        (zk == 0, y, np.maximum, -np.inf, lambda v: lo[:, 1:2] - v),
        (zk == 2, y, np.minimum, np.inf, lambda v: v - hi[:, 1:2]),
    )
    for s, (sel, coord, ufunc, init, dist) in enumerate(sides):
        ext = np.full(n * 3, init)
        ufunc.at(ext, ci[sel] * 3 + zi[sel], coord[sel])
        v = dist(ext.reshape(n, 3))  # (n, layer)
        for i in range(3):
            out[:, 9 + 4 * i + s] = np.where(np.isfinite(v[:, i]), v[:, i], empty)
    return out


def signature_features_reference(
    obj_world: np.ndarray, p: np.ndarray, area: np.ndarray, radius_factor: float, empty: float
) -> np.ndarray:
    """(C,96) for object points (C,M,3), placing points p (C,3) and area points (P,3) [m]:
    object counts per region, counts of area points within ``radius_factor`` x rho_max, and
    c_ab / t_ab."""
    n = len(p)
    rows = np.arange(n)[:, None]
    rho_o, reg_o = region_index_reference(obj_world - p[:, None, :])
    flat_o = (rows * BINS + reg_o).ravel()
    obj_counts = np.bincount(flat_o, minlength=n * BINS).reshape(n, BINS)
    c_ab = np.full(n * BINS, -np.inf)
    np.maximum.at(c_ab, flat_o, rho_o.ravel())
    rho_max = rho_o.max(axis=1)
    rel_e = area[None, :, :] - p[:, None, :]
    r2 = np.einsum("cpk,cpk->cp", rel_e, rel_e)
    ci, pi = np.nonzero(r2 < (radius_factor * rho_max[:, None]) ** 2)
    rho_e, reg_e = region_index_reference(rel_e[ci, pi])
    flat_e = ci * BINS + reg_e
    env_counts = np.bincount(flat_e, minlength=n * BINS).reshape(n, BINS)
    t_ab = np.full(n * BINS, np.inf)
    np.minimum.at(t_ab, flat_e, rho_e)
    c_ab, t_ab = c_ab.reshape(n, BINS), t_ab.reshape(n, BINS)
    ok = np.isfinite(c_ab) & np.isfinite(t_ab) & (t_ab > 0)
    ratio = np.where(ok, c_ab / np.where(ok, t_ab, 1.0), empty)
    return np.concatenate([obj_counts, env_counts, ratio], axis=1).astype(np.float64)


def featurize_reference(
    object_points: np.ndarray, area_points: np.ndarray, T_area_object: np.ndarray, config: FeatureConfig | None = None
) -> np.ndarray:
    """Features (N,120) float32 of placements ``T_area_object`` (N,4,4), the slow way. The
    inputs are taken as valid (``placebot.features.featurize`` checks them)."""
    cfg = config or FeatureConfig()
    obj = np.asarray(object_points, dtype=np.float64)
    area = np.asarray(area_points, dtype=np.float64)
    T = np.asarray(T_area_object, dtype=np.float64).reshape(-1, 4, 4)
    idx = BelowIndex.build(area, cfg.contact_cell_m)
    out = np.empty((len(T), 120), dtype=np.float32)
    for s in range(0, len(T), CHUNK):
        Tc = T[s : s + CHUNK]
        world = np.matmul(obj[None], np.swapaxes(Tc[:, :3, :3], 1, 2)) + Tc[:, None, :3, 3]
        lo, hi = world.min(axis=1), world.max(axis=1)
        p = (lo + hi) / 2.0  # the placing point: the centre of the object's box at the placement
        out[s : s + CHUNK, 0:3] = contact_features_reference(idx, world, cfg.contact_k)
        out[s : s + CHUNK, 3:24] = caging_features_reference(
            lo, hi, area, cfg.cage_scale, cfg.cage_centre_scale, cfg.empty
        )
        out[s : s + CHUNK, 24:120] = signature_features_reference(
            world, p, area, cfg.signature_radius_factor, cfg.empty
        )
    return out
