"""``placebot plan``: the place motion of an object into a placement, its segments and its
sampled trajectory.

Poses are JSON 4x4 homogeneous matrices (row-major nested lists), given inline or as the path
of a file holding one; ``--placement`` also takes a JSON object with ``T_area_object`` (one row
of ``placebot rank --json``'s ``top``). ``--q0`` is a JSON list of the six joint angles [rad]
(default: the ready configuration). Exit codes: 0 planned, 2 bad input (an unknown name, a pose
that is not rigid or not finite, a joint vector of the wrong length or outside the limits),
3 no plan (unreachable, colliding, or beyond the joint limits; the reason names the segment).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from placebot.cli.base import Command
from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import validate_pose
from placebot.motion.errors import JointError, PlanningError
from placebot.motion.limits_config import MotionLimits
from placebot.motion.planning.config import PlaceConfig
from placebot.motion.planning.grasp_choice import plan_with_any_grasp
from placebot.motion.planning.place import PlacePlanner
from placebot.motion.robot_model import VIPER_S850_READY_Q, RobotModel
from placebot.shapes.registry import get_shape

EXIT_NO_PLAN = 3


def _load_json(text: str, option: str, error: type[Exception]) -> object:
    """``text`` parsed as JSON, or the JSON in the file it names."""
    source = text
    path = Path(text)
    if not text.lstrip().startswith(("[", "{")) and path.suffix.lower() == ".json":
        try:
            source = path.read_text()
        except OSError as exc:
            raise error(f"{option}: cannot read {text!r}: {exc.strerror or exc}") from exc
    try:
        return json.loads(source)
    except json.JSONDecodeError as exc:
        raise error(
            f"{option} is not valid JSON ({exc.msg} at character {exc.pos}); expected a 4x4 matrix as "
            "nested lists, e.g. [[1,0,0,0.55],[0,1,0,0],[0,0,1,0],[0,0,0,1]], or a .json file"
        ) from exc


def parse_pose(text: str, option: str) -> np.ndarray:
    """A 4x4 rigid pose from the JSON of ``option``; :class:`PoseError` naming the option."""
    value = _load_json(text, option, PoseError)
    if isinstance(value, dict):
        if "T_area_object" not in value:
            raise PoseError(
                f"{option} is a JSON object without 'T_area_object'; expected a 4x4 matrix or a "
                "placement row of 'placebot rank --json'"
            )
        value = value["T_area_object"]
    return validate_pose(value, option)


def parse_joints(text: str, robot: RobotModel) -> np.ndarray:
    """Six joint angles [rad] from the JSON of ``--q0``, within the robot's limits."""
    value = _load_json(text, "--q0", JointError)
    if not isinstance(value, list) or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value):
        raise JointError(f"--q0 must be a JSON list of {len(robot.joint_names)} joint angles [rad], got {text!r}")
    return robot.check_joints(value, "--q0")


class PlanCommand(Command):
    name = "plan"
    help = "plan the place motion of an object into a placement (segments and sampled trajectory)"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument(
            "--object", required=True, help="an object name (see 'placebot shapes list') or a mesh file"
        )
        parser.add_argument("--area", required=True, help="an area name or a mesh file")
        parser.add_argument(
            "--area-pose", required=True, help="T_base_area: JSON 4x4 (row-major nested lists) or a .json file"
        )
        parser.add_argument("--placement", required=True, help="T_area_object: JSON 4x4, a rank row, or a .json file")
        parser.add_argument("--q0", default=None, help="current joints [rad], JSON list of 6 (default: the ready pose)")
        parser.add_argument(
            "--grasp",
            default=None,
            metavar="NAME|any",
            help="the grasp the object is held in (default: its own; 'placebot shapes grasps OBJECT'), "
            "or 'any': the first of its grasps that can be planned",
        )
        parser.add_argument(
            "--rate-hz",
            type=float,
            default=MotionLimits().rate_hz,
            help="controller rate of the samples [Hz] (default 500)",
        )
        parser.add_argument("--json", action="store_true", help="print the plan as JSON")

    def run(self, args: argparse.Namespace) -> int:
        robot = RobotModel()
        obj, area = get_shape(args.object, "object"), get_shape(args.area, "area")
        T_base_area = parse_pose(args.area_pose, "--area-pose")
        T_area_object = parse_pose(args.placement, "--placement")
        q0 = VIPER_S850_READY_Q.copy() if args.q0 is None else parse_joints(args.q0, robot)
        config = PlaceConfig(limits=MotionLimits(rate_hz=args.rate_hz))
        planner = PlacePlanner(robot, config)
        grasp = None if args.grasp in (None, "any") else obj.grasp_named(args.grasp)
        try:
            if args.grasp == "any":
                plan = plan_with_any_grasp(planner, q0, T_base_area, area, obj, T_area_object)
            else:
                plan = planner.plan(q0, T_base_area, area, obj, T_area_object, grasp)
        except PlanningError as exc:
            print(f"placebot: no plan: {exc}", file=sys.stderr)
            return EXIT_NO_PLAN
        if args.json:
            print(json.dumps({"object": obj.name, "area": area.name, **plan.to_json()}))
            return 0
        d = np.round(plan.insertion_direction, 3).tolist()
        print(
            f"{obj.name} into {area.name}: {plan.duration_s:.3f} s of motion, planned in "
            f"{plan.planning_time_s * 1e3:.1f} ms ({plan.attempts} attempt(s)); inserted along {d} (area frame), "
            f"withdrawn {plan.approach_distance_m:.3f} m; grasp {plan.grasp_name} at {plan.grasp_width_m * 1e3:.1f} mm, "
            f"release {plan.release_width_m * 1e3:.1f} mm"
        )
        print(f"{'segment':<10}{'kind':<11}{'start s':>9}{'duration s':>12}{'samples':>9}")
        for s in plan.segments:
            print(f"{s.name:<10}{s.kind:<11}{s.start_s:>9.3f}{s.duration_s:>12.3f}{len(s.samples.t):>9}")
        names = " ".join(plan.joint_names)
        print(
            f"\nsamples every {1.0 / plan.rate_hz:g} s; t [s] from the plan's start, then q [rad], qd [rad/s], "
            f"qdd [rad/s^2] of {names}"
        )
        for s in plan.segments:
            smp = s.samples
            for k in range(len(smp.t)):
                row = " ".join(f"{x:+.5f}" for x in (*smp.q[k], *smp.qd[k], *smp.qdd[k]))
                print(f"{s.start_s + smp.t[k]:8.3f} {s.name:<9} {row}")
        return 0
