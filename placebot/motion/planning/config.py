"""Settings of the place motion.

Defaults and why:
- ``insertion_direction`` (0, 0, 1) in the area's frame: the object is withdrawn straight up
  from its placement, so it goes in from above (a plate into a rack's slot, a spoon into a pen
  holder, a bowl onto a grid). The direction is the way *out*: the pre-place pose is the
  placement moved along it, and the descent runs back against it.
- ``fallback_directions``: tried in order when the first is not collision-free (or not
  reachable): out of the area's four open sides (its ±x and ±y faces), rising 1 in 4 as they
  go: a glass slides onto the rails of a stemware holder from one end, its foot lowered onto
  them as it arrives, and a plate can slide into a slot from beside the rack.
- ``approach_m`` 0.10: the least distance from the pre-place pose to the placement. Along a
  direction it is lengthened until the object's bounding box clears the area's bounding box
  by ``CollisionConfig.clearance_m`` (a plate standing in a rack's slot has to rise above the
  pegs), up to ``max_approach_m`` 0.40.
- ``release_margins_m`` (0.01, 0.02, 0.05): to let go, the gripper opens this much wider than
  the grasp (up to its 5 cm), the first that leaves the fingers clear of the released object
  and the area for the release and the retreat: 1 cm is enough for a plate's rim between a
  rack's pegs (and more would hit them); the fingers around a bowl's slanted wall need more.
  ``release_dwell_s`` 0.5 s is the time the opening takes (the plan waits).
- ``line_speed_scale`` 0.5: the descent and the retreat run at half the arm's speed (a quarter
  of its acceleration, an eighth of its jerk), as one slows down close to the area.
- ``line_step_m`` 2 mm: inverse kinematics every 2 mm of the straight lines;
  ``max_line_joint_step_rad`` 0.1 rad: a joint moving more between two of them is a
  singularity or a configuration flip on the line, and the line is rejected.
- ``max_ik_solutions`` 8: per direction, at most this many pre-place IK solutions (nearest to
  the current joints first) are tried.
- ``max_grasps`` 12: when the planner may choose the grasp (:mod:`placebot.motion.planning.grasp_choice`),
  at most this many of the object's grasps that put the tool within reach of the placement
  are planned in full (in the order that module gives).
"""

from __future__ import annotations

from typing import Annotated, Any

import numpy as np
from pydantic import field_validator, model_validator

from placebot.motion.collision.cell import CellLayout
from placebot.motion.collision.config import CollisionConfig
from placebot.motion.errors import PlaceConfigError
from placebot.motion.limits_config import MotionLimits
from placebot.validation.config_model import ConfigModel, Field, Float, Int

Direction = tuple[float, float, float]

_SIDE_RISE = 0.25
DEFAULT_FALLBACKS: tuple[Direction, ...] = tuple(
    tuple(float(x) for x in np.array(d) / np.linalg.norm(d))  # type: ignore[misc]
    for d in ((1.0, 0.0, _SIDE_RISE), (-1.0, 0.0, _SIDE_RISE), (0.0, 1.0, _SIDE_RISE), (0.0, -1.0, _SIDE_RISE))
)
Vector3 = Annotated[tuple[Float, ...], Field(min_length=3, max_length=3)]


def unit_direction(value: object, name: str) -> Direction:
    """``value`` as a unit 3-vector; :class:`PlaceConfigError` unless it is 3 finite numbers,
    not all zero."""
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise PlaceConfigError(f"{name} must be 3 numbers (a direction in the area's frame), got {value!r}") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise PlaceConfigError(f"{name} must be 3 finite numbers (a direction in the area's frame), got {value!r}")
    n = float(np.linalg.norm(v))
    if n < 1e-9:
        raise PlaceConfigError(f"{name} must not be the zero vector")
    return tuple(float(x) for x in v / n)  # type: ignore[return-value]


def _unit(v: tuple[float, ...], name: str) -> Direction:
    try:
        return unit_direction(v, name)
    except PlaceConfigError as exc:
        raise ValueError(str(exc)) from None


class PlaceConfig(ConfigModel):
    """How a place motion is planned (the ``[motion]`` section; see the module's defaults);
    directions are in the area's frame and are normalized. ``cell`` is the ``[cell]`` section
    (the daemon passes it in; None: no table)."""

    config_error = PlaceConfigError

    insertion_direction: Vector3 = (0.0, 0.0, 1.0)
    fallback_directions: tuple[Vector3, ...] = DEFAULT_FALLBACKS
    approach_m: Float = Field(0.10, gt=0)
    max_approach_m: Float = Field(0.40, gt=0)
    release_margins_m: tuple[Annotated[Float, Field(ge=0)], ...] = Field((0.01, 0.02, 0.05), min_length=1)
    release_dwell_s: Float = Field(0.5, gt=0)
    line_speed_scale: Float = Field(0.5, gt=0, le=1)
    line_step_m: Float = Field(0.002, gt=0)
    max_line_joint_step_rad: Float = Field(0.1, gt=0)
    max_ik_solutions: Int = Field(8, ge=1)
    max_grasps: Int = Field(12, ge=1)
    limits: MotionLimits = Field(default_factory=MotionLimits)
    collision: CollisionConfig = Field(default_factory=CollisionConfig)
    cell: CellLayout | None = Field(default_factory=CellLayout, exclude=True)

    @field_validator("insertion_direction")
    @classmethod
    def _insertion_unit(cls, v: tuple[float, ...]) -> Direction:
        return _unit(v, "PlaceConfig.insertion_direction")

    @field_validator("fallback_directions")
    @classmethod
    def _fallbacks_unit(cls, v: tuple[tuple[float, ...], ...]) -> tuple[Direction, ...]:
        return tuple(_unit(d, f"PlaceConfig.fallback_directions[{i}]") for i, d in enumerate(v))

    @field_validator("limits", "collision", "cell", mode="before")
    @classmethod
    def _section(cls, v: Any, info: Any) -> Any:
        want = {"limits": MotionLimits, "collision": CollisionConfig, "cell": CellLayout}[info.field_name]
        if isinstance(v, want) or (v is None and info.field_name == "cell"):
            return v
        raise ValueError(f"PlaceConfig.{info.field_name} must be a {want.__name__}, got {type(v).__name__}")

    @model_validator(mode="after")
    def _approach(self) -> PlaceConfig:
        if self.max_approach_m < self.approach_m:
            raise ValueError(
                f"PlaceConfig.max_approach_m ({self.max_approach_m}) must be at least approach_m ({self.approach_m})"
            )
        return self

    @property
    def directions(self) -> tuple[Direction, ...]:
        """The insertion direction, then the fallbacks (duplicates dropped), in order."""
        out: list[Direction] = []
        for d in (self.insertion_direction, *self.fallback_directions):
            if not any(np.allclose(d, e, atol=1e-9) for e in out):
                out.append((float(d[0]), float(d[1]), float(d[2])))
        return tuple(out)

    def release_widths_m(self, grasp_width_m: float, max_opening_m: float) -> tuple[float, ...]:
        """The openings [m] to try for the release, in order: the grasp's width plus each margin,
        at most ``max_opening_m``, without repeats."""
        out: list[float] = []
        for m in self.release_margins_m:
            w = min(grasp_width_m + m, max_opening_m)
            if not any(abs(w - x) < 1e-9 for x in out):
                out.append(w)
        return tuple(out)

    def line_limits(self) -> MotionLimits:
        """The motion limits of the descent and the retreat: ``limits`` slowed by ``line_speed_scale``."""
        lim = self.limits
        return MotionLimits(
            lim.velocity_rad_s,
            lim.acceleration_rad_s2,
            lim.jerk_rad_s3,
            speed_scale=lim.speed_scale * self.line_speed_scale,
            rate_hz=lim.rate_hz,
        )

    def to_json(self) -> dict:
        out = self.model_dump(mode="json")
        out["cell"] = None if self.cell is None else self.cell.to_json()
        return out
