"""Following one joint trajectory in time, and stopping along its path: pure numpy, no physics.

The arm node receives waypoints (``placebot.devices.trajectory.JointTrajectory``): positions
at times, optionally with velocities. Between waypoints the follower interpolates linearly,
or with cubic Hermite polynomials when the velocities are given; before the first
waypoint's time it holds the first waypoint, after the last the last.

A stop does not freeze the joints (an industrial controller cannot, and leaving the planned
path could hit what it avoids): it slows the trajectory's own clock from full speed to zero,
so the arm decelerates *along the planned path*. The ramp lasts ``T_stop = max_i |qd_i| /
a_i`` for the joint velocities ``qd`` at the stop and the deceleration limits ``a`` (at least
one step), so the deceleration this adds to each joint stays within its limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from placebot.devices.trajectory import JointTrajectory


def interpolate(trajectory: JointTrajectory, tau_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Position (J,) [rad] and velocity (J,) [rad/s] of ``trajectory`` at its time ``tau_s``
    [s]: linear between waypoints, cubic Hermite with the waypoints' velocities when given;
    the first waypoint (at rest) before its time and the last (at rest) from the end on."""
    t, Q, V = trajectory.time_from_start_s, trajectory.position_rad, trajectory.velocity_rad_s
    if tau_s <= t[0] or len(t) == 1:
        return Q[0].copy() if tau_s <= t[0] else Q[-1].copy(), np.zeros(Q.shape[1])
    if tau_s >= t[-1]:
        return Q[-1].copy(), np.zeros(Q.shape[1])
    i = int(np.searchsorted(t, tau_s, side="right")) - 1
    h = t[i + 1] - t[i]
    s = (tau_s - t[i]) / h
    if V is None:
        dq = Q[i + 1] - Q[i]
        return Q[i] + s * dq, dq / h
    s2, s3 = s * s, s * s * s
    q = (
        (2 * s3 - 3 * s2 + 1) * Q[i]
        + (s3 - 2 * s2 + s) * h * V[i]
        + (-2 * s3 + 3 * s2) * Q[i + 1]
        + (s3 - s2) * h * V[i + 1]
    )
    qd = (
        (6 * s2 - 6 * s) * Q[i]
        + (3 * s2 - 4 * s + 1) * h * V[i]
        + (-6 * s2 + 6 * s) * Q[i + 1]
        + (3 * s2 - 2 * s) * h * V[i + 1]
    ) / h
    return q, qd


@dataclass(frozen=True)
class StepTarget:
    """What the joint controller is asked for over one physics step: be at ``q_start_rad``
    (J,) [rad] now and move at ``velocity_rad_s`` (J,) [rad/s], to reach ``q_end_rad`` (J,)
    [rad] at the step's end."""

    q_start_rad: np.ndarray
    velocity_rad_s: np.ndarray
    q_end_rad: np.ndarray


class TrajectoryFollower:
    """The running trajectory ``trajectory_id``: its clock ``tau_s`` [s], which runs at
    ``rate`` (1 normally, ramping down to 0 after :meth:`stop`).

    ``deceleration_rad_s2`` (J,) [rad/s^2]: the deceleration limits a stop respects.
    """

    def __init__(self, trajectory_id: str, trajectory: JointTrajectory, deceleration_rad_s2: np.ndarray) -> None:
        self.trajectory_id = trajectory_id
        self.trajectory = trajectory
        self.tau_s = 0.0
        self.rate = 1.0
        self._ramp_per_s = 0.0  # how fast the rate falls [1/s] once stopping
        self._decel = np.asarray(deceleration_rad_s2, dtype=float)
        self.stop_reason = ""

    @property
    def duration_s(self) -> float:
        return self.trajectory.duration_s

    @property
    def progress(self) -> float:
        """The fraction of the duration done, in [0, 1]."""
        d = self.duration_s
        return 1.0 if d <= 0 else float(min(1.0, max(0.0, self.tau_s / d)))

    @property
    def stopping(self) -> bool:
        return self._ramp_per_s > 0.0

    @property
    def finished(self) -> bool:
        """The clock reached the last waypoint."""
        return self.tau_s >= self.duration_s

    @property
    def halted(self) -> bool:
        """A stop brought the clock to rest."""
        return self.stopping and self.rate <= 0.0

    @property
    def q_end(self) -> np.ndarray:
        return self.trajectory.position_rad[-1]

    def stop(self, velocity_rad_s: np.ndarray, time_step_s: float, reason: str) -> None:
        """Begin the stop from joint velocities ``velocity_rad_s`` (J,) [rad/s]."""
        if self.stopping:
            return
        t_stop = max(time_step_s, float(np.max(np.abs(velocity_rad_s) / self._decel)))
        self._ramp_per_s = 1.0 / t_stop
        self.stop_reason = reason

    def advance(self, time_step_s: float) -> StepTarget:
        """The target over the next step of ``time_step_s`` [s]; moves the clock on."""
        q0, _ = interpolate(self.trajectory, self.tau_s)
        if self.stopping:
            rate_next = max(0.0, self.rate - self._ramp_per_s * time_step_s)
            dtau = 0.5 * (self.rate + rate_next) * time_step_s
            self.rate = rate_next
        else:
            dtau = time_step_s
        self.tau_s = min(self.duration_s, self.tau_s + dtau) if self.tau_s < self.duration_s else self.tau_s
        q1, _ = interpolate(self.trajectory, self.tau_s)
        return StepTarget(q0, (q1 - q0) / time_step_s, q1)
