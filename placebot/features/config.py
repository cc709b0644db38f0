"""Settings of the 120 placement features (paper: Features); see ``placebot.features`` for
the index map and every choice the paper leaves open."""

from __future__ import annotations

from pydantic import model_validator

from placebot.features.errors import FeatureError
from placebot.validation.config_model import ConfigModel, Field, Float, Int

FEATURE_VERSION = 1
"""Bumped whenever a feature's definition changes; models record the version they were trained on."""


class FeatureConfig(ConfigModel):
    """Point counts and the constants of the feature definitions."""

    config_error = FeatureError

    object_points: Int = Field(1000, ge=10)
    area_points: Int = Field(5000, ge=10)
    contact_k: Int = Field(20, ge=1)  # the k smallest vertical distances (2 % of the object's points)
    contact_cell_m: Float = Field(0.01, gt=0)  # horizontal grid of the "area below a point" search
    cage_scale: Float = Field(1.6, gt=0)  # the 3x3x3 zones span the object's box scaled by this
    cage_centre_scale: Float = Field(1.05, gt=0)  # ... and the centre zone is the box scaled by this
    signature_radius_factor: Float = Field(1.5, gt=0)  # environment points within this x rho_max
    empty: Float = -1.0  # value of a feature whose region holds no point

    @model_validator(mode="after")
    def _consistent(self) -> FeatureConfig:
        if self.contact_k > self.object_points:
            raise ValueError(f"FeatureConfig.contact_k ({self.contact_k}) exceeds object_points ({self.object_points})")
        if not 1.0 <= self.cage_centre_scale < self.cage_scale:
            raise ValueError(
                f"FeatureConfig needs 1 <= cage_centre_scale ({self.cage_centre_scale}) < cage_scale ({self.cage_scale})"
            )
        return self

    def to_json(self) -> dict:
        return self.model_dump(mode="json") | {"version": FEATURE_VERSION}
