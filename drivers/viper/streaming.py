"""Turning a joint trajectory into what the controller plays, and the controller's limits into
the node's: pure functions on numpy arrays.

The daemon sends a Ruckig trajectory sampled at its own rate (500 Hz by default). The eV+
program plays one point per trajectory period (8 ms, its ``period_s`` in HELLO_ACK), each a
``MOVE`` of one period with continuous-path blending, so the node resamples the trajectory at
that period: linearly between the daemon's waypoints, or with cubic Hermite polynomials when
they carry velocities. A jerk-limited Ruckig path sampled at 125 Hz keeps its shape to far
below the arm's repeatability (the error of linear interpolation is at most a_max * T^2 / 8:
0.07 mrad at 8 ms for 8.7 rad/s^2). The last point is the last waypoint, at the first period
at or after the trajectory's duration.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from placebot.devices.trajectory import JointTrajectory
from placebot.motion.limits import JointLimits

log = logging.getLogger(__name__)


def resample(trajectory: JointTrajectory, period_s: float) -> np.ndarray:
    """Joint points (M, J) [rad] of ``trajectory`` every ``period_s`` [s] from its first
    waypoint's time; M = ceil(duration / period) + 1, the last one its last waypoint."""
    t, Q, V = trajectory.time_from_start_s, trajectory.position_rad, trajectory.velocity_rad_s
    span = float(t[-1] - t[0])
    m = max(1, math.ceil(span / period_s - 1e-9)) + 1 if span > 0 else 1
    ts = np.minimum(t[0] + np.arange(m) * period_s, t[-1])
    if len(t) == 1:
        return np.repeat(Q[:1], m, axis=0)
    i = np.clip(np.searchsorted(t, ts, side="right") - 1, 0, len(t) - 2)
    h = (t[i + 1] - t[i])[:, None]
    s = ((ts - t[i])[:, None]) / h
    if V is None:
        out = Q[i] + s * (Q[i + 1] - Q[i])
    else:
        s2, s3 = s * s, s * s * s
        out = (
            (2 * s3 - 3 * s2 + 1) * Q[i]
            + (s3 - 2 * s2 + s) * h * V[i]
            + (-2 * s3 + 3 * s2) * Q[i + 1]
            + (s3 - s2) * h * V[i + 1]
        )
    out[-1] = Q[-1]
    return out


def narrow_limits(
    urdf: JointLimits,
    lower_deg: tuple[float, ...],
    upper_deg: tuple[float, ...],
    velocity_deg_s: tuple[float, ...],
    speed_scale: float = 1.0,
) -> JointLimits:
    """The limits the node enforces: the controller's where they are narrower than the URDF's,
    the URDF's where the controller reports wider ones (a controller never widens them), the
    speeds scaled by ``speed_scale``."""
    lo_c, hi_c, v_c = (np.radians(np.asarray(x, dtype=float)) for x in (lower_deg, upper_deg, velocity_deg_s))
    lower = np.maximum(urdf.lower, lo_c)
    upper = np.minimum(urdf.upper, hi_c)
    vel = np.minimum(urdf.velocity, v_c)
    for k, name in enumerate(urdf.names):
        for what, mine, theirs in (
            ("lower", urdf.lower[k], lo_c[k]),
            ("upper", urdf.upper[k], hi_c[k]),
            ("speed", urdf.velocity[k], v_c[k]),
        ):
            narrower = theirs > mine if what == "lower" else theirs < mine
            if narrower and abs(theirs - mine) > 1e-9:
                log.info(
                    "%s %s limit narrowed by the controller: %.2f -> %.2f deg",
                    name,
                    what,
                    math.degrees(mine),
                    math.degrees(theirs),
                )
            elif abs(theirs - mine) > 1e-6:
                log.warning(
                    "%s: the controller's %s limit %.2f deg is wider than the URDF's %.2f deg; the URDF's is kept",
                    name,
                    what,
                    math.degrees(theirs),
                    math.degrees(mine),
                )
    return JointLimits(urdf.names, tuple(lower), tuple(upper), tuple(vel * speed_scale))
