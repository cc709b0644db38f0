"""The daemon's place planner for the Viper s850: :class:`placebot.service.planner.Planner` on
top of :class:`placebot.motion.planning.place.PlacePlanner`.

The daemon's configuration selects it as ``planning.planner = "viper-s850"``
(:mod:`placebot.service.planner_registry`). Each plan becomes a
:class:`~placebot.service.planner.PlaceMotion`: the approach, the descent and the retreat as
joint trajectories (the controller-rate samples, with their velocities) and the release as a
gripper step that opens to the plan's release width. Given one grasp it plans with it; given
several, it chooses (:mod:`placebot.motion.planning.grasp_choice`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from placebot.devices.trajectory import JointTrajectory
from placebot.motion.planning.config import PlaceConfig
from placebot.motion.planning.grasp_choice import plan_with_any_grasp
from placebot.motion.planning.place import PlacePlanner
from placebot.motion.planning.plan import PlacePlan
from placebot.motion.robot_model import RobotModel
from placebot.service.planner import GripperStep, PlaceMotion, Planner, Step, TrajectoryStep
from placebot.shapes.base import Grasp, Shape

PLANNER_NAME = "viper-s850"


def place_motion(plan: PlacePlan) -> PlaceMotion:
    """The plan's segments as the daemon's steps, in order."""
    steps: list[Step] = []
    for seg in plan.segments:
        if seg.kind == "gripper":
            steps.append(GripperStep(seg.name, "open", seg.width_m))
            continue
        s = seg.samples
        steps.append(TrajectoryStep(seg.name, JointTrajectory(plan.joint_names, s.t, s.q, s.qd)))
    summary = {
        "grasp": plan.grasp_name,
        "grasp_width_m": plan.grasp_width_m,
        "release_width_m": plan.release_width_m,
        "duration_s": plan.duration_s,
        "attempts": plan.attempts,
        "planning_time_s": plan.planning_time_s,
        "insertion_direction": plan.insertion_direction.tolist(),
        "q_final_rad": plan.q_final.tolist(),
    }
    return PlaceMotion(tuple(steps), grasp=plan.grasp_name, summary=summary)


class ViperPlanner(Planner):
    """Plans with :class:`PlacePlanner` on the repository's Viper s850 model (default
    :class:`PlaceConfig`); keeps the collision scenes of recent (area, object) pairs."""

    name = PLANNER_NAME

    def __init__(self, robot: RobotModel | None = None, config: PlaceConfig | None = None) -> None:
        self.planner = PlacePlanner(robot or RobotModel(), config)

    def plan(
        self,
        q_current_rad: np.ndarray,
        obj: Shape,
        area: Shape,
        T_base_area: np.ndarray,
        T_area_object: np.ndarray,
        grasps: tuple[Grasp, ...],
    ) -> PlaceMotion:
        if len(grasps) == 1:
            return place_motion(self.planner.plan(q_current_rad, T_base_area, area, obj, T_area_object, grasps[0]))
        return place_motion(
            plan_with_any_grasp(self.planner, q_current_rad, T_base_area, area, obj, T_area_object, grasps)
        )


def make_viper_planner(config: Any = None) -> ViperPlanner:
    """The factory the daemon calls with its configuration (not used: the defaults apply)."""
    return ViperPlanner()
