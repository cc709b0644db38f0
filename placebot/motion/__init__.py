"""Motion: the Viper s850 model, kinematics, collisions, Ruckig trajectories and the place motion.

- :class:`RobotModel` (Pinocchio, ``robot/urdf/``), :class:`InverseKinematics` (closed form,
  all solutions), :class:`JointLimits`, :class:`MotionLimits`;
- :class:`CollisionScene` (arm, table, area and held object in one Pinocchio geometry model
  checked with coal), :func:`check_path`, :func:`check_translation`, :class:`CollisionConfig`,
  :class:`CellLayout`;
- :func:`joint_trajectory` (Ruckig, jerk-limited);
- :func:`plan_place`, :class:`PlacePlanner`, :class:`PlaceConfig`, :class:`PlacePlan`.

The names are loaded on first use, so importing ``placebot.motion.errors`` stays light.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS: dict[str, str] = {
    "RobotModel": "placebot.motion.robot_model",
    "VIPER_S850_READY_Q": "placebot.motion.robot_model",
    "InverseKinematics": "placebot.motion.ik",
    "IKConfig": "placebot.motion.ik",
    "JointLimits": "placebot.motion.limits",
    "MotionLimits": "placebot.motion.limits_config",
    "CollisionScene": "placebot.motion.collision.scene",
    "CollisionConfig": "placebot.motion.collision.config",
    "CellLayout": "placebot.motion.collision.cell",
    "Collision": "placebot.motion.collision.result",
    "check_path": "placebot.motion.collision.path",
    "check_translation": "placebot.motion.collision.swept",
    "joint_trajectory": "placebot.motion.trajectory",
    "plan_place": "placebot.motion.planning.place",
    "PlacePlanner": "placebot.motion.planning.place",
    "PlaceConfig": "placebot.motion.planning.config",
    "PlacePlan": "placebot.motion.planning.plan",
    "Segment": "placebot.motion.planning.plan",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'placebot.motion' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
