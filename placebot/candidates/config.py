"""Settings of candidate generation."""

from __future__ import annotations

from pydantic import model_validator

from placebot.candidates.errors import CandidateError
from placebot.validation.config_model import Bool, ConfigModel, Field, Float, Int


class CandidateConfig(ConfigModel):
    """How candidate placements are drawn.

    - ``num_locations`` distinct 3D locations: a share ``1 - surface_fraction`` uniform (a
      Latin hypercube: one location per stratum of each axis) in the placing region (the area's bounding box in x and y, and in z from the box's bottom to its
      top plus ``headroom_factor`` times the object's bounding-box diagonal, so objects can be
      put on top of the area, not only into it), and a share ``surface_fraction`` at points
      of the area's surface (uniform by area). A surface location puts the object's centre on
      the area, which is how a rod comes to pass through a disc's hole or a crook: thin
      features that uniform locations almost never hit.
    - Each location is paired with the 18 orientations of ``orientations.py``; the object's
      placing point, the centre of its bounding box in that orientation, goes to the location.
    - A placement whose object intersects the area there is removed (exact test on the
      convex parts). The others are lowered along -z until the object is ``contact_gap_m``
      above the first support below it, as a robot without force sensing lowers an object to
      a computed contact height; one with nothing below stays where it was drawn (it will
      fall, and be labelled unstable).
    - ``lower`` False keeps every collision-free placement where it was drawn, in the box, as
      the paper appears to draw them (issue 16's variant: how much the candidate population
      explains); ``supported`` is then False for all.
    """

    config_error = CandidateError

    num_locations: Int = Field(100, ge=1)
    surface_fraction: Float = Field(0.3, ge=0, le=1)
    headroom_factor: Float = Field(0.5, gt=0)
    contact_gap_m: Float = Field(0.0005, gt=0)
    min_drop_step_m: Float = Field(0.0015, gt=0)
    search_tol_m: Float = Field(0.00005, gt=0)
    max_lowering_iterations: Int = 1000
    lower: Bool = True

    @model_validator(mode="after")
    def _tolerance(self) -> CandidateConfig:
        if self.search_tol_m >= self.contact_gap_m:
            raise ValueError("CandidateConfig.search_tol_m must be smaller than contact_gap_m")
        return self

    def to_json(self) -> dict:
        out = super().to_json()
        if self.lower:  # the default is left out, so that the datasets built before it keep their digests
            del out["lower"]
        return out
