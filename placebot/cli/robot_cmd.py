"""``placebot robot info``: the arm's model: joints and their limits, frames, gripper, URDF,
collision objects and which of their pairs are checked."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from placebot.cli.base import Command
from placebot.motion.collision.cell import CellLayout
from placebot.motion.collision.pairs import self_pairs
from placebot.motion.limits_config import MotionLimits
from placebot.motion.robot_model import MAX_GRIPPER_OPENING_M, VIPER_S850_READY_Q, RobotModel


def robot_info(robot: RobotModel) -> dict:
    """The model's description as JSON-ready types."""
    lim, motion = robot.limits, MotionLimits()
    joints = [
        {
            "name": n,
            "lower_rad": float(lim.lower[i]),
            "upper_rad": float(lim.upper[i]),
            "lower_deg": math.degrees(lim.lower[i]),
            "upper_deg": math.degrees(lim.upper[i]),
            "velocity_rad_s": float(lim.velocity[i]),
            "velocity_deg_s": math.degrees(lim.velocity[i]),
            "acceleration_rad_s2": float(motion.acceleration()[i]),
            "jerk_rad_s3": float(motion.jerk()[i]),
        }
        for i, n in enumerate(robot.joint_names)
    ]
    frames = {"tool0": "the tool flange, 0.080 m beyond the wrist centre along joint 6's axis"}
    out: dict = {
        "urdf": str(robot.urdf_path),
        "joints": joints,
        "frames": frames,
        "ready_q_rad": VIPER_S850_READY_Q.tolist(),
        "T_base_tool0_at_ready": robot.fk(VIPER_S850_READY_Q, "tool0").tolist(),
    }
    if robot.has_gripper:
        frames["tcp"] = "between the finger pads; z the approach direction, the fingers close along y"
        out["T_tool0_tcp"] = robot.T_tool0_tcp.tolist()
        out["gripper"] = {"max_opening_m": MAX_GRIPPER_OPENING_M, "finger_objects": sorted(robot.finger_axes)}
    pairs = self_pairs(robot.model, robot.collision_model)
    out["collision"] = {
        "objects": [g.name for g in robot.collision_model.geometryObjects],
        "self_pairs_checked": [[p.first_name, p.second_name] for p in pairs if p.checked],
        "self_pairs_excluded": [
            {"pair": [p.first_name, p.second_name], "because": p.excluded_because} for p in pairs if not p.checked
        ],
        "cell": CellLayout().to_json(),
    }
    return out


class RobotCommand(Command):
    name = "robot"
    help = "the arm's model: joints, limits, frames, gripper, collision objects"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        sub = parser.add_subparsers(dest="robot_cmd", required=True, metavar="{info}")
        info = sub.add_parser("info", help="joints with limits, frames tool0/tcp, gripper opening, URDF path")
        info.add_argument("--json", action="store_true", help="print JSON")

    def run(self, args: argparse.Namespace) -> int:
        robot = RobotModel()
        info = robot_info(robot)
        if args.json:
            print(json.dumps(info, indent=2))
            return 0
        print(f"Adept Viper s850 ({info['urdf']})")
        print(
            f"{'joint':<9}{'lower deg':>11}{'upper deg':>11}{'lower rad':>11}{'upper rad':>11}"
            f"{'vel deg/s':>11}{'vel rad/s':>11}{'acc rad/s2':>12}{'jerk rad/s3':>13}"
        )
        for j in info["joints"]:
            print(
                f"{j['name']:<9}{j['lower_deg']:>11.1f}{j['upper_deg']:>11.1f}{j['lower_rad']:>11.4f}"
                f"{j['upper_rad']:>11.4f}{j['velocity_deg_s']:>11.1f}{j['velocity_rad_s']:>11.4f}"
                f"{j['acceleration_rad_s2']:>12.3f}{j['jerk_rad_s3']:>13.2f}"
            )
        for name, what in info["frames"].items():
            print(f"frame {name}: {what}")
        if "T_tool0_tcp" in info:
            t = np.asarray(info["T_tool0_tcp"])[:3, 3]
            print(f"T_tool0_tcp: translation {np.round(t, 4).tolist()} m, no rotation")
            print(f"gripper: opening 0 .. {info['gripper']['max_opening_m'] * 100:.0f} cm")
        c = info["collision"]
        print(f"collision objects: {', '.join(c['objects'])}")
        print(
            f"self-collision pairs: {len(c['self_pairs_checked'])} checked, {len(c['self_pairs_excluded'])} excluded "
            "(same body, or adjacent links)"
        )
        return 0
