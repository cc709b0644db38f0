"""Motion limits of the Viper s850: joint velocity, acceleration and jerk ceilings, a speed
scale, and the controller rate at which trajectories are sampled.

Joint *position* limits come from the robot model (``placebot.motion.limits``); this module
holds only the limits on how fast the joints may move.

Defaults and why:
- ``velocity_rad_s``: the published maximum joint speeds, 250, 250, 250, 375, 375, 600 deg/s
  (hardware.md). They are the ceiling: a configuration may lower them, never raise them.
- ``acceleration_rad_s2`` and ``jerk_rad_s3``: not published. The defaults are conservative:
  acceleration [rad/s^2] = 2 x the joint's top speed [rad/s] (a joint reaches top speed in
  about half a second), jerk [rad/s^3] = 10 x the top speed (the acceleration ramps to its
  maximum in 0.2 s). For joint_1 that is 4.36 rad/s, 8.73 rad/s^2, 43.6 rad/s^3. They are
  configurable either way, as the arm's real figures are unknown.
- ``speed_scale`` in (0, 1] runs every motion slower than the limits allow, as a time
  scaling: the effective limits are ``speed_scale`` x velocity, ``speed_scale**2`` x
  acceleration and ``speed_scale**3`` x jerk, so the same motion at scale 0.5 follows the
  same path and takes twice as long.
- ``rate_hz`` 500: the controller cycle. Trajectory durations are whole multiples of one
  cycle, so sampling at this rate ends exactly at the goal.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

import numpy as np
from pydantic import field_validator

from placebot.motion.errors import MotionLimitsError
from placebot.motion.limits import VIPER_S850_JOINT_NAMES
from placebot.validation.config_model import ConfigModel, Field, Float

VIPER_S850_DOFS = 6
VIPER_S850_MAX_VELOCITY_DEG_S: tuple[float, ...] = (250.0, 250.0, 250.0, 375.0, 375.0, 600.0)
VIPER_S850_MAX_VELOCITY_RAD_S: tuple[float, ...] = tuple(math.radians(v) for v in VIPER_S850_MAX_VELOCITY_DEG_S)
DEFAULT_ACCELERATION_PER_S = 2.0  # default acceleration [rad/s^2] = this x top speed [rad/s]
DEFAULT_JERK_PER_S2 = 10.0  # default jerk [rad/s^3] = this x top speed [rad/s]
CEILING_RTOL = 1e-12  # a velocity equal to the ceiling up to rounding (e.g. from degrees) passes

DEFAULT_ACCELERATION_RAD_S2: tuple[float, ...] = tuple(
    DEFAULT_ACCELERATION_PER_S * v for v in VIPER_S850_MAX_VELOCITY_RAD_S
)
DEFAULT_JERK_RAD_S3: tuple[float, ...] = tuple(DEFAULT_JERK_PER_S2 * v for v in VIPER_S850_MAX_VELOCITY_RAD_S)


def joint_name(index: int) -> str:
    """The name of joint ``index`` (0-based) in the robot description: ``joint_1`` .. ``joint_6``."""
    return VIPER_S850_JOINT_NAMES[index]


PerJoint = Annotated[
    tuple[Annotated[Float, Field(gt=0)], ...], Field(min_length=VIPER_S850_DOFS, max_length=VIPER_S850_DOFS)
]
"""6 positive finite numbers, one per joint joint_1..joint_6."""


def _as_list(v: Any) -> Any:
    return v.tolist() if isinstance(v, np.ndarray) else v


class MotionLimits(ConfigModel):
    """Per-joint motion limits and the controller rate (``[motion.limits]``).

    Attributes:
        velocity_rad_s: top joint speeds [rad/s], at most the published ceiling.
        acceleration_rad_s2: top joint accelerations [rad/s^2].
        jerk_rad_s3: top joint jerks [rad/s^3].
        speed_scale: in (0, 1]; scales velocity, acceleration and jerk by ``s``, ``s**2`` and
            ``s**3`` (a slower run of the same motion).
        rate_hz: controller rate [Hz]; trajectory durations are multiples of ``1 / rate_hz``.
    """

    config_error = MotionLimitsError

    velocity_rad_s: PerJoint = VIPER_S850_MAX_VELOCITY_RAD_S
    acceleration_rad_s2: PerJoint = DEFAULT_ACCELERATION_RAD_S2
    jerk_rad_s3: PerJoint = DEFAULT_JERK_RAD_S3
    speed_scale: Float = Field(1.0, gt=0, le=1)
    rate_hz: Float = Field(500.0, gt=0)

    def __init__(self, /, *args: Any, **data: Any) -> None:
        names = list(type(self).model_fields)
        if len(args) > len(names):
            raise MotionLimitsError(f"MotionLimits takes at most {len(names)} values, got {len(args)}")
        super().__init__(**dict(zip(names, args)), **data)

    @classmethod
    def item_label(cls, name: str, index: int) -> str:
        return f" ({joint_name(index)})" if 0 <= index < VIPER_S850_DOFS else ""

    @field_validator("velocity_rad_s", "acceleration_rad_s2", "jerk_rad_s3", mode="before")
    @classmethod
    def _arrays(cls, v: Any) -> Any:
        return _as_list(v)

    @field_validator("velocity_rad_s")
    @classmethod
    def _ceiling(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        for i, (x, ceiling) in enumerate(zip(v, VIPER_S850_MAX_VELOCITY_RAD_S)):
            if x > ceiling * (1.0 + CEILING_RTOL):
                raise ValueError(
                    f"MotionLimits.velocity_rad_s[{i}] ({joint_name(i)}) = {x:.6g} rad/s exceeds the published ceiling "
                    f"of the Viper s850, {ceiling:.6g} rad/s ({VIPER_S850_MAX_VELOCITY_DEG_S[i]:g} deg/s); "
                    f"accepted: (0, {ceiling:.6g}]"
                )
        return v

    @property
    def dofs(self) -> int:
        """Number of joints."""
        return VIPER_S850_DOFS

    @property
    def period_s(self) -> float:
        """One controller cycle [s]."""
        return 1.0 / self.rate_hz

    def velocity(self) -> np.ndarray:
        """Effective velocity limits (6,) [rad/s]: ``speed_scale`` x ``velocity_rad_s``."""
        return self.speed_scale * np.asarray(self.velocity_rad_s)

    def acceleration(self) -> np.ndarray:
        """Effective acceleration limits (6,) [rad/s^2]: ``speed_scale**2`` x ``acceleration_rad_s2``."""
        return self.speed_scale**2 * np.asarray(self.acceleration_rad_s2)

    def jerk(self) -> np.ndarray:
        """Effective jerk limits (6,) [rad/s^3]: ``speed_scale**3`` x ``jerk_rad_s3``."""
        return self.speed_scale**3 * np.asarray(self.jerk_rad_s3)
