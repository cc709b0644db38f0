"""Settings of the 120 placement features (paper: Features); see ``placebot.features`` for
the index map and every choice the paper leaves open."""

from __future__ import annotations

from pydantic import model_validator

from placebot.features.errors import FeatureError
from placebot.validation.config_model import ConfigModel, Field, Float, Int

FEATURE_VERSION = 2
"""Bumped whenever a feature's definition changes; models record the version they were trained on.
2: surfaces sampled at a fixed density per cm^2 (was a fixed count per shape)."""


class FeatureConfig(ConfigModel):
    """Point densities and the constants of the feature definitions.

    Surfaces are sampled at a fixed density, ``object_points_per_cm2`` and
    ``area_points_per_cm2`` [points/cm^2], as a camera sees them, so that a count feature means
    the same on a small hook and a large table (a fixed count per shape made the density run
    from 0.63 points/cm^2 on the table to 29 on the hook). ``object_points`` and
    ``area_points``, when set, override the density with a fixed count (tests, benchmarks).
    """

    config_error = FeatureError

    object_points_per_cm2: Float = Field(3.0, gt=0)
    area_points_per_cm2: Float = Field(3.0, gt=0)
    object_points: Int | None = Field(None, ge=10)
    area_points: Int | None = Field(None, ge=10)
    contact_k: Int = Field(20, ge=1)  # the k smallest vertical distances
    contact_cell_m: Float = Field(0.01, gt=0)  # horizontal grid of the "area below a point" search
    cage_scale: Float = Field(1.6, gt=0)  # the 3x3x3 zones span the object's box scaled by this
    cage_centre_scale: Float = Field(1.05, gt=0)  # ... and the centre zone is the box scaled by this
    signature_radius_factor: Float = Field(1.5, gt=0)  # environment points within this x rho_max
    empty: Float = -1.0  # value of a feature whose region holds no point

    @model_validator(mode="after")
    def _consistent(self) -> FeatureConfig:
        if self.object_points is not None and self.contact_k > self.object_points:
            raise ValueError(f"FeatureConfig.contact_k ({self.contact_k}) exceeds object_points ({self.object_points})")
        if not 1.0 <= self.cage_centre_scale < self.cage_scale:
            raise ValueError(
                f"FeatureConfig needs 1 <= cage_centre_scale ({self.cage_centre_scale}) < cage_scale ({self.cage_scale})"
            )
        return self

    def point_count(self, surface_area_m2: float, kind: str) -> int:
        """Points to sample on a surface of ``surface_area_m2`` [m^2], ``kind`` "object" or
        "area": the fixed count when set, else the density times the area (at least
        ``contact_k`` points on an object, at least 10 on an area)."""
        if kind not in ("object", "area"):
            raise FeatureError(f"point_count kind must be 'object' or 'area', got {kind!r}")
        fixed = self.object_points if kind == "object" else self.area_points
        if fixed is not None:
            return int(fixed)
        density = self.object_points_per_cm2 if kind == "object" else self.area_points_per_cm2
        floor = max(self.contact_k, 10) if kind == "object" else 10
        return max(floor, int(round(density * float(surface_area_m2) * 1e4)))

    def to_json(self) -> dict:
        return self.model_dump(mode="json") | {"version": FEATURE_VERSION}
