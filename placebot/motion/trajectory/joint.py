"""Joint-space motions: the time-optimal, jerk-limited move from one configuration to another,
and a sequence of such moves through waypoints (stopping at each)."""

from __future__ import annotations

import itertools
import logging

from numpy.typing import ArrayLike

from placebot.motion.errors import TrajectoryError
from placebot.motion.limits_config import MotionLimits, joint_name
from placebot.motion.trajectory.check import check_samples
from placebot.motion.trajectory.inputs import as_joint_vector, check_within_position_limits, position_limits
from placebot.motion.trajectory.piecewise_jerk import PiecewiseJerkTrajectory
from placebot.motion.trajectory.ruckig_solve import ruckig_rest_to_rest

log = logging.getLogger(__name__)


def joint_trajectory(
    q_start: ArrayLike,
    q_goal: ArrayLike,
    limits: MotionLimits,
    qd_start: ArrayLike = 0.0,
    qdd_start: ArrayLike = 0.0,
    *,
    q_min: ArrayLike | None = None,
    q_max: ArrayLike | None = None,
    verify: bool = True,
) -> PiecewiseJerkTrajectory:
    """The time-optimal jerk-limited motion from ``q_start`` (6,) [rad] to ``q_goal`` (6,)
    [rad], ending at rest.

    Args:
        q_start, q_goal: start and goal configurations [rad].
        limits: velocity, acceleration and jerk limits (effective, i.e. speed-scaled) and the
            controller rate; the duration is a whole number of its cycles.
        qd_start, qdd_start: the start velocity [rad/s] and acceleration [rad/s^2], (6,) or a
            single number for every joint (default: at rest); within the limits.
        q_min, q_max: joint position limits (6,) [rad]; the start, the goal and every state
            between must lie within them. None (both): not checked.
        verify: sample the result at ``limits.rate_hz`` and check every sample against the
            limits (a safety net: Ruckig's profiles satisfy them by construction).

    All joints start and stop together (time synchronization); the duration is the shortest
    any joint needs, rounded up to a whole controller cycle.
    """
    n = limits.dofs
    q0 = as_joint_vector(q_start, "q_start", n)
    q1 = as_joint_vector(q_goal, "q_goal", n)
    v0 = as_joint_vector(qd_start, "qd_start", n, allow_scalar=True)
    a0 = as_joint_vector(qdd_start, "qdd_start", n, allow_scalar=True)
    lo, hi = position_limits(q_min, q_max, n)
    check_within_position_limits(q0, "q_start", lo, hi)
    check_within_position_limits(q1, "q_goal", lo, hi)
    vel, acc, jerk = limits.velocity(), limits.acceleration(), limits.jerk()
    for name, value, lim, unit in (("qd_start", v0, vel, "rad/s"), ("qdd_start", a0, acc, "rad/s^2")):
        for i in range(n):
            if abs(value[i]) > lim[i]:
                raise TrajectoryError(
                    f"{name}[{i}] ({joint_name(i)}) = {value[i]:.6g} {unit} exceeds its limit {lim[i]:.6g} {unit}"
                )
    traj = ruckig_rest_to_rest(q0, q1, vel, acc, jerk, limits.rate_hz, v0, a0, lo, hi)
    if verify:
        check_samples(traj.sample(limits.rate_hz), limits, lo, hi)
    log.debug("joint trajectory of %.3f s from %s to %s", traj.duration_s, q0.tolist(), q1.tolist())
    return traj


def joint_waypoints_trajectory(
    waypoints: ArrayLike,
    limits: MotionLimits,
    *,
    q_min: ArrayLike | None = None,
    q_max: ArrayLike | None = None,
    verify: bool = True,
) -> PiecewiseJerkTrajectory:
    """Rest-to-rest time-optimal motions through ``waypoints`` (W, 6) [rad], W >= 2, one
    after the other: the arm stops at every waypoint (Ruckig's community version plans
    through intermediate waypoints only with a remote service, which placebot does not use).
    Arguments as :func:`joint_trajectory`."""
    try:
        W = list(waypoints)  # type: ignore[arg-type]  # any iterable; TypeError otherwise
    except TypeError:
        raise TrajectoryError(
            f"waypoints must be a sequence of configurations (W, 6) [rad], got {waypoints!r}"
        ) from None
    if len(W) < 2:
        raise TrajectoryError(f"waypoints must be at least 2 configurations, got {len(W)}")
    lo, hi = position_limits(q_min, q_max, limits.dofs)
    qs = [as_joint_vector(w, f"waypoints[{k}]", limits.dofs) for k, w in enumerate(W)]
    parts = [joint_trajectory(a, b, limits, q_min=lo, q_max=hi, verify=verify) for a, b in itertools.pairwise(qs)]
    return PiecewiseJerkTrajectory.concatenate(parts)
