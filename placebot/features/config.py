"""Settings of the 120 placement features (paper: Features); see ``placebot.features`` for
the index map and every choice the paper leaves open."""

from __future__ import annotations

from dataclasses import dataclass, fields

from placebot.features.errors import FeatureError
from placebot.validation import check_int, check_positive

FEATURE_VERSION = 2
"""Bumped whenever a feature's definition changes; models record the version they were trained on.
2: surfaces sampled at a fixed density per cm^2 (was a fixed count per shape)."""


@dataclass(frozen=True)
class FeatureConfig:
    """Point densities and the constants of the feature definitions.

    Surfaces are sampled at a fixed density, ``object_points_per_cm2`` and
    ``area_points_per_cm2`` [points/cm^2], as a camera sees them, so that a count feature means
    the same on a small hook and a large table (a fixed count per shape made the density run
    from 0.63 points/cm^2 on the table to 29 on the hook). ``object_points`` and
    ``area_points``, when set, override the density with a fixed count (tests, benchmarks).
    """

    object_points_per_cm2: float = 3.0
    area_points_per_cm2: float = 3.0
    object_points: int | None = None
    area_points: int | None = None
    contact_k: int = 20  # the k smallest vertical distances
    contact_cell_m: float = 0.01  # horizontal grid of the "area below a point" search
    cage_scale: float = 1.6  # the 3x3x3 zones span the object's box scaled by this
    cage_centre_scale: float = 1.05  # ... and the centre zone is the box scaled by this
    signature_radius_factor: float = 1.5  # environment points within this x rho_max
    empty: float = -1.0  # value of a feature whose region holds no point

    def __post_init__(self) -> None:
        for name in ("object_points", "area_points"):
            if getattr(self, name) is not None:
                check_int(self, name, 10, error=FeatureError)
        check_int(self, "contact_k", 1, error=FeatureError)
        check_positive(
            self,
            "object_points_per_cm2",
            "area_points_per_cm2",
            "contact_cell_m",
            "cage_scale",
            "cage_centre_scale",
            "signature_radius_factor",
            error=FeatureError,
        )
        if self.object_points is not None and self.contact_k > self.object_points:
            raise FeatureError(
                f"FeatureConfig.contact_k ({self.contact_k}) exceeds object_points ({self.object_points})"
            )
        if not 1.0 <= self.cage_centre_scale < self.cage_scale:
            raise FeatureError(
                f"FeatureConfig needs 1 <= cage_centre_scale ({self.cage_centre_scale}) < cage_scale ({self.cage_scale})"
            )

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
        return {f.name: getattr(self, f.name) for f in fields(self)} | {"version": FEATURE_VERSION}
