"""The 120 features of candidate placements, vectorized over candidates: ``featurize``.

The candidates are sorted by rotation and taken in blocks of ``CHUNK``; per block, what
depends only on the rotation is computed once per distinct rotation
(:class:`~placebot.features.rotations.RotatedObject`) and the area is searched through its
:class:`~placebot.features.area_index.AreaIndex`, candidate by candidate in compiled loops: the
contacts (:mod:`.contacts`), caging (:mod:`.caging`) and signatures (:mod:`.signatures`)
modules say how each group stays equal to the straightforward
the test oracle ``tests/features_reference.py``. Memory is bounded by ``CHUNK`` times the object's points.
"""

from __future__ import annotations

import numpy as np

from placebot.features.area_index import AreaIndex
from placebot.features.caging import caging_features
from placebot.features.config import FeatureConfig
from placebot.features.contacts import contact_features
from placebot.features.errors import FeatureError
from placebot.features.regions import ROUNDING
from placebot.features.rotations import RotatedObject, rotation_groups
from placebot.features.signatures import signature_features
from placebot.features.tree import PointTree
from placebot.geometry.transforms import ORTHONORMAL_TOL
from placebot.shapes.base import Shape

NUM_FEATURES = 120
CHUNK = 512
"""Candidates per block: bounds the memory of the object's side of the signatures."""
OBJECT_CLUSTER = 16
"""Object points per cluster of the contact search."""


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


def _check_rigid(T: np.ndarray) -> None:
    """Raise unless every placement is a rigid transform (as ``validate_pose`` accepts)."""
    R = T[:, :3, :3]
    err = np.abs(np.matmul(np.swapaxes(R, 1, 2), R) - np.eye(3)).max(axis=(1, 2))
    bottom = np.abs(T[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=1)
    bad = np.flatnonzero((err > ORTHONORMAL_TOL) | (np.linalg.det(R) < 0.0) | (bottom > ORTHONORMAL_TOL))
    if len(bad):
        i = int(bad[0])
        raise FeatureError(
            f"placement {i} (of {len(T)}) is not a rigid transform (|R^T R - I| = {err[i]:.2e}, "
            f"det = {np.linalg.det(R[i]):.3f}, last row {T[i, 3].tolist()}); expected an orthonormal rotation "
            "with determinant +1 and last row [0, 0, 0, 1]"
        )


def _area_index(index: AreaIndex | None, area: np.ndarray, cfg: FeatureConfig) -> AreaIndex:
    if index is None:
        return AreaIndex.build(area, cfg.contact_cell_m)
    if not isinstance(index, AreaIndex):
        raise FeatureError(
            f"index must be an AreaIndex (AreaIndex.build(area_points, cell_m)), got {type(index).__name__}"
        )
    if index.points.shape != area.shape or not np.array_equal(index.points, area):
        raise FeatureError("index was built for other area points; build it from these (AreaIndex.build)")
    if index.below.cell_m != cfg.contact_cell_m:
        raise FeatureError(
            f"index was built with cells of {index.below.cell_m} m, "
            f"the config's contact_cell_m is {cfg.contact_cell_m} m"
        )
    return index


def featurize(
    object_points: np.ndarray,
    area_points: np.ndarray,
    T_area_object: np.ndarray,
    config: FeatureConfig | None = None,
    index: AreaIndex | None = None,
) -> np.ndarray:
    """Features (N,120) float32 of N placements ``T_area_object`` (N,4,4) of an object given by
    its points (M,3) [model frame, m] in an area given by its points (P,3) [area frame, m].
    ``index`` (``AreaIndex.build(area_points, config.contact_cell_m)``) may be passed to reuse
    the area's search structures across calls."""
    cfg = config or FeatureConfig()
    obj = _check("object points", object_points, (3,))
    area = _check("area points", area_points, (3,))
    T = _check("placements", np.asarray(T_area_object, dtype=np.float64).reshape(-1, 4, 4), (4, 4))
    _check_rigid(T)
    if len(obj) < cfg.contact_k:
        raise FeatureError(f"{len(obj)} object points are fewer than contact_k = {cfg.contact_k}")
    idx = _area_index(index, area, cfg)
    clusters = PointTree.build(obj, OBJECT_CLUSTER, sort_forms=False)
    out = np.empty((len(T), NUM_FEATURES), dtype=np.float32)
    order = np.argsort(rotation_groups(T), kind="stable")  # blocks of few rotations
    obj_scale = float(np.abs(obj).max()) * np.sqrt(3.0)
    for s in range(0, len(T), CHUNK):
        ids = order[s : s + CHUNK]
        Tc = T[ids]
        t = Tc[:, :3, 3]
        t_scale = float(np.abs(t).max())
        rotated = RotatedObject.build(obj, clusters, Tc, ROUNDING * (1.0 + obj_scale + t_scale))
        rot = rotated.rot
        lo, hi = rotated.lo[rot] + t, rotated.hi[rot] + t  # as the reference: the box of the placed points
        p = (lo + hi) / 2.0  # the placing point: the centre of the object's box at the placement
        out[ids, 0:3] = contact_features(
            idx.table,
            idx.top,
            clusters.starts[clusters.depth],
            rotated.points,
            rotated.cluster_lo,
            rotated.cluster_hi,
            rot,
            t,
            cfg.contact_k,
        )
        out[ids, 3:24] = caging_features(idx.tree, lo, hi, cfg.cage_scale, cfg.cage_centre_scale, cfg.empty)
        out[ids, 24:120] = signature_features(rotated, t, p, idx.signature_tree, cfg.signature_radius_factor, cfg.empty)
    return out
