"""The database's parameterized models as point clouds for registration: each family at its
default parameters, and variants of the parameter that sizes it (size, slot pitch, height),
sampled once and kept."""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property, lru_cache

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from placebot.shapes.base import Kind
from placebot.shapes.errors import ShapeError
from placebot.shapes.registry import AREA_NAMES, OBJECT_NAMES, get_family

FIT_PARAMS: dict[str, str] = {
    "plate": "radius_m",
    "mug": "height_m",
    "martini": "rim_radius_m",
    "bowl": "rim_radius_m",
    "candy-cane": "shaft_length_m",
    "disc": "outer_radius_m",
    "spoon": "handle_length_m",
    "tuning-fork": "tine_length_m",
    "rack-1": "slot_pitch_m",
    "rack-2": "slot_pitch_m",
    "rack-3": "slot_pitch_m",
    "flat": "length_m",
    "pen-holder": "height_m",
    "hook": "rod_length_m",
    "stemware-holder": "rail_top_z_m",
}
"""The parameter fitted per family."""
FIT_FACTORS: tuple[float, ...] = (0.85, 0.92, 1.08, 1.15)
"""Factors of the default value tried when fitting it."""


@dataclass(frozen=True, eq=False)
class ModelCloud:
    """One model: ``family`` at ``params``; ``points`` and ``normals`` (N,3) in its model
    frame [m]; ``bottom_z_m`` its lowest z (where it stands on a surface)."""

    family: str
    params: dict[str, float]
    points: np.ndarray
    normals: np.ndarray

    @property
    def bottom_z_m(self) -> float:
        return float(self.points[:, 2].min())

    @cached_property
    def tree(self) -> cKDTree:
        return cKDTree(self.points)

    @cached_property
    def coarse(self) -> ModelCloud:
        """Every fourth point: for the coarse registration."""
        return ModelCloud(self.family, self.params, self.points[::4], self.normals[::4])

    @property
    def centre_m(self) -> np.ndarray:
        """The centre of its bounding box (3,) [m]."""
        return 0.5 * (self.points.min(axis=0) + self.points.max(axis=0))


def _sample(family: str, params_items: tuple[tuple[str, float], ...], count: int, seed: int) -> ModelCloud | None:
    fam = get_family(family)
    base = fam.default_params()
    try:
        p = replace(base, **dict(params_items)) if params_items else base
        shape = fam.build(p)
    except (ShapeError, ValueError, TypeError):
        return None
    mesh = shape.surface
    pts, face = trimesh.sample.sample_surface(mesh, count, seed=seed)
    normals = np.asarray(mesh.face_normals[face], dtype=float)
    fitted = {k: float(getattr(p, k)) for k in (FIT_PARAMS.get(family),) if k}
    return ModelCloud(family, fitted, np.asarray(pts, dtype=float), normals)


@lru_cache(maxsize=256)
def model_cloud(family: str, params_items: tuple[tuple[str, float], ...], count: int, seed: int) -> ModelCloud | None:
    """The sampled model of ``family`` with ``params_items`` changed (None: not buildable)."""
    return _sample(family, params_items, count, seed)


def default_model(family: str, count: int, seed: int) -> ModelCloud:
    m = model_cloud(family, (), count, seed)
    assert m is not None
    return m


def variants(family: str, count: int, seed: int) -> list[ModelCloud]:
    """The family at its fitted parameter scaled by :data:`FIT_FACTORS` (the buildable ones)."""
    name = FIT_PARAMS.get(family)
    if name is None:
        return []
    v0 = float(getattr(get_family(family).default_params(), name))
    out = []
    for f in FIT_FACTORS:
        m = model_cloud(family, ((name, round(v0 * f, 6)),), count, seed)
        if m is not None:
            out.append(m)
    return out


def family_names(kind: Kind) -> tuple[str, ...]:
    return OBJECT_NAMES if kind == "object" else AREA_NAMES
