"""A joint trajectory made of constant-jerk phases, each joint with its own phase times: the
exact form of a Ruckig trajectory, as plain numpy arrays (pure evaluation, no Ruckig object).

In phase ``k`` of joint ``i``, from ``starts_s[i, k]`` for ``tau`` seconds::

    q   = q0 + qd0 tau + qdd0 tau^2 / 2 + qddd tau^3 / 6
    qd  = qd0 + qdd0 tau + qddd tau^2 / 2
    qdd = qdd0 + qddd tau
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from placebot.motion.errors import TrajectoryError
from placebot.motion.trajectory.base import Trajectory, TrajectorySamples


@dataclass(frozen=True)
class PiecewiseJerkTrajectory(Trajectory):
    """Per-joint constant-jerk phases from rest-or-motion at 0 to rest at ``duration``.

    Attributes:
        starts_s: (n, P) phase start times [s], non-decreasing along each row, from 0; a
            phase lasts until the next one starts (zero-length phases are allowed).
        q0, qd0, qdd0: (n, P) position [rad], velocity [rad/s], acceleration [rad/s^2] at
            each phase's start.
        qddd: (n, P) jerk [rad/s^3] during each phase.
        duration: total duration [s].
        goal: (n,) end configuration [rad], returned exactly from ``duration`` on.
    """

    starts_s: np.ndarray
    q0: np.ndarray
    qd0: np.ndarray
    qdd0: np.ndarray
    qddd: np.ndarray
    duration: float
    goal: np.ndarray

    def __post_init__(self) -> None:
        shape = np.shape(self.starts_s)
        if len(shape) != 2 or shape[1] < 1:
            raise TrajectoryError(f"starts_s must have shape (n, P) with P >= 1, got {shape}")
        for name in ("starts_s", "q0", "qd0", "qdd0", "qddd"):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.shape != shape:
                raise TrajectoryError(f"{name} has shape {a.shape}; expected {shape} like starts_s")
            if not np.all(np.isfinite(a)):
                raise TrajectoryError(f"{name} has non-finite entries (NaN or inf)")
            object.__setattr__(self, name, a)
        if np.any(np.diff(self.starts_s, axis=1) < 0) or np.any(self.starts_s[:, 0] != 0.0):
            raise TrajectoryError("starts_s must start at 0 and be non-decreasing along each joint")
        goal = np.asarray(self.goal, dtype=float)
        if goal.shape != (shape[0],) or not np.all(np.isfinite(goal)):
            raise TrajectoryError(f"goal must be {shape[0]} finite numbers, got shape {goal.shape}")
        object.__setattr__(self, "goal", goal)
        if not (np.isfinite(self.duration) and self.duration >= 0.0):
            raise TrajectoryError(f"duration must be a finite number >= 0 [s], got {self.duration!r}")
        object.__setattr__(self, "duration", float(self.duration))

    @property
    def duration_s(self) -> float:
        return self.duration

    @property
    def dofs(self) -> int:
        return self.starts_s.shape[0]

    @property
    def q_end(self) -> np.ndarray:
        return self.goal.copy()

    def evaluate(self, t: np.ndarray) -> TrajectorySamples:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.ndim != 1 or not np.all(np.isfinite(t)):
            raise TrajectoryError(f"times must be a finite 1-D array [s], got shape {t.shape}")
        tc = np.clip(t, 0.0, self.duration)
        n, K = self.dofs, len(t)
        q, qd, qdd, qddd = (np.empty((K, n)) for _ in range(4))
        for i in range(n):
            k = np.searchsorted(self.starts_s[i], tc, side="right") - 1
            tau = tc - self.starts_s[i, k]
            j, a0, v0 = self.qddd[i, k], self.qdd0[i, k], self.qd0[i, k]
            q[:, i] = self.q0[i, k] + tau * (v0 + tau * (a0 / 2.0 + tau * j / 6.0))
            qd[:, i] = v0 + tau * (a0 + tau * j / 2.0)
            qdd[:, i] = a0 + tau * j
            qddd[:, i] = j
        end = t >= self.duration
        q[end] = self.goal
        qd[end] = qdd[end] = qddd[end] = 0.0
        return TrajectorySamples(t, q, qd, qdd, qddd)

    @staticmethod
    def concatenate(parts: Sequence[PiecewiseJerkTrajectory]) -> PiecewiseJerkTrajectory:
        """One trajectory running ``parts`` one after the other (each starts where, and at
        the rest in which, the previous one ends)."""
        if not parts:
            raise TrajectoryError("cannot concatenate an empty list of trajectories")
        n = parts[0].dofs
        if any(p.dofs != n for p in parts):
            raise TrajectoryError(f"cannot concatenate trajectories of {sorted({p.dofs for p in parts})} joints")
        offsets = np.concatenate([[0.0], np.cumsum([p.duration for p in parts])])
        return PiecewiseJerkTrajectory(
            starts_s=np.concatenate([p.starts_s + off for p, off in zip(parts, offsets)], axis=1),
            q0=np.concatenate([p.q0 for p in parts], axis=1),
            qd0=np.concatenate([p.qd0 for p in parts], axis=1),
            qdd0=np.concatenate([p.qdd0 for p in parts], axis=1),
            qddd=np.concatenate([p.qddd for p in parts], axis=1),
            duration=float(offsets[-1]),
            goal=parts[-1].goal,
        )
