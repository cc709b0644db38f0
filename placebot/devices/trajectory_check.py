"""What the arm node accepts as a trajectory (docs/protocol.md, "Trajectories"): its joints,
in the node's order; every waypoint within the joint position limits; every waypoint
velocity, and the velocity implied between consecutive waypoints, within the speed limits;
the first waypoint at the current joints (within 1 mrad). A pure check on numpy arrays."""

from __future__ import annotations

import math

import numpy as np

from placebot.devices.errors import CommandError
from placebot.devices.trajectory import JointTrajectory
from placebot.motion.limits import LIMIT_TOLERANCE_RAD, JointLimits

START_TOLERANCE_RAD = 1e-3
"""The first waypoint must be this close [rad], every joint, to the current joints."""
SPEED_TOLERANCE = 0.02
"""A speed up to this fraction above a joint's limit still passes (sampling and rounding)."""


def check_trajectory(
    trajectory: JointTrajectory,
    limits: JointLimits,
    q_current_rad: np.ndarray,
    start_tolerance_rad: float = START_TOLERANCE_RAD,
) -> None:
    """Raise :class:`CommandError` (``bad_trajectory`` or ``out_of_limits``) naming the first
    thing wrong with ``trajectory`` for an arm with ``limits`` at ``q_current_rad`` (J,) [rad]."""
    if trajectory.joint_names != limits.names:
        raise CommandError(
            "bad_trajectory",
            f"the trajectory's joints are {list(trajectory.joint_names)}; this arm's "
            f"are {list(limits.names)}, in this order",
        )
    Q = trajectory.position_rad
    inside = limits.contains(Q)
    if not inside.all():
        k = int(np.flatnonzero(~inside)[0])
        tol = LIMIT_TOLERANCE_RAD
        j = int(np.flatnonzero((Q[k] < limits.lower - tol) | (Q[k] > limits.upper + tol))[0])
        lo, hi = math.degrees(limits.lower[j]), math.degrees(limits.upper[j])
        raise CommandError(
            "out_of_limits",
            f"waypoint {k}: joint {limits.names[j]!r} = {math.degrees(Q[k, j]):.2f} "
            f"deg is outside its limits [{lo:.2f}, {hi:.2f}] deg",
        )
    vmax = limits.velocity * (1.0 + SPEED_TOLERANCE)
    V = trajectory.velocity_rad_s
    if V is not None:
        over = np.abs(V) > vmax
        if over.any():
            k, j = (int(x) for x in np.argwhere(over)[0])
            raise CommandError(
                "out_of_limits",
                f"waypoint {k}: joint {limits.names[j]!r} velocity "
                f"{math.degrees(V[k, j]):.1f} deg/s exceeds its limit "
                f"{math.degrees(limits.velocity[j]):.1f} deg/s",
            )
    if len(Q) > 1:
        implied = np.abs(np.diff(Q, axis=0)) / np.diff(trajectory.time_from_start_s)[:, None]
        over = implied > vmax
        if over.any():
            k, j = (int(x) for x in np.argwhere(over)[0])
            raise CommandError(
                "out_of_limits",
                f"waypoints {k} to {k + 1}: joint {limits.names[j]!r} would move at "
                f"{math.degrees(implied[k, j]):.1f} deg/s, above its limit "
                f"{math.degrees(limits.velocity[j]):.1f} deg/s",
            )
    off = np.abs(Q[0] - np.asarray(q_current_rad, dtype=float))
    if off.max() > start_tolerance_rad:
        j = int(np.argmax(off))
        raise CommandError(
            "bad_trajectory",
            f"the first waypoint is {off[j]:.4f} rad from the current joints on "
            f"{limits.names[j]!r}; it must be within {start_tolerance_rad} rad of "
            "them (start at the latest joint state)",
        )
