"""Settings of the 120 placement features (paper: Features); see ``placebot.features`` for
the index map and every choice the paper leaves open."""

from __future__ import annotations

from dataclasses import dataclass, fields

from placebot.features.errors import FeatureError
from placebot.validation import check_int, check_positive

FEATURE_VERSION = 1
"""Bumped whenever a feature's definition changes; models record the version they were trained on."""


@dataclass(frozen=True)
class FeatureConfig:
    """Point counts and the constants of the feature definitions."""

    object_points: int = 1000
    area_points: int = 5000
    contact_k: int = 20  # the k smallest vertical distances (2 % of the object's points)
    contact_cell_m: float = 0.01  # horizontal grid of the "area below a point" search
    cage_scale: float = 1.6  # the 3x3x3 zones span the object's box scaled by this
    cage_centre_scale: float = 1.05  # ... and the centre zone is the box scaled by this
    signature_radius_factor: float = 1.5  # environment points within this x rho_max
    empty: float = -1.0  # value of a feature whose region holds no point

    def __post_init__(self) -> None:
        check_int(self, "object_points", 10, error=FeatureError)
        check_int(self, "area_points", 10, error=FeatureError)
        check_int(self, "contact_k", 1, error=FeatureError)
        check_positive(
            self, "contact_cell_m", "cage_scale", "cage_centre_scale", "signature_radius_factor", error=FeatureError
        )
        if self.contact_k > self.object_points:
            raise FeatureError(
                f"FeatureConfig.contact_k ({self.contact_k}) exceeds object_points ({self.object_points})"
            )
        if not 1.0 <= self.cage_centre_scale < self.cage_scale:
            raise FeatureError(
                f"FeatureConfig needs 1 <= cage_centre_scale ({self.cage_centre_scale}) < cage_scale ({self.cage_scale})"
            )

    def to_json(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)} | {"version": FEATURE_VERSION}
