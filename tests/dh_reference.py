"""Test oracle: forward kinematics of the Viper s850 from its Denavit-Hartenberg table
(``placebot.motion.kinematics.VIPER_S850_DH``), in pure numpy.

The independent reference of the arm's geometry: the URDF (``robot/urdf/``, loaded by
:class:`placebot.motion.robot_model.RobotModel` with Pinocchio) must give the same flange pose
at every joint vector (``tests/test_urdf.py``, ``tests/test_motion_kinematics.py``).
"""

from __future__ import annotations

import numpy as np

from placebot.motion.errors import JointError
from placebot.motion.kinematics import VIPER_S850_DH, DHTable, dh_transform


def _joint_array(q: object, name: str) -> np.ndarray:
    try:
        Q = np.asarray(q, dtype=float)
    except (TypeError, ValueError) as exc:
        raise JointError(f"{name} is not numeric: {exc}; expected 6 joint angles [rad]") from exc
    if Q.ndim == 0 or Q.shape[-1] != 6:
        raise JointError(f"{name} has shape {Q.shape}; expected (..., 6) joint angles [rad]")
    if not np.all(np.isfinite(Q)):
        raise JointError(f"{name} has non-finite values (NaN or inf); expected finite joint angles [rad]")
    return Q


def dh_frames(q: object, table: DHTable = VIPER_S850_DH) -> np.ndarray:
    """Poses ``T_base_i`` (...,7,4,4) of DH frames 1..6 and of the flange ``tool0`` at joint
    angles ``q`` (...,6) [rad] in the controller's convention."""
    Q = _joint_array(q, "q")
    a, d, al, off = table.arrays
    links = dh_transform(a, d, al, Q + off)  # (...,6,4,4)
    out = np.empty(Q.shape[:-1] + (7, 4, 4))
    T = np.broadcast_to(np.eye(4), Q.shape[:-1] + (4, 4))
    for i in range(6):
        T = T @ links[..., i, :, :]
        out[..., i, :, :] = T
    flange = np.eye(4)
    flange[2, 3] = table.flange_m
    out[..., 6, :, :] = T @ flange
    return out


def dh_fk(q: object, table: DHTable = VIPER_S850_DH) -> np.ndarray:
    """Flange pose ``T_base_tool0`` (...,4,4) at joint angles ``q`` (...,6) [rad]."""
    return dh_frames(q, table)[..., 6, :, :]
