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

import math
from dataclasses import dataclass, field

import numpy as np

from placebot.motion.collision.cell import CellLayout
from placebot.motion.collision.config import CollisionConfig
from placebot.motion.errors import PlaceConfigError
from placebot.motion.limits_config import MotionLimits
from placebot.validation import check_int, check_positive

Direction = tuple[float, float, float]

_SIDE_RISE = 0.25
DEFAULT_FALLBACKS: tuple[Direction, ...] = tuple(
    tuple(float(x) for x in np.array(d) / np.linalg.norm(d))  # type: ignore[misc]
    for d in ((1.0, 0.0, _SIDE_RISE), (-1.0, 0.0, _SIDE_RISE), (0.0, 1.0, _SIDE_RISE), (0.0, -1.0, _SIDE_RISE))
)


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


@dataclass(frozen=True)
class PlaceConfig:
    """How a place motion is planned (see the module's defaults); directions are in the area's
    frame and are normalized."""

    insertion_direction: Direction = (0.0, 0.0, 1.0)
    fallback_directions: tuple[Direction, ...] = DEFAULT_FALLBACKS
    approach_m: float = 0.10
    max_approach_m: float = 0.40
    release_margins_m: tuple[float, ...] = (0.01, 0.02, 0.05)
    release_dwell_s: float = 0.5
    line_speed_scale: float = 0.5
    line_step_m: float = 0.002
    max_line_joint_step_rad: float = 0.1
    max_ik_solutions: int = 8
    max_grasps: int = 12
    limits: MotionLimits = field(default_factory=MotionLimits)
    collision: CollisionConfig = field(default_factory=CollisionConfig)
    cell: CellLayout | None = field(default_factory=CellLayout)

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "insertion_direction", unit_direction(self.insertion_direction, "PlaceConfig.insertion_direction")
        )
        try:
            fallbacks = tuple(self.fallback_directions)
        except TypeError:
            raise PlaceConfigError(
                f"PlaceConfig.fallback_directions must be a sequence of directions, got {self.fallback_directions!r}"
            ) from None
        object.__setattr__(
            self,
            "fallback_directions",
            tuple(unit_direction(d, f"PlaceConfig.fallback_directions[{i}]") for i, d in enumerate(fallbacks)),
        )
        check_positive(
            self,
            "approach_m",
            "max_approach_m",
            "release_dwell_s",
            "line_step_m",
            "max_line_joint_step_rad",
            error=PlaceConfigError,
        )
        try:
            margins = tuple(float(m) for m in self.release_margins_m)
        except (TypeError, ValueError):
            raise PlaceConfigError(
                f"PlaceConfig.release_margins_m must be numbers of metres >= 0, got {self.release_margins_m!r}"
            ) from None
        if not margins or not all(math.isfinite(m) and m >= 0 for m in margins):
            raise PlaceConfigError(
                f"PlaceConfig.release_margins_m must be one or more numbers of metres >= 0, got "
                f"{self.release_margins_m!r}"
            )
        object.__setattr__(self, "release_margins_m", margins)
        check_int(self, "max_ik_solutions", 1, PlaceConfigError)
        check_int(self, "max_grasps", 1, PlaceConfigError)
        if self.max_approach_m < self.approach_m:
            raise PlaceConfigError(
                f"PlaceConfig.max_approach_m ({self.max_approach_m}) must be at least approach_m ({self.approach_m})"
            )
        s = self.line_speed_scale
        if isinstance(s, bool) or not isinstance(s, (int, float)) or not (0.0 < s <= 1.0) or math.isnan(s):
            raise PlaceConfigError(f"PlaceConfig.line_speed_scale must be a number in (0, 1], got {s!r}")
        for name, cls in (("limits", MotionLimits), ("collision", CollisionConfig)):
            if not isinstance(getattr(self, name), cls):
                raise PlaceConfigError(
                    f"PlaceConfig.{name} must be a {cls.__name__}, got {type(getattr(self, name)).__name__}"
                )
        if self.cell is not None and not isinstance(self.cell, CellLayout):
            raise PlaceConfigError(f"PlaceConfig.cell must be a CellLayout or None, got {type(self.cell).__name__}")

    @property
    def directions(self) -> tuple[Direction, ...]:
        """The insertion direction, then the fallbacks (duplicates dropped), in order."""
        out: list[Direction] = []
        for d in (self.insertion_direction, *self.fallback_directions):
            if not any(np.allclose(d, e, atol=1e-9) for e in out):
                out.append(d)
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
        lim = self.limits
        return {
            "insertion_direction": list(self.insertion_direction),
            "fallback_directions": [list(d) for d in self.fallback_directions],
            "approach_m": self.approach_m,
            "max_approach_m": self.max_approach_m,
            "release_margins_m": list(self.release_margins_m),
            "release_dwell_s": self.release_dwell_s,
            "line_speed_scale": self.line_speed_scale,
            "line_step_m": self.line_step_m,
            "max_line_joint_step_rad": self.max_line_joint_step_rad,
            "max_ik_solutions": self.max_ik_solutions,
            "max_grasps": self.max_grasps,
            "limits": {
                "velocity_rad_s": list(lim.velocity_rad_s),
                "acceleration_rad_s2": list(lim.acceleration_rad_s2),
                "jerk_rad_s3": list(lim.jerk_rad_s3),
                "speed_scale": lim.speed_scale,
                "rate_hz": lim.rate_hz,
            },
            "collision": self.collision.to_json(),
            "cell": None if self.cell is None else self.cell.to_json(),
        }
