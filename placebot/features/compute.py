"""The 120 features of candidate placements, vectorized over candidates."""

from __future__ import annotations

import numpy as np

from placebot.features.caging import caging_features
from placebot.features.config import FeatureConfig
from placebot.features.contacts import BelowIndex, contact_features
from placebot.features.errors import FeatureError
from placebot.features.signatures import signature_features
from placebot.shapes.base import Shape

NUM_FEATURES = 120
CHUNK = 128  # candidates per vectorized block: bounds memory at about CHUNK x area points


def point_clouds(obj: Shape, area: Shape, config: FeatureConfig, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Seeded surface samples: object points (M,3) in its model frame, area points (P,3)."""
    ss = np.random.SeedSequence(int(seed) & 0xFFFFFFFF).generate_state(2)
    return obj.sample_surface(config.object_points, int(ss[0])), area.sample_surface(config.area_points, int(ss[1]))


def _check(name: str, a: np.ndarray, shape_tail: tuple[int, ...]) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.ndim != len(shape_tail) + 1 or a.shape[1:] != shape_tail or len(a) == 0:
        raise FeatureError(f"{name} must have shape (N,{','.join(map(str, shape_tail))}) with N >= 1, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise FeatureError(f"{name} has non-finite values (NaN or inf)")
    return a


def featurize(
    object_points: np.ndarray,
    area_points: np.ndarray,
    T_area_object: np.ndarray,
    config: FeatureConfig | None = None,
    index: BelowIndex | None = None,
) -> np.ndarray:
    """Features (N,120) float32 of N placements ``T_area_object`` (N,4,4) of an object given by
    its points (M,3) [model frame, m] in an area given by its points (P,3) [area frame, m].
    ``index`` may be passed to reuse the area's search structure across calls."""
    cfg = config or FeatureConfig()
    obj = _check("object points", object_points, (3,))
    area = _check("area points", area_points, (3,))
    T = _check("placements", np.asarray(T_area_object, dtype=np.float64).reshape(-1, 4, 4), (4, 4))
    if len(obj) < cfg.contact_k:
        raise FeatureError(f"{len(obj)} object points are fewer than contact_k = {cfg.contact_k}")
    idx = index or BelowIndex.build(area, cfg.contact_cell_m)
    out = np.empty((len(T), NUM_FEATURES), dtype=np.float32)
    for s in range(0, len(T), CHUNK):
        Tc = T[s:s + CHUNK]
        world = np.matmul(obj[None], np.swapaxes(Tc[:, :3, :3], 1, 2)) + Tc[:, None, :3, 3]
        lo, hi = world.min(axis=1), world.max(axis=1)
        p = (lo + hi) / 2.0  # the placing point: the centre of the object's box at the placement
        out[s:s + CHUNK, 0:3] = contact_features(idx, world, cfg.contact_k)
        out[s:s + CHUNK, 3:24] = caging_features(lo, hi, area, cfg.cage_scale, cfg.cage_centre_scale, cfg.empty)
        out[s:s + CHUNK, 24:120] = signature_features(world, p, area, cfg.signature_radius_factor, cfg.empty)
    return out
