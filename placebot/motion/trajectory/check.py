"""The last line of defence: sampled states checked against the position and motion limits."""

from __future__ import annotations

import numpy as np

from placebot.motion.errors import TrajectoryError
from placebot.motion.limits_config import MotionLimits, joint_name
from placebot.motion.trajectory.base import TrajectorySamples

LIMIT_RTOL = 1e-9  # relative slack on velocity, acceleration and jerk (floating-point rounding)
LIMIT_ATOL = 1e-12  # absolute slack [rad, rad/s, rad/s^2, rad/s^3]


def check_samples(
    samples: TrajectorySamples,
    limits: MotionLimits,
    q_min: np.ndarray | None = None,
    q_max: np.ndarray | None = None,
    *,
    rtol: float = LIMIT_RTOL,
    atol: float = LIMIT_ATOL,
) -> None:
    """Raise :class:`TrajectoryError` at the first sample whose position leaves ``[q_min,
    q_max]`` [rad] (when given) or whose velocity, acceleration or jerk exceeds the effective
    ``limits`` (times ``1 + rtol``, plus ``atol``); the message names the quantity, the joint,
    the time [s], the value and the limit."""
    t = samples.t
    if q_min is not None and q_max is not None:
        for bad in (samples.q < q_min - atol, samples.q > q_max + atol):
            if bad.any():
                k, i = np.argwhere(bad)[0]
                raise TrajectoryError(
                    f"position of {joint_name(i)} at t = {t[k]:.4f} s is {samples.q[k, i]:.6g} rad, outside its "
                    f"limits [{q_min[i]:.6g}, {q_max[i]:.6g}] rad"
                )
    for what, unit, values, lim in (
        ("velocity", "rad/s", samples.qd, limits.velocity()),
        ("acceleration", "rad/s^2", samples.qdd, limits.acceleration()),
        ("jerk", "rad/s^3", samples.qddd, limits.jerk()),
    ):
        bad = np.abs(values) > lim * (1.0 + rtol) + atol
        if bad.any():
            k, i = np.argwhere(bad)[0]
            raise TrajectoryError(
                f"{what} of {joint_name(i)} at t = {t[k]:.4f} s is {values[k, i]:.6g} {unit}, beyond its limit "
                f"{lim[i]:.6g} {unit}"
            )
