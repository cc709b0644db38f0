"""Settings of collision checking: clearances per kind of pair and how finely paths are checked.

Defaults and why:
- ``clearance_m`` 5 mm: the arm, the gripper and the held object keep this far from the table
  and the placing area. The arm repeats to about 1 mm with the gripper (the paper's
  measurement) and the area's pose comes from perception; 5 mm covers both and still lets the
  fingers work between the pegs of a rack (a 5 cm slot leaves about 1 cm beside a pinched rim).
- ``finger_clearance_m`` 3 mm: the fingers on the insertion line, at the release and on the
  retreat keep this far from the table and the area (5 mm elsewhere): they must work close to
  the surface an object lies on (a plate's rim pinched a few millimetres above a table); 3 mm
  still covers the arm's repeatability.
- ``self_clearance_m`` 5 mm between links that are not adjacent (see
  :mod:`placebot.motion.collision.pairs`) and between the held object and the links that move
  relative to it.
- ``contact_clearance_m`` 0.2 mm: on the insertion line (the straight descent onto the
  placement) the held object may come this close to the area and the table, no closer. A
  placement is computed 0.5 mm above contact (``CandidateConfig.contact_gap_m``), so the goal
  itself passes with 0.3 mm to spare, while an object that touches or cuts through a wire on its
  way in is rejected. The descent's check is exact (the swept volume of the translating object,
  :mod:`placebot.motion.collision.swept`), so this thin margin is not a sampling risk. A negative
  value (down to -1 mm) allows that much penetration.
- ``release_clearance_m`` 1 mm: the gripper opening around, and retreating from, the object it
  has just released: the fingers start a few millimetres from it by design.
- ``max_check_step_m`` 1 cm and ``max_check_joint_step_rad`` 1 degree: a sampled path is checked
  at configurations between which no point of the arm or the held object moves more than 1 cm
  (a conservative bound from the joint steps, see :mod:`placebot.motion.collision.path`) and no
  joint more than 1 degree. Between two checked configurations every point is within half a
  step of one of them, so with ``clearance_m`` and ``self_clearance_m`` at least half of
  ``max_check_step_m`` (5 mm by default) nothing touches between the samples either.
- ``cylinder_sides`` 16: a cylinder of the arm becomes a prism of 16 sides around it (outside
  it: conservative) where a convex polytope is needed (the swept volumes).
"""

from __future__ import annotations

import math

from pydantic import model_validator

from placebot.motion.errors import CollisionConfigError
from placebot.validation.config_model import ConfigModel, Field, Float, Int

MAX_PENETRATION_M = 0.001


class CollisionConfig(ConfigModel):
    """Clearances [m] per kind of pair and the resolution of sampled path checks (``[motion.collision]``)."""

    config_error = CollisionConfigError

    clearance_m: Float = Field(0.005, ge=0)
    finger_clearance_m: Float = Field(0.003, ge=0)
    self_clearance_m: Float = Field(0.005, ge=0)
    contact_clearance_m: Float = 0.0002  # in [-MAX_PENETRATION_M, clearance_m]: checked below
    release_clearance_m: Float = Field(0.001, ge=0)
    max_check_step_m: Float = Field(0.01, gt=0)
    max_check_joint_step_rad: Float = Field(math.radians(1.0), gt=0)
    cylinder_sides: Int = Field(16, ge=6, le=256)

    @model_validator(mode="after")
    def _contact_within_clearance(self) -> CollisionConfig:
        if not -MAX_PENETRATION_M <= self.contact_clearance_m <= self.clearance_m:
            raise ValueError(
                f"CollisionConfig.contact_clearance_m must be a number of metres in [-{MAX_PENETRATION_M}, "
                f"clearance_m = {self.clearance_m}], got {self.contact_clearance_m!r}"
            )
        return self
