"""Timing a joint path within the joint velocity, acceleration and jerk limits.

Method: the path ``q(s)``, s in [0, 1], is a cubic spline, so the bounds ``Q1 = max|q'|``,
``Q2 = max|q''|`` and ``Q3 = max|q'''|`` per joint are exact (:class:`JointPath`). If the
path parameter moves with ``|sd| <= V``, ``|sdd| <= A`` and ``|sddd| <= J``, then by the chain
rule, at every instant and for every joint::

    |qd|   <= Q1 V                          <= velocity limit
    |qdd|  <= Q2 V^2 + Q1 A                 <= acceleration limit
    |qddd| <= Q3 V^3 + 3 Q2 V A + Q1 J      <= jerk limit

whenever ``(V, A, J)`` satisfies the right-hand inequalities. For such a triple Ruckig gives
the time-optimal rest-to-rest ``s(t)`` from 0 to 1 within ``V, A, J`` (one coordinate,
duration a whole number of controller cycles); ``s`` is monotone, so it stays in [0, 1].
Of the feasible triples, the one with the shortest Ruckig duration is taken: ``V`` a
fraction of its largest feasible value, ``A`` a fraction of the largest ``A`` left for that
``V``, and ``J`` what is left for both, searched on a coarse grid of fractions and then a
fine one around the best. The result is within the limits by construction (the sampled check
of :mod:`placebot.motion.trajectory.check` confirms it), at the price of some conservatism:
the bounds are maxima over the whole path, taken together.
"""

from __future__ import annotations

import logging

import numpy as np
from ruckig import InputParameter, Result, Ruckig, RuckigError
from ruckig import Trajectory as RuckigTrajectory

from placebot.motion.errors import TrajectoryError
from placebot.motion.limits_config import MotionLimits
from placebot.motion.trajectory.joint_path import JointPath
from placebot.motion.trajectory.path_trajectory import PathTrajectory
from placebot.motion.trajectory.piecewise_jerk import PiecewiseJerkTrajectory
from placebot.motion.trajectory.ruckig_solve import ruckig_rest_to_rest

log = logging.getLogger(__name__)

COARSE_FRACTIONS = np.linspace(0.1, 1.0, 10)
FINE_HALF_WIDTH = 0.05
FINE_STEPS = 11


def path_speed_limits(
    Q1: np.ndarray,
    Q2: np.ndarray,
    Q3: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    jerk: np.ndarray,
    fraction_v: float | np.ndarray,
    fraction_a: float | np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Path-parameter limits ``(V, A, J)`` [1/s, 1/s^2, 1/s^3] that keep a path with
    derivative bounds ``Q1, Q2, Q3`` (n,) within the joint limits (n,): NaN where the
    fractions leave no positive ``A`` or ``J``.

    ``V`` is ``fraction_v`` times the largest feasible path speed; ``A`` is ``fraction_a``
    times the largest acceleration left at that speed; ``J`` is the largest jerk left. The
    fractions broadcast (scalars or arrays of one shape S); so do the results (shape S).
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        caps = np.concatenate(
            [
                np.where(Q1 > 0, velocity / Q1, np.inf),
                np.where(Q2 > 0, np.sqrt(acceleration / Q2), np.inf),
                np.where(Q3 > 0, np.cbrt(jerk / Q3), np.inf),
            ]
        )
    v_max = float(caps.min())
    if not np.isfinite(v_max):
        raise TrajectoryError("the joint path does not move any joint; nothing to time")
    fv, fa = np.broadcast_arrays(np.asarray(fraction_v, dtype=float), np.asarray(fraction_a, dtype=float))
    moving = Q1 > 0
    inv_Q1 = np.where(moving, 1.0 / np.where(moving, Q1, 1.0), 0.0)
    V = fv[..., None] * v_max  # (S, 1)
    room_a = acceleration - Q2 * V**2  # (S, n)
    A = fa * np.where(moving, room_a * inv_Q1, np.inf).min(axis=-1)
    room_j = jerk - Q3 * V**3 - 3.0 * Q2 * V * A[..., None]
    J = np.where(moving, room_j * inv_Q1, np.inf).min(axis=-1)
    with np.errstate(invalid="ignore"):
        ok = (room_a >= 0).all(-1) & (room_j >= 0).all(-1) & np.isfinite(A) & (A > 0) & np.isfinite(J) & (J > 0)
    nan = np.full(ok.shape, np.nan)
    return np.where(ok, V[..., 0], nan), np.where(ok, A, nan), np.where(ok, J, nan)


def _timing(vaj: tuple[float, float, float], rate_hz: float) -> PiecewiseJerkTrajectory:
    """The time-optimal rest-to-rest s(t) from 0 to 1 within ``vaj`` = (V, A, J)."""
    V, A, J = vaj
    return ruckig_rest_to_rest(np.zeros(1), np.ones(1), np.array([V]), np.array([A]), np.array([J]), rate_hz)


class _DurationRanker:
    """Ruckig's exact (continuous) duration of s(t) from 0 to 1 at rest within (V, A, J), with
    one reused Ruckig instance: only to rank candidates."""

    def __init__(self) -> None:
        self._otg = Ruckig(1)
        self._traj = RuckigTrajectory(1)
        self._inp = InputParameter(1)
        self._inp.current_position, self._inp.target_position = [0.0], [1.0]

    def duration_s(self, vaj: tuple[float, float, float]) -> float | None:
        """The duration [s], or None when Ruckig finds none (e.g. an acceleration so small
        that the motion would outlast Ruckig's numerical range)."""
        inp = self._inp
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [vaj[0]], [vaj[1]], [vaj[2]]
        try:
            ok = self._otg.calculate(inp, self._traj) == Result.Working
        except (RuckigError, ValueError):
            return None
        return self._traj.duration if ok else None


def time_path(path: JointPath, limits: MotionLimits) -> PathTrajectory:
    """The fastest timing of ``path`` found by the search above, within the effective
    ``limits``, as a :class:`PathTrajectory` lasting a whole number of controller cycles."""
    if path.dofs != limits.dofs:
        raise TrajectoryError(f"the joint path has {path.dofs} joints; the limits are for {limits.dofs}")
    Q1, Q2, Q3 = path.derivative_bounds()
    vel, acc, jerk = limits.velocity(), limits.acceleration(), limits.jerk()
    rank = _DurationRanker()

    def best_of(fv_values: np.ndarray, fa_values: np.ndarray) -> tuple[float, float, float] | None:
        """(duration [s], fraction_v, fraction_a) of the fastest feasible pair, or None."""
        fv, fa = np.meshgrid(fv_values, fa_values, indexing="ij")
        V, A, J = path_speed_limits(Q1, Q2, Q3, vel, acc, jerk, fv.ravel(), fa.ravel())
        best = None
        for k in np.flatnonzero(np.isfinite(V)):
            d = rank.duration_s((float(V[k]), float(A[k]), float(J[k])))
            if d is not None and (best is None or d < best[0]):
                best = (d, float(fv.ravel()[k]), float(fa.ravel()[k]))
        return best

    coarse = best_of(COARSE_FRACTIONS, COARSE_FRACTIONS)
    if coarse is None:
        raise TrajectoryError("no path speed keeps the joint path within the acceleration and jerk limits")
    _, fv0, fa0 = coarse
    fine_v = np.clip(np.linspace(fv0 - FINE_HALF_WIDTH, fv0 + FINE_HALF_WIDTH, FINE_STEPS), 1e-3, 1.0)
    fine_a = np.clip(np.linspace(fa0 - FINE_HALF_WIDTH, fa0 + FINE_HALF_WIDTH, FINE_STEPS), 1e-3, 1.0)
    fine = best_of(fine_v, fine_a)
    _, fv, fa = fine if fine is not None and fine[0] <= coarse[0] else coarse
    v_max, a_max, j_max = (float(x) for x in path_speed_limits(Q1, Q2, Q3, vel, acc, jerk, fv, fa))
    vaj = (v_max, a_max, j_max)
    if not all(np.isfinite(vaj)):  # cannot happen: (fv, fa) was feasible in the search
        raise TrajectoryError(f"path speed fractions ({fv}, {fa}) turned infeasible")
    log.debug("path timing: V %.4g /s, A %.4g /s^2, J %.4g /s^3 (fractions %.3f, %.3f)", *vaj, fv, fa)
    return PathTrajectory(path, _timing(vaj, limits.rate_hz))
