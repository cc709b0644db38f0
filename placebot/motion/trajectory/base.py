"""The base of every trajectory: a joint motion of known duration, evaluated at any times and
sampled at the controller rate."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import NamedTuple

import numpy as np

from placebot.motion.errors import TrajectoryError

GRID_TOL_S = 1e-9  # a duration within this of a whole number of periods ends on the grid


class TrajectorySamples(NamedTuple):
    """A trajectory sampled at times ``t`` (K,) [s]: positions ``q`` (K,n) [rad], velocities
    ``qd`` [rad/s], accelerations ``qdd`` [rad/s^2] and jerks ``qddd`` [rad/s^3]."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray


def sample_times(duration_s: float, rate_hz: float) -> np.ndarray:
    """Times (K,) [s] ``0, 1/rate_hz, 2/rate_hz, ...`` up to ``duration_s``, the last exactly
    ``duration_s`` (a shorter last step when the duration is not a whole number of periods)."""
    finite = isinstance(rate_hz, (int, float)) and not isinstance(rate_hz, bool) and math.isfinite(rate_hz)
    if not (finite and rate_hz > 0):
        raise TrajectoryError(f"rate_hz must be a positive finite number [Hz], got {rate_hz!r}")
    cycles = duration_s * rate_hz
    n = round(cycles)
    if abs(cycles - n) * (1.0 / rate_hz) <= GRID_TOL_S:
        t = np.arange(n + 1) / rate_hz
    else:
        n = math.floor(cycles)
        t = np.append(np.arange(n + 1) / rate_hz, duration_s)
    t[-1] = duration_s
    return t


class Trajectory(ABC):
    """A joint trajectory that ends at rest: ``duration_s`` [s], ``dofs`` joints, the end
    configuration ``q_end`` (n,) [rad], and its state at any time."""

    @property
    @abstractmethod
    def duration_s(self) -> float:
        """Duration [s]."""

    @property
    @abstractmethod
    def dofs(self) -> int:
        """Number of joints."""

    @property
    @abstractmethod
    def q_end(self) -> np.ndarray:
        """Configuration (n,) [rad] at the end (and after it), exactly the goal."""

    @abstractmethod
    def evaluate(self, t: np.ndarray) -> TrajectorySamples:
        """The state at times ``t`` (K,) [s]; before 0 it is the start, from ``duration_s`` on
        exactly ``q_end`` at rest."""

    def sample(self, rate_hz: float) -> TrajectorySamples:
        """The state every ``1 / rate_hz`` [s] from 0; the last sample is at ``duration_s``
        exactly, at ``q_end``, at rest."""
        return self.evaluate(sample_times(self.duration_s, rate_hz))
