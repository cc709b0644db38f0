"""The Viper s850's Denavit-Hartenberg table (the arm's geometry as the hardware spec gives it)
and the DH link transform (``robot/urdf/generate.py`` writes the URDF from both).

The closed-form inverse kinematics (:mod:`placebot.motion.ik`) inverts these equations. The
forward kinematics is Pinocchio's on the URDF (:meth:`placebot.motion.robot_model.RobotModel.fk`);
the tests check it against the DH equations (``tests/dh_reference.py``).

Standard DH (hardware spec, in the joint convention the Adept controller reports): the pose of
DH frame i in DH frame i-1 is ``Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` with
``theta_i = q_i + theta_offset_i``; the Viper's offsets are ``-pi`` on joints 3 and 6. The tool
flange ``tool0`` is DH frame 6 moved ``flange_m`` = 0.080 m along its z axis. The base frame is
DH frame 0, the robot's mounting frame (z up, on the mounting surface).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from placebot.motion.errors import RobotModelError


@dataclass(frozen=True)
class DHTable:
    """A six-joint standard Denavit-Hartenberg table and the flange offset.

    ``a_m`` link lengths [m], ``d_m`` link offsets [m], ``alpha_rad`` link twists [rad],
    ``theta_offset_rad`` joint-angle offsets [rad] (``theta_i = q_i + theta_offset_i``),
    ``flange_m`` the flange's distance along the last z axis [m].
    """

    a_m: tuple[float, ...]
    d_m: tuple[float, ...]
    alpha_rad: tuple[float, ...]
    theta_offset_rad: tuple[float, ...]
    flange_m: float

    def __post_init__(self) -> None:
        for name in ("a_m", "d_m", "alpha_rad", "theta_offset_rad"):
            v = getattr(self, name)
            if not isinstance(v, tuple) or len(v) != 6:
                raise RobotModelError(f"DHTable.{name} must be a tuple of 6 numbers, got {v!r}")
            if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v):
                raise RobotModelError(f"DHTable.{name} must hold finite numbers, got {v!r}")
        f = self.flange_m
        if not (isinstance(f, (int, float)) and not isinstance(f, bool) and math.isfinite(f)):
            raise RobotModelError(f"DHTable.flange_m must be a finite number of metres, got {f!r}")

    @property
    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(a, d, alpha, theta_offset)`` as float64 arrays (6,)."""
        return (np.array(self.a_m), np.array(self.d_m), np.array(self.alpha_rad), np.array(self.theta_offset_rad))


VIPER_S850_DH = DHTable(
    a_m=(0.075, 0.365, 0.090, 0.0, 0.0, 0.0),
    d_m=(0.335, 0.0, 0.0, 0.405, 0.0, 0.0),
    alpha_rad=(-math.pi / 2, 0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, 0.0),
    theta_offset_rad=(0.0, 0.0, -math.pi, 0.0, 0.0, -math.pi),
    flange_m=0.080,
)
"""The Adept Viper s850 (hardware spec, after ViSP and ARTE), controller joint convention."""


def dh_transform(a_m: np.ndarray, d_m: np.ndarray, alpha_rad: np.ndarray, theta_rad: np.ndarray) -> np.ndarray:
    """``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` (...,4,4) for broadcastable arrays of link length
    ``a_m`` [m], offset ``d_m`` [m], twist ``alpha_rad`` [rad] and angle ``theta_rad`` [rad]."""
    a, d, al, th = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (a_m, d_m, alpha_rad, theta_rad)))
    ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
    T = np.zeros(a.shape + (4, 4))
    T[..., 0, 0] = ct
    T[..., 0, 1] = -st * ca
    T[..., 0, 2] = st * sa
    T[..., 0, 3] = a * ct
    T[..., 1, 0] = st
    T[..., 1, 1] = ct * ca
    T[..., 1, 2] = -ct * sa
    T[..., 1, 3] = a * st
    T[..., 2, 1] = sa
    T[..., 2, 2] = ca
    T[..., 2, 3] = d
    T[..., 3, 3] = 1.0
    return T
