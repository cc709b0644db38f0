"""The place-motion planner the daemon calls, as an interface: given the current joints, the
held object, the grasps it may be held in, the area, the area's pose and a placement, a
:class:`PlaceMotion` (joint trajectories and gripper actions, in order, and the grasp it
holds the object in) or ``placebot.motion.errors.PlanningError`` with the reason.

The Viper s850 planner (Pinocchio IK, collision checks, Ruckig in ``placebot.motion``) is
:mod:`placebot.service.viper_planner`; configuration names a planner as registered in
:mod:`placebot.service.planner_registry`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from placebot.devices.trajectory import JointTrajectory
from placebot.errors import choices
from placebot.service.errors import ServiceConfigError
from placebot.shapes.base import Grasp, Shape

GRIPPER_ACTIONS: tuple[str, ...] = ("open", "close")


@dataclass(frozen=True)
class TrajectoryStep:
    """Move the arm along ``trajectory`` (e.g. ``approach``, ``place``, ``retreat``)."""

    name: str
    trajectory: JointTrajectory


@dataclass(frozen=True)
class GripperStep:
    """Open or close the gripper to ``width_m`` [m] (None: fully), e.g. ``release``."""

    name: str
    action: str
    width_m: float | None = None

    def __post_init__(self) -> None:
        if self.action not in GRIPPER_ACTIONS:
            raise ServiceConfigError(f"gripper action {self.action!r} is unknown; valid: {choices(GRIPPER_ACTIONS)}")


Step = TrajectoryStep | GripperStep


@dataclass(frozen=True)
class PlaceMotion:
    """The steps of one placement, in order; the first is a trajectory from the current joints.
    ``grasp``: the name of the grasp the motion holds the object in; ``summary``: what the
    planner says of it (JSON-ready: e.g. ``duration_s``, ``attempts``, ``planning_time_s``)."""

    steps: tuple[Step, ...]
    grasp: str = "default"
    summary: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.steps or not isinstance(self.steps[0], TrajectoryStep):
            raise ServiceConfigError("a place motion must start with a trajectory step")


class Planner(ABC):
    """Plans the motion that puts the held object at a placement."""

    name: str = "planner"

    @abstractmethod
    def plan(
        self,
        q_current_rad: np.ndarray,
        obj: Shape,
        area: Shape,
        T_base_area: np.ndarray,
        T_area_object: np.ndarray,
        grasps: tuple[Grasp, ...],
    ) -> PlaceMotion:
        """The motion from joints ``q_current_rad`` (J,) [rad] that brings ``obj`` to
        ``T_area_object`` in ``area`` at ``T_base_area``, releases it and retreats, holding it
        in one of ``grasps`` (the grasp it is held in, or several for the planner to choose
        from, in order of preference). Raises ``PlanningError`` naming the failing segment
        and why."""
