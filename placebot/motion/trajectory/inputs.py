"""Checks of the joint vectors and position limits a trajectory is asked for."""

from __future__ import annotations

import numpy as np

from placebot.motion.errors import JointError
from placebot.motion.limits_config import joint_name


def as_joint_vector(value: object, name: str, dofs: int, *, allow_scalar: bool = False) -> np.ndarray:
    """``value`` as a finite float (dofs,) array, or :class:`JointError` naming ``name``.

    With ``allow_scalar`` a single number stands for the same value at every joint.
    """
    try:
        q = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise JointError(f"{name} must be {dofs} numbers, one per joint joint_1..joint_{dofs}, got {value!r}") from None
    if allow_scalar and q.ndim == 0:
        q = np.full(dofs, float(q))
    if q.shape != (dofs,):
        raise JointError(f"{name} must have {dofs} entries, one per joint joint_1..joint_{dofs}, got shape {q.shape}")
    bad = np.flatnonzero(~np.isfinite(q))
    if len(bad):
        i = int(bad[0])
        raise JointError(f"{name}[{i}] ({joint_name(i)}) is {q[i]}; expected a finite number")
    return q.copy()


def position_limits(
    q_min: object | None, q_max: object | None, dofs: int
) -> tuple[np.ndarray, np.ndarray] | tuple[None, None]:
    """Checked joint position limits ``(q_min, q_max)`` (dofs,) [rad], or ``(None, None)``
    when both are None (no position limits)."""
    if q_min is None and q_max is None:
        return None, None
    if q_min is None or q_max is None:
        raise JointError("give both q_min and q_max (joint position limits [rad]), or neither")
    lo = as_joint_vector(q_min, "q_min", dofs)
    hi = as_joint_vector(q_max, "q_max", dofs)
    bad = np.flatnonzero(lo >= hi)
    if len(bad):
        i = int(bad[0])
        raise JointError(
            f"position limits of {joint_name(i)} are empty: q_min {lo[i]:.6g} rad >= q_max {hi[i]:.6g} rad"
        )
    return lo, hi


def check_within_position_limits(q: np.ndarray, name: str, q_min: np.ndarray | None, q_max: np.ndarray | None) -> None:
    """Raise :class:`JointError` if configuration ``q`` (n,) [rad] leaves ``[q_min, q_max]``."""
    if q_min is None or q_max is None:
        return
    for i in range(len(q)):
        if not (q_min[i] <= q[i] <= q_max[i]):
            raise JointError(
                f"{name}[{i}] ({joint_name(i)}) = {q[i]:.6g} rad is outside its position limits "
                f"[{q_min[i]:.6g}, {q_max[i]:.6g}] rad"
            )
