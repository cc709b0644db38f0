"""Forward kinematics of a Pinocchio model's revolute chain in numpy, vectorized over many
configurations: the poses of every joint frame (and of any frame fixed to a joint) for a whole
path at once.

Pinocchio computes one configuration per call; a path check needs the poses at hundreds of
configurations, so :class:`ChainFK` reads the model's constant joint placements once and
multiplies them with the joint rotations for all configurations together:
``T_base_joint_i = T_base_parent(i) @ jointPlacement_i @ R_axis(q_i)``. Only revolute joints
about the x, y or z axis of their frame are supported (the Viper's URDF has z everywhere);
:class:`RobotModelError` otherwise. The result equals Pinocchio's ``oMi`` to rounding
(``tests/test_collision.py`` checks it).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from placebot.motion.errors import JointError, RobotModelError

_AXES = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}


class ChainFK:
    """Vectorized forward kinematics of ``model`` (a Pinocchio model of revolute joints, one
    configuration variable each)."""

    def __init__(self, model: pin.Model) -> None:
        self.njoints = model.njoints
        self.nq = model.nq
        self.parents = [int(p) for p in model.parents]
        self.placements = np.stack([model.jointPlacements[i].homogeneous for i in range(model.njoints)])
        self.axes: list[int] = [-1]
        self.idx_q: list[int] = [-1]
        for i in range(1, model.njoints):
            jm = model.joints[i]
            axis = _AXES.get(jm.shortname())
            if axis is None or jm.nq != 1:
                raise RobotModelError(
                    f"joint {model.names[i]!r} is a {jm.shortname()}; vectorized kinematics supports revolute joints "
                    f"about a frame axis: {', '.join(_AXES)}"
                )
            self.axes.append(axis)
            self.idx_q.append(jm.idx_q)

    def joint_poses(self, q: np.ndarray) -> np.ndarray:
        """``T_base_joint`` (K, njoints, 4, 4) at configurations ``q`` (K, nq) [rad]; joint 0
        is the base (the identity)."""
        Q = np.asarray(q, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != self.nq:
            raise JointError(f"q has shape {Q.shape}; expected (K, {self.nq}) joint vectors [rad]")
        K = len(Q)
        R = np.empty((K, self.njoints, 3, 3))
        t = np.empty((K, self.njoints, 3))
        R[:, 0] = np.eye(3)
        t[:, 0] = 0.0
        for i in range(1, self.njoints):
            p = self.parents[i]
            PR, Pt = self.placements[i, :3, :3], self.placements[i, :3, 3]
            c, s = np.cos(Q[:, self.idx_q[i]]), np.sin(Q[:, self.idx_q[i]])
            a = self.axes[i]
            u, v = [(1, 2), (2, 0), (0, 1)][a]
            M = np.empty((K, 3, 3))  # PR @ R_axis(q): columns u and v turn, column a stays
            M[:, :, a] = PR[:, a]
            M[:, :, u] = c[:, None] * PR[:, u] + s[:, None] * PR[:, v]
            M[:, :, v] = c[:, None] * PR[:, v] - s[:, None] * PR[:, u]
            R[:, i] = R[:, p] @ M
            t[:, i] = R[:, p] @ Pt + t[:, p]
        out = np.zeros((K, self.njoints, 4, 4))
        out[..., :3, :3] = R
        out[..., :3, 3] = t
        out[..., 3, 3] = 1.0
        return out
