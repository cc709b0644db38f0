"""Bench-only: straight-line tool motions as timed joint trajectories (bench/trajectory.py times
them; tests/test_trajectory.py checks them). The place motion itself solves its line with
``InverseKinematics.track`` and times it with ``time_path`` (placebot.motion.planning.place).

The tool pose is interpolated along the line (:mod:`placebot.motion.trajectory.line`) in
steps of at most ``step_m`` and ``step_rad``; inverse kinematics is solved at every step from
the previous solution; a joint that moves more than ``max_joint_step_rad`` in one step (a
configuration flip, or a singularity on the line) is an error naming the step. The joint
samples become a C2 spline path ``q(s)`` (:class:`JointPath`) timed within the joint limits
(:func:`time_path`, which documents why every instant is within them). Given the forward
kinematics, the spline is checked to keep the tool within ``max_deviation_m`` and
``max_deviation_rad`` of the line at every sample and halfway between samples.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from placebot.errors import PlacebotError
from placebot.geometry.transforms import rotation_angle, validate_pose
from placebot.motion.errors import ConfigurationFlipError, TrajectoryError
from placebot.motion.limits_config import MotionLimits, joint_name
from placebot.motion.trajectory.base import Trajectory
from placebot.motion.trajectory.check import check_samples
from placebot.motion.trajectory.inputs import as_joint_vector, check_within_position_limits, position_limits
from placebot.motion.trajectory.joint import joint_trajectory
from placebot.motion.trajectory.joint_path import JointPath
from placebot.motion.trajectory.line import interpolate_line, line_steps
from placebot.motion.trajectory.path_timing import time_path

log = logging.getLogger(__name__)

IkFn = Callable[[np.ndarray, np.ndarray], np.ndarray]  # (T_base_tcp (4,4), q_near (n,)) -> q (n,)
FkFn = Callable[[np.ndarray], np.ndarray]  # q (n,) -> T_base_tcp (4,4)


def _check_positive(value: float, name: str) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise TrajectoryError(f"{name} must be a positive finite number, got {value!r}")


def cartesian_trajectory(
    T_start: np.ndarray,
    T_goal: np.ndarray,
    ik_fn: IkFn,
    q_start: ArrayLike,
    limits: MotionLimits,
    *,
    step_m: float = 0.002,
    step_rad: float = 0.02,
    max_joint_step_rad: float = 0.1,
    q_min: ArrayLike | None = None,
    q_max: ArrayLike | None = None,
    fk_fn: FkFn | None = None,
    max_deviation_m: float = 0.001,
    max_deviation_rad: float = 0.01,
    verify: bool = True,
) -> Trajectory:
    """The tool (TCP) moving on the straight line from ``T_start`` to ``T_goal`` (base frame),
    from rest to rest, as a joint trajectory within ``limits``.

    Args:
        T_start, T_goal: TCP poses ``T_base_tcp`` at the start and the end.
        ik_fn: ``ik_fn(T_base_tcp, q_near) -> q`` [rad], the solution nearest ``q_near``.
        q_start: the configuration (6,) [rad] at ``T_start``; the first sample of the path.
        limits: joint velocity, acceleration, jerk limits and the controller rate.
        step_m, step_rad: the largest step of the line between IK samples [m], [rad].
        max_joint_step_rad: the largest joint motion between two samples [rad]; more is a
            configuration flip (TrajectoryError naming the sample).
        q_min, q_max: joint position limits (6,) [rad]; every sample and the spline between
            them must stay within them. None (both): not checked.
        fk_fn: ``fk_fn(q) -> T_base_tcp``; when given, the path is checked to stay within
            ``max_deviation_m`` [m] and ``max_deviation_rad`` [rad] of the line (and
            ``q_start`` to be at ``T_start``).
        verify: check every sample at ``limits.rate_hz`` against the limits.

    Returns a zero-length trajectory at ``q_start`` when the two poses are the same.
    """
    Ts = validate_pose(T_start, "T_start")
    Tg = validate_pose(T_goal, "T_goal")
    n = limits.dofs
    q0 = as_joint_vector(q_start, "q_start", n)
    lo, hi = position_limits(q_min, q_max, n)
    check_within_position_limits(q0, "q_start", lo, hi)
    for value, name in (
        (step_m, "step_m"),
        (step_rad, "step_rad"),
        (max_joint_step_rad, "max_joint_step_rad"),
        (max_deviation_m, "max_deviation_m"),
        (max_deviation_rad, "max_deviation_rad"),
    ):
        _check_positive(value, name)
    N = line_steps(Ts, Tg, step_m, step_rad)
    if N == 0:
        return joint_trajectory(q0, q0, limits, q_min=lo, q_max=hi, verify=verify)
    s = np.linspace(0.0, 1.0, N + 1)
    poses = interpolate_line(Ts, Tg, s)
    qs = [q0]
    for i in range(1, N + 1):
        try:
            q = ik_fn(poses[i], qs[-1].copy())
        except PlacebotError as exc:
            raise TrajectoryError(
                f"inverse kinematics failed at sample {i} of {N} (s = {s[i]:.4f}, TCP at "
                f"{np.round(poses[i][:3, 3], 4).tolist()} m): {exc}"
            ) from exc
        q = as_joint_vector(q, f"ik_fn result at sample {i}", n)
        step = np.abs(q - qs[-1])
        j = int(np.argmax(step))
        if step[j] > max_joint_step_rad:
            raise ConfigurationFlipError(
                f"the joint path jumps at sample {i} of {N} (s = {s[i]:.4f}): {joint_name(j)} moves {step[j]:.4g} rad "
                f"from sample {i - 1}, more than max_joint_step_rad = {max_joint_step_rad:g} rad (a configuration "
                "flip or a singularity on the line)"
            )
        if lo is not None and hi is not None and np.any((q < lo) | (q > hi)):
            k = int(np.flatnonzero((q < lo) | (q > hi))[0])
            raise TrajectoryError(
                f"the IK solution at sample {i} of {N} (s = {s[i]:.4f}) puts {joint_name(k)} at {q[k]:.6g} rad, "
                f"outside its position limits [{lo[k]:.6g}, {hi[k]:.6g}] rad"
            )
        qs.append(q)
    path = JointPath(np.stack(qs))
    if lo is not None and hi is not None:
        pmin, pmax = path.position_bounds()
        for i in range(n):
            if pmin[i] < lo[i] or pmax[i] > hi[i]:
                raise TrajectoryError(
                    f"the joint path of {joint_name(i)} spans [{pmin[i]:.6g}, {pmax[i]:.6g}] rad between samples, "
                    f"outside its position limits [{lo[i]:.6g}, {hi[i]:.6g}] rad"
                )
    if fk_fn is not None:
        _check_on_line(path, Ts, Tg, fk_fn, max_deviation_m, max_deviation_rad)
    traj = time_path(path, limits)
    if verify:
        check_samples(traj.sample(limits.rate_hz), limits, lo, hi)
    log.debug("Cartesian segment: %d samples, %.3f s", N + 1, traj.duration_s)
    return traj


def _check_on_line(
    path: JointPath, T_start: np.ndarray, T_goal: np.ndarray, fk_fn: FkFn, max_m: float, max_rad: float
) -> None:
    """Raise TrajectoryError where the tool on ``path`` strays from the line: at every sample
    and halfway between samples, against the line's pose at the same parameter."""
    knots = path.knots
    s = np.sort(np.concatenate([knots, (knots[:-1] + knots[1:]) / 2.0]))
    q = path.evaluate(s)
    want = interpolate_line(T_start, T_goal, s)
    for k in range(len(s)):
        T = validate_pose(fk_fn(q[k]), f"fk_fn result at s = {s[k]:.4f}")
        d = float(np.linalg.norm(T[:3, 3] - want[k][:3, 3]))
        a = float(rotation_angle(T[:3, :3], want[k][:3, :3]))
        if d > max_m or a > max_rad:
            where = "q_start is not at T_start" if k == 0 else f"the tool leaves the line at s = {s[k]:.4f}"
            raise TrajectoryError(
                f"{where}: {d * 1000:.3g} mm and {a:.3g} rad from it; accepted: at most {max_m * 1000:g} mm "
                f"and {max_rad:g} rad"
            )
