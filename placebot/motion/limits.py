"""Joint limits of the arm's model: position and velocity, per joint, validated.

The Viper s850's published limits (hardware spec): software position limits J1 +-170,
J2 -190/+45, J3 -29/+256, J4 +-190, J5 +-120, J6 +-360 degrees; maximum speeds 250, 250, 250,
375, 375, 600 degrees per second. They are also in the URDF (``robot/urdf/``). Acceleration and
jerk are not published and not part of the robot description: the trajectory layer's
:class:`placebot.motion.limits_config.MotionLimits` holds them.

The real controller reports its own limits at start-up; a configuration may narrow the limits
of the robot description, never widen them (:meth:`JointLimits.check_within`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from placebot.errors import choices
from placebot.motion.errors import JointError, JointLimitsError

VIPER_S850_JOINT_NAMES: tuple[str, ...] = ("joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6")

_FIELDS: tuple[str, ...] = ("lower_rad", "upper_rad", "velocity_rad_s")

LIMIT_TOLERANCE_RAD = 1e-9
"""A joint value this far [rad] outside a position limit still counts as within it (rounding)."""

READY_JOINTS_DEG: tuple[float, ...] = (0.0, -90.0, 180.0, 0.0, 90.0, 0.0)
"""The ready pose [deg], the one definition (``[cell] ready_joints_deg`` by default): upper arm
vertical, forearm horizontal and forward, the tool pointing straight down; ``tool0`` at
(0.48, 0, 0.71) m."""


def _numbers(obj: object, name: str, n: int) -> tuple[float, ...]:
    v = getattr(obj, name)
    try:
        t = tuple(float(x) for x in v)
    except (TypeError, ValueError) as exc:
        raise JointLimitsError(f"{type(obj).__name__}.{name} must be {n} numbers, got {v!r}") from exc
    if len(t) != n:
        raise JointLimitsError(f"{type(obj).__name__}.{name} has {len(t)} values; expected {n}, one per joint")
    if not all(math.isfinite(x) for x in t):
        raise JointLimitsError(f"{type(obj).__name__}.{name} must be finite numbers, got {list(t)!r}")
    return t


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits, in joint order: ``lower_rad``/``upper_rad`` position limits [rad] and
    ``velocity_rad_s`` speed limits [rad/s].

    Sequences are stored as tuples of floats; :attr:`lower`, :attr:`upper` and :attr:`velocity`
    give them as read-only float64 arrays.
    """

    names: tuple[str, ...]
    lower_rad: tuple[float, ...]
    upper_rad: tuple[float, ...]
    velocity_rad_s: tuple[float, ...]
    _arrays: dict[str, np.ndarray] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        names = tuple(self.names)
        if not names or not all(isinstance(n, str) and n for n in names) or len(set(names)) != len(names):
            raise JointLimitsError(f"JointLimits.names must be distinct non-empty joint names, got {self.names!r}")
        object.__setattr__(self, "names", names)
        n = len(names)
        for f in _FIELDS:
            object.__setattr__(self, f, _numbers(self, f, n))
        for i, j in enumerate(names):
            if not self.lower_rad[i] < self.upper_rad[i]:
                raise JointLimitsError(
                    f"JointLimits: joint {j!r} lower limit {math.degrees(self.lower_rad[i]):.2f} deg must be below "
                    f"its upper limit {math.degrees(self.upper_rad[i]):.2f} deg"
                )
            if not self.velocity_rad_s[i] > 0:
                raise JointLimitsError(
                    f"JointLimits.velocity_rad_s of joint {j!r} must be positive, got {self.velocity_rad_s[i]!r}"
                )
        arrays = {f: np.array(getattr(self, f)) for f in _FIELDS}
        for a in arrays.values():
            a.setflags(write=False)
        object.__setattr__(self, "_arrays", arrays)

    @classmethod
    def from_degrees(
        cls,
        names: Sequence[str],
        lower_deg: Sequence[float],
        upper_deg: Sequence[float],
        velocity_deg_s: Sequence[float],
    ) -> JointLimits:
        """Limits given in degrees and degrees per second, stored in radians."""

        def rad(xs: Sequence[float]) -> tuple[float, ...]:
            return tuple(math.radians(float(x)) for x in xs)

        return cls(tuple(names), rad(lower_deg), rad(upper_deg), rad(velocity_deg_s))

    @property
    def lower(self) -> np.ndarray:
        """Lower position limits (n,) [rad], read-only."""
        return self._arrays["lower_rad"]

    @property
    def upper(self) -> np.ndarray:
        """Upper position limits (n,) [rad], read-only."""
        return self._arrays["upper_rad"]

    @property
    def velocity(self) -> np.ndarray:
        """Velocity limits (n,) [rad/s], read-only."""
        return self._arrays["velocity_rad_s"]

    def replace(self, **changes: Sequence[float]) -> JointLimits:
        """A copy with some fields replaced (e.g. ``velocity_rad_s=...``), validated again."""
        unknown = sorted(set(changes) - set(_FIELDS))
        if unknown:
            raise JointLimitsError(f"unknown JointLimits field(s) {choices(unknown)}; valid: {choices(_FIELDS)}")
        kw = {f: getattr(self, f) for f in _FIELDS}
        kw.update({k: tuple(v) for k, v in changes.items()})
        return JointLimits(self.names, **kw)

    def check_within(self, hardware: JointLimits) -> None:
        """Raise :class:`JointLimitsError` unless these limits only narrow ``hardware``'s: the
        same joints in the same order, each position range inside the hardware's and each
        velocity limit not above it."""
        if self.names != hardware.names:
            raise JointLimitsError(
                f"joint limits are for joints {choices(self.names)}; the robot's joints are {choices(hardware.names)}"
            )
        tol = LIMIT_TOLERANCE_RAD
        for i, j in enumerate(self.names):
            if self.lower[i] < hardware.lower[i] - tol or self.upper[i] > hardware.upper[i] + tol:
                raise JointLimitsError(
                    f"joint {j!r} position limits [{math.degrees(self.lower[i]):.2f}, "
                    f"{math.degrees(self.upper[i]):.2f}] deg widen the robot's [{math.degrees(hardware.lower[i]):.2f}, "
                    f"{math.degrees(hardware.upper[i]):.2f}] deg; a configuration may only narrow them"
                )
            if self.velocity[i] > hardware.velocity[i] * (1 + 1e-12):
                raise JointLimitsError(
                    f"joint {j!r} velocity limit {math.degrees(self.velocity[i]):.2f} deg/s exceeds the robot's "
                    f"{math.degrees(hardware.velocity[i]):.2f} deg/s; a configuration may only narrow it"
                )

    def contains(self, q: np.ndarray, tolerance_rad: float = LIMIT_TOLERANCE_RAD) -> np.ndarray:
        """Whether each joint vector of ``q`` (...,n) [rad] lies within the position limits
        (to ``tolerance_rad`` [rad]); a bool array of shape ``q.shape[:-1]``."""
        Q = np.asarray(q, dtype=float)
        return np.all((Q >= self.lower - tolerance_rad) & (Q <= self.upper + tolerance_rad), axis=-1)

    def check(self, q: object, name: str = "q") -> np.ndarray:
        """``q`` as a float64 array (n,) [rad], or :class:`JointError` naming what is wrong: not
        numeric, the wrong length, non-finite values, or a joint outside its position limits
        (the message gives the joint, its value and its limits in degrees)."""
        n = len(self.names)
        try:
            Q = np.asarray(q, dtype=float)
        except (TypeError, ValueError) as exc:
            raise JointError(f"{name} is not numeric: {exc}; expected {n} joint angles [rad]") from exc
        if Q.shape != (n,):
            got = f"{Q.shape[0]} values" if Q.ndim == 1 else f"shape {Q.shape}"
            raise JointError(f"{name} has {got}; expected {n} joint angles [rad] for {choices(self.names)}")
        bad = ~np.isfinite(Q)
        if bad.any():
            raise JointError(
                f"{name} has non-finite values (NaN or inf) for {choices(n for n, b in zip(self.names, bad) if b)}; "
                "expected finite joint angles [rad]"
            )
        out = (Q < self.lower - LIMIT_TOLERANCE_RAD) | (Q > self.upper + LIMIT_TOLERANCE_RAD)
        if out.any():
            i = int(np.flatnonzero(out)[0])
            raise JointError(
                f"{name}: joint {self.names[i]!r} = {math.degrees(Q[i]):.2f} deg is outside its limits "
                f"[{math.degrees(self.lower[i]):.2f}, {math.degrees(self.upper[i]):.2f}] deg"
            )
        return Q


VIPER_S850_JOINT_LIMITS = JointLimits.from_degrees(
    VIPER_S850_JOINT_NAMES,
    lower_deg=(-170.0, -190.0, -29.0, -190.0, -120.0, -360.0),
    upper_deg=(170.0, 45.0, 256.0, 190.0, 120.0, 360.0),
    velocity_deg_s=(250.0, 250.0, 250.0, 375.0, 375.0, 600.0),
)
"""The Viper s850's published position and speed limits."""
