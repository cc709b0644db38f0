"""A joint path ``q(s)`` followed in time: ``q(t) = q(s(t))`` with a rest-to-rest, jerk-limited
path-parameter profile ``s(t)`` from 0 to 1. By the chain rule::

    qd   = q' sd
    qdd  = q'' sd^2 + q' sdd
    qddd = q''' sd^3 + 3 q'' sd sdd + q' sddd
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from placebot.motion.errors import TrajectoryError
from placebot.motion.trajectory.base import Trajectory, TrajectorySamples
from placebot.motion.trajectory.joint_path import JointPath
from placebot.motion.trajectory.piecewise_jerk import PiecewiseJerkTrajectory


@dataclass(frozen=True)
class PathTrajectory(Trajectory):
    """``path`` (s in [0, 1]) timed by ``timing``, a one-joint trajectory of s from 0 to 1."""

    path: JointPath
    timing: PiecewiseJerkTrajectory

    def __post_init__(self) -> None:
        if self.timing.dofs != 1:
            raise TrajectoryError(f"a path timing has one coordinate (s), got {self.timing.dofs}")

    @property
    def duration_s(self) -> float:
        return self.timing.duration_s

    @property
    def dofs(self) -> int:
        return self.path.dofs

    @property
    def q_end(self) -> np.ndarray:
        return self.path.samples[-1].copy()

    def evaluate(self, t: np.ndarray) -> TrajectorySamples:
        st = self.timing.evaluate(t)
        s, sd, sdd, sddd = (x[:, :1] for x in (st.q, st.qd, st.qdd, st.qddd))
        s_flat = s[:, 0]
        q = self.path.evaluate(s_flat)
        d1, d2, d3 = (self.path.evaluate(s_flat, k) for k in (1, 2, 3))
        qd = d1 * sd
        qdd = d2 * sd**2 + d1 * sdd
        qddd = d3 * sd**3 + 3.0 * d2 * sd * sdd + d1 * sddd
        end = st.t >= self.duration_s
        q[end] = self.path.samples[-1]
        qd[end] = qdd[end] = qddd[end] = 0.0
        return TrajectorySamples(st.t, q, qd, qdd, qddd)
