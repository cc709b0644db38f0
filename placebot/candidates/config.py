"""Settings of candidate generation."""

from __future__ import annotations

from dataclasses import dataclass, fields

from placebot.candidates.errors import CandidateError
from placebot.validation import check_int, check_positive


@dataclass(frozen=True)
class CandidateConfig:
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

    num_locations: int = 100
    surface_fraction: float = 0.3
    headroom_factor: float = 0.5
    contact_gap_m: float = 0.0005
    min_drop_step_m: float = 0.0015
    search_tol_m: float = 0.00005
    max_lowering_iterations: int = 1000
    lower: bool = True

    def __post_init__(self) -> None:
        check_int(self, "num_locations", 1, CandidateError)
        check_positive(
            self, "headroom_factor", "contact_gap_m", "min_drop_step_m", "search_tol_m", error=CandidateError
        )
        if not (isinstance(self.surface_fraction, (int, float)) and 0.0 <= self.surface_fraction <= 1.0):
            raise CandidateError(f"CandidateConfig.surface_fraction must be in [0, 1], got {self.surface_fraction!r}")
        if self.search_tol_m >= self.contact_gap_m:
            raise CandidateError("CandidateConfig.search_tol_m must be smaller than contact_gap_m")
        if not isinstance(self.lower, bool):
            raise CandidateError(f"CandidateConfig.lower must be true or false, got {self.lower!r}")

    def to_json(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        if self.lower:  # the default is left out, so that the datasets built before it keep their digests
            del out["lower"]
        return out
