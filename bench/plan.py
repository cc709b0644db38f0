"""Place-motion planning speed: full plans (IK, the four segments, every collision check,
timing and the limit checks of every sample) over many different realistic placements.

    .venv/bin/python bench/plan.py [--per-case 5] [--no-save]

Placements: the valid placements (candidates of seed 0, preferred by the pair's rule and
stable in PyBullet, as the dataset labels them) of plate:rack-1, martini:stemware-holder,
mug:flat, bowl:flat and spoon:pen-holder, each area on the table 0.55-0.6 m in front of the
robot turned by 0, 90, 180 and 270 degrees about z; the arm starts at the ready configuration.
Up to ``--per-case`` placements of each pair and turn are planned, in that order, with one
:class:`PlacePlanner` (the daemon's case: the scene of a pair is built once, on its first plan,
and reused). Each plan is timed once (wall clock, ``time.perf_counter``); the times of the plans
that succeed and of those rejected (``PlanningError``: unreachable, colliding) are reported
apart, as median and p99, along with the scene builds and the share of the motion's segments.

Then the grasp choice (``placebot.motion.planning.grasp_choice``): the same placements planned
with ``plan_with_any_grasp`` (the planner chooses among all of the object's grasps), and
placements the object's own grasp cannot carry out: a plate and a martini glass lying on the
flat area, a bowl upside down on it, turned every 30 degrees about z.

Writes bench/results/plan.json (unless ``--no-save``) and prints a Markdown table.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections import Counter
from pathlib import Path

import numpy as np

from placebot.candidates.generate import generate_candidates
from placebot.geometry.transforms import make_pose, rot_x, rot_y, rot_z
from placebot.io.atomic import write_json_atomic
from placebot.labels.preferences import preferred
from placebot.motion.errors import PlanningError
from placebot.motion.planning.grasp_choice import plan_with_any_grasp
from placebot.motion.planning.place import PlacePlanner
from placebot.motion.robot_model import VIPER_S850_READY_Q, RobotModel
from placebot.ranking import verify_placements
from placebot.shapes.registry import get_shape

PAIRS = ("plate:rack-1", "martini:stemware-holder", "mug:flat", "bowl:flat", "spoon:pen-holder")
AREA_X_M = {"flat": 0.6}
AREA_Z_M = {"flat": 0.03}  # the flat area's frame is its top, 3 cm above the table
YAWS_DEG = (0.0, 90.0, 180.0, 270.0)


def _stats_ms(seconds: list[float]) -> dict[str, float | int]:
    if not seconds:
        return {"n": 0}
    a = 1e3 * np.asarray(seconds)
    return {
        "n": len(a),
        "median_ms": float(np.median(a)),
        "p99_ms": float(np.percentile(a, 99)),
        "max_ms": float(a.max()),
        "min_ms": float(a.min()),
    }


def valid_placements(obj_name: str, area_name: str) -> np.ndarray:
    obj, area = get_shape(obj_name, "object"), get_shape(area_name, "area")
    cands = generate_candidates(obj, area, 0)
    poses = cands.poses[preferred(obj, area, cands.poses)]
    if len(poses) == 0:
        return np.zeros((0, 4, 4))
    return np.array([p for p, v in zip(poses, verify_placements(obj, area, poses)) if v.valid]).reshape(-1, 4, 4)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--per-case", type=int, default=5, help="placements per pair and turn of the area")
    ap.add_argument("--no-save", action="store_true", help="do not write bench/results/plan.json")
    args = ap.parse_args()
    robot = RobotModel()
    planner = PlacePlanner(robot)
    ok_s, rejected_s, first_s, reasons = [], [], [], Counter()
    per_pair: dict[str, dict[str, int]] = {}
    motion_s, attempts, samples = [], [], []
    pair_placements = {p: valid_placements(*p.split(":")) for p in PAIRS}
    for yaw in YAWS_DEG:
        for pair, placements in pair_placements.items():
            obj_name, area_name = pair.split(":")
            obj, area = get_shape(obj_name, "object"), get_shape(area_name, "area")
            T_base_area = make_pose(
                rot_z(np.radians(yaw)), [AREA_X_M.get(area_name, 0.55), 0.0, AREA_Z_M.get(area_name, 0.0)]
            )
            counts = per_pair.setdefault(pair, {"valid_placements": len(placements), "planned": 0, "rejected": 0})
            for T in placements[: args.per_case]:
                fresh = (id(area), id(obj)) not in planner._scenes
                t0 = time.perf_counter()
                try:
                    plan = planner.plan(VIPER_S850_READY_Q, T_base_area, area, obj, T)
                except PlanningError as exc:
                    dt = time.perf_counter() - t0
                    counts["rejected"] += 1
                    segment, reason = str(exc).split(": ", 1)
                    reasons[f"{segment} {'collision' if reason.startswith('collision') else reason.split(':')[0]}"] += 1
                    (first_s if fresh else rejected_s).append(dt)
                    continue
                dt = time.perf_counter() - t0
                counts["planned"] += 1
                (first_s if fresh else ok_s).append(dt)
                motion_s.append(plan.duration_s)
                attempts.append(plan.attempts)
                samples.append(sum(len(s.samples.t) for s in plan.segments))
    t0 = time.perf_counter()
    PlacePlanner(robot).scene(get_shape("rack-1", "area"), get_shape("plate", "object"))
    scene_s = time.perf_counter() - t0
    choice = grasp_choice_bench(planner, pair_placements, args.per_case)
    result = {
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "planned": _stats_ms(ok_s),
        "rejected": _stats_ms(rejected_s),
        "first_plan_of_a_pair_incl_scene_build": _stats_ms(first_s),
        "scene_build_rack1_plate_ms": 1e3 * scene_s,
        "rejection_reasons": dict(reasons.most_common()),
        "per_pair": per_pair,
        "motion_duration_s": {
            "median": float(np.median(motion_s)),
            "min": float(np.min(motion_s)),
            "max": float(np.max(motion_s)),
        }
        if motion_s
        else {},
        "attempts": {"median": float(np.median(attempts)), "max": int(np.max(attempts))} if attempts else {},
        "samples_per_plan_median": float(np.median(samples)) if samples else 0.0,
        "goal_ms": 50.0,
        "grasp_choice": choice,
    }
    if not args.no_save:
        out = Path(__file__).parent / "results"
        out.mkdir(exist_ok=True)
        write_json_atomic(out / "plan.json", result)
    print(f"Place-motion planning ({result['machine']}, {result['date']}), wall clock, one plan per placement:\n")
    print("| plans | n | median ms | p99 ms | max ms |")
    print("|---|---:|---:|---:|---:|")
    for key, label in (
        ("planned", "planned (scene reused)"),
        ("rejected", "rejected (scene reused)"),
        ("first_plan_of_a_pair_incl_scene_build", "first of a pair (with the scene build)"),
    ):
        r = result[key]
        if r["n"]:
            print(f"| {label} | {r['n']} | {r['median_ms']:.1f} | {r['p99_ms']:.1f} | {r['max_ms']:.1f} |")
    print(
        f"\nscene build (rack-1 + plate): {result['scene_build_rack1_plate_ms']:.1f} ms; motion "
        f"{result['motion_duration_s']}; attempts {result['attempts']}"
    )
    print(f"per pair: {per_pair}")
    print(f"rejections: {dict(reasons.most_common())}")
    print("\n| grasp chosen by the planner | n | planned | median ms | p99 ms | max ms | grasps used |")
    print("|---|---:|---:|---:|---:|---:|---|")
    for name, r in choice.items():
        t = r["time"]
        print(
            f"| {name} | {t['n']} | {r['planned']} | {t['median_ms']:.1f} | {t['p99_ms']:.1f} | {t['max_ms']:.1f} | "
            f"{', '.join(f'{k} x{v}' for k, v in list(r['grasps'].items())[:4])} |"
        )
    return 0


def grasp_choice_bench(planner: PlacePlanner, pair_placements: dict[str, np.ndarray], per_case: int) -> dict:
    """Times of ``plan_with_any_grasp`` (wall clock, every plan or rejection) on the study
    placements (the area turned 0 and 90 degrees) and on placements the own grasp cannot make."""
    cases: dict[str, list[tuple[object, object, np.ndarray, np.ndarray]]] = {
        "study placements": [],
        "own grasp cannot": [],
    }
    for yaw in YAWS_DEG[:2]:
        for pair, placements in pair_placements.items():
            obj_name, area_name = pair.split(":")
            obj, area = get_shape(obj_name, "object"), get_shape(area_name, "area")
            T_base_area = make_pose(
                rot_z(np.radians(yaw)), [AREA_X_M.get(area_name, 0.55), 0.0, AREA_Z_M.get(area_name, 0.0)]
            )
            cases["study placements"] += [(obj, area, T_base_area, T) for T in placements[:per_case]]
    flat = get_shape("flat", "area")
    T_flat = make_pose(t=[0.6, 0.0, 0.03])
    for name, R, z in (("plate", np.eye(3), 0.0005), ("martini", rot_y(np.pi / 2), None), ("bowl", rot_x(np.pi), None)):
        obj = get_shape(name, "object")
        for yaw in np.radians(np.arange(0.0, 360.0, 30.0)):
            Rw = rot_z(yaw) @ R
            lo = (obj.surface.vertices @ Rw.T)[:, 2].min()
            T = make_pose(Rw, [0.0, 0.0, (z if z is not None else -lo + 0.0005)])
            cases["own grasp cannot"].append((obj, flat, T_flat, T))
    out = {}
    for label, items in cases.items():
        times, grasps, planned = [], Counter(), 0
        for obj, area, T_base_area, T in items:
            t0 = time.perf_counter()
            try:
                plan = plan_with_any_grasp(planner, VIPER_S850_READY_Q, T_base_area, area, obj, T)
                planned += 1
                grasps[plan.grasp_name] += 1
            except PlanningError:
                pass
            times.append(time.perf_counter() - t0)
        out[label] = {"time": _stats_ms(times), "planned": planned, "grasps": dict(grasps.most_common())}
    return out


if __name__ == "__main__":
    raise SystemExit(main())
