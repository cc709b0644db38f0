"""Time-optimal, jerk-limited, time-synchronized rest-to-rest motions computed offline with
Ruckig, returned as a :class:`PiecewiseJerkTrajectory`.

Ruckig (community version) plans from any start state to a target state at rest; every joint
is synchronized to the slowest one, and the duration is rounded up to a whole number of
controller cycles (``DurationDiscretization.Discrete``). Its community version ignores
position limits (it reports success when a profile leaves them), so the extrema of the
positions are checked here; and it plans through intermediate waypoints only through a
remote cloud service, which placebot does not use: multi-waypoint motions are sequences of
rest-to-rest segments (:func:`placebot.motion.trajectory.joint.joint_waypoints_trajectory`).
"""

from __future__ import annotations

import numpy as np
from ruckig import DurationDiscretization, InputParameter, Result, Ruckig, RuckigError
from ruckig import Trajectory as RuckigTrajectory

from placebot.motion.errors import PositionLimitError, TrajectoryError
from placebot.motion.limits_config import joint_name
from placebot.motion.trajectory.piecewise_jerk import PiecewiseJerkTrajectory

PHASES_PER_JOINT = 10  # 2 braking phases, Ruckig's 7 phases, and a final hold at rest


def ruckig_rest_to_rest(
    q_start: np.ndarray,
    q_goal: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    jerk: np.ndarray,
    rate_hz: float,
    qd_start: np.ndarray | None = None,
    qdd_start: np.ndarray | None = None,
    q_min: np.ndarray | None = None,
    q_max: np.ndarray | None = None,
) -> PiecewiseJerkTrajectory:
    """The time-optimal motion (n,) from ``q_start`` [rad] (moving at ``qd_start`` [rad/s],
    ``qdd_start`` [rad/s^2], default at rest) to ``q_goal`` [rad] at rest, within
    ``velocity`` [rad/s], ``acceleration`` [rad/s^2] and ``jerk`` [rad/s^3] (all (n,), > 0),
    lasting a whole number of ``1 / rate_hz`` periods. With ``q_min``/``q_max`` [rad], the
    motion must stay within them (TrajectoryError otherwise). Inputs are expected checked.
    """
    n = len(q_start)
    inp = InputParameter(n)
    inp.current_position = q_start.tolist()
    inp.current_velocity = (np.zeros(n) if qd_start is None else qd_start).tolist()
    inp.current_acceleration = (np.zeros(n) if qdd_start is None else qdd_start).tolist()
    inp.target_position = q_goal.tolist()
    inp.target_velocity = [0.0] * n
    inp.target_acceleration = [0.0] * n
    inp.max_velocity = velocity.tolist()
    inp.max_acceleration = acceleration.tolist()
    inp.max_jerk = jerk.tolist()
    inp.duration_discretization = DurationDiscretization.Discrete
    traj = RuckigTrajectory(n)
    try:
        result = Ruckig(n, 1.0 / rate_hz).calculate(inp, traj)
    except RuckigError as exc:
        raise TrajectoryError(
            f"Ruckig rejected the motion from {q_start.tolist()} to {q_goal.tolist()}: {exc}"
        ) from exc
    except ValueError as exc:  # a result code the Python binding has no name for, e.g. -101 (duration too long)
        raise TrajectoryError(
            f"Ruckig found no motion from {q_start.tolist()} to {q_goal.tolist()} within the limits: {exc}"
        ) from exc
    if result != Result.Working:
        raise TrajectoryError(
            f"Ruckig found no motion from {q_start.tolist()} to {q_goal.tolist()} within the limits: {result.name}"
        )
    if q_min is not None and q_max is not None:
        for i, ext in enumerate(traj.position_extrema):
            if ext.min < q_min[i] or ext.max > q_max[i]:
                raise PositionLimitError(
                    f"the motion of {joint_name(i)} spans [{ext.min:.6g}, {ext.max:.6g}] rad (it overshoots from its "
                    f"start velocity), outside its position limits [{q_min[i]:.6g}, {q_max[i]:.6g}] rad"
                )
    return phases_from_ruckig(traj, q_goal)


def phases_from_ruckig(traj: RuckigTrajectory, q_goal: np.ndarray) -> PiecewiseJerkTrajectory:
    """The constant-jerk phases of a single-section Ruckig trajectory to ``q_goal`` at rest.

    Per joint: Ruckig's two braking phases (zero-length when it does not brake), its seven
    phases, and a hold at the final state (for a joint that arrives before the others)."""
    durations, q0, qd0, qdd0, qddd = [], [], [], [], []
    for i, prof in enumerate(traj.profiles[0]):
        if prof.accel.duration > 0.0:
            raise TrajectoryError(
                f"Ruckig planned a final acceleration phase for {joint_name(i)}; a goal at rest needs none"
            )
        p, v, a, j = prof.p, prof.v, prof.a, prof.j  # 8 states (7 phase starts and the end), 7 jerks
        brake = prof.brake
        if brake.duration > 0.0:
            bt, bp, bv, ba, bj = brake.t, brake.p, brake.v, brake.a, brake.j
        else:
            bt, bp, bv, ba, bj = [0.0, 0.0], [p[0]] * 2, [v[0]] * 2, [a[0]] * 2, [0.0, 0.0]
        durations.append(list(bt) + list(prof.t))
        q0.append(list(bp) + list(p))
        qd0.append(list(bv) + list(v))
        qdd0.append(list(ba) + list(a))
        qddd.append(list(bj) + list(j) + [0.0])
    starts = np.zeros((len(durations), PHASES_PER_JOINT))
    np.cumsum(np.asarray(durations), axis=1, out=starts[:, 1:])
    return PiecewiseJerkTrajectory(
        starts, np.asarray(q0), np.asarray(qd0), np.asarray(qdd0), np.asarray(qddd), duration=traj.duration, goal=q_goal
    )
