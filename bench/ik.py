"""Inverse kinematics of the Viper s850 with its gripper: solve time and success rate.

    .venv/bin/python bench/ik.py [--poses 10000] [--seed 0]

Reachable poses: ``T_base_tcp`` = forward kinematics (Pinocchio) of joint vectors drawn
uniformly within the joint limits (seeded). Each is solved by ``InverseKinematics.solve`` from
the ready configuration as the current joints; a success is a returned joint vector within the
limits whose tcp pose matches to 1e-6 m and 1e-5 rad. Also reported: how often the drawn joint
vector is among ``solve_all``'s solutions, the number of solutions, the vectorized closed form
alone (``closed_form_ik`` on all poses at once) and the time to reject unreachable poses (beyond
the arm's reach, which runs the damped-least-squares fallback). Times are wall clock
(``time.perf_counter``) of one process; medians and 99th percentiles. Writes
bench/results/ik.json and prints a Markdown table.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time
from pathlib import Path

import numpy as np

from placebot.geometry.transforms import make_pose, rot_x
from placebot.io.atomic import write_json_atomic
from placebot.motion.errors import UnreachableError
from placebot.motion.ik import InverseKinematics, closed_form_ik
from placebot.motion.robot_model import VIPER_S850_READY_Q, RobotModel

POS_TOL_M = 1e-6
ROT_TOL_RAD = 1e-5


def _matches(robot: RobotModel, q: np.ndarray, T: np.ndarray) -> bool:
    F = robot.fk(q, "tcp")
    R = F[:3, :3].T @ T[:3, :3]
    angle = math.acos(max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0)))
    return bool(np.linalg.norm(F[:3, 3] - T[:3, 3]) <= POS_TOL_M and angle <= ROT_TOL_RAD)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--poses", type=int, default=10_000, help="number of random reachable poses")
    ap.add_argument("--unreachable", type=int, default=50, help="number of unreachable poses to time")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    robot = RobotModel()
    ik = InverseKinematics(robot)
    L = robot.limits
    rng = np.random.default_rng(args.seed)
    Q = rng.uniform(L.lower, L.upper, size=(args.poses, 6))
    poses = np.stack([robot.fk(q, "tcp") for q in Q])

    for T in poses[:200]:  # warm-up
        ik.solve(T, VIPER_S850_READY_Q)
    times, ok, failures = [], 0, []
    for q, T in zip(Q, poses):
        t0 = time.perf_counter()
        try:
            sol = ik.solve(T, VIPER_S850_READY_Q)
        except UnreachableError as exc:
            times.append(time.perf_counter() - t0)
            failures.append({"q_rad": q.tolist(), "error": str(exc)})
            continue
        times.append(time.perf_counter() - t0)
        if L.contains(sol) and _matches(robot, sol, T):
            ok += 1
        else:
            failures.append({"q_rad": q.tolist(), "error": "solution does not match the pose"})
    t_ms = np.array(times) * 1e3

    recovered, n_solutions, all_times = 0, [], []
    for q, T in zip(Q, poses):
        t0 = time.perf_counter()
        sols = ik.solve_all(T, "tcp", q)
        all_times.append(time.perf_counter() - t0)
        n_solutions.append(len(sols))
        recovered += bool(np.abs(sols[0] - q).max() < 1e-6)
    all_ms = np.array(all_times) * 1e3

    T_tool0 = poses @ np.linalg.inv(robot.T_tool0_tcp)
    batch = []
    for _ in range(3):
        t0 = time.perf_counter()
        closed_form_ik(T_tool0)
        batch.append(time.perf_counter() - t0)

    far = []
    for i in range(args.unreachable):
        a = 2 * math.pi * i / max(args.unreachable, 1)
        T = make_pose(rot_x(math.pi), [1.3 * math.cos(a), 1.3 * math.sin(a), 0.3])
        t0 = time.perf_counter()
        try:
            ik.solve(T, VIPER_S850_READY_Q)
            raise RuntimeError(f"pose {T[:3, 3]} 1.3 m out was solved")
        except UnreachableError:
            far.append(time.perf_counter() - t0)
    far_ms = np.array(far) * 1e3

    result = {
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "poses": args.poses,
        "seed": args.seed,
        "solve_from_ready": {
            "median_ms": float(np.median(t_ms)),
            "p99_ms": float(np.percentile(t_ms, 99)),
            "max_ms": float(t_ms.max()),
            "mean_ms": float(t_ms.mean()),
            "success_rate": ok / args.poses,
            "failures": failures[:20],
            "n_failures": len(failures),
        },
        "solve_all_from_drawn_q": {
            "median_ms": float(np.median(all_ms)),
            "p99_ms": float(np.percentile(all_ms, 99)),
            "nearest_is_drawn_q_rate": recovered / args.poses,
            "solutions_mean": float(np.mean(n_solutions)),
            "solutions_max": int(np.max(n_solutions)),
        },
        "closed_form_batch_us_per_pose": float(min(batch) / args.poses * 1e6),
        "unreachable": {
            "poses": args.unreachable,
            "median_ms": float(np.median(far_ms)),
            "p99_ms": float(np.percentile(far_ms, 99)),
        },
    }
    out = Path(__file__).parent / "results"
    out.mkdir(exist_ok=True)
    write_json_atomic(out / "ik.json", result)
    s, a, u = result["solve_from_ready"], result["solve_all_from_drawn_q"], result["unreachable"]
    print(f"IK ({result['machine']}, {result['date']}), {args.poses} random reachable tcp poses, seed {args.seed}:\n")
    print("| what | median ms | p99 ms | other |")
    print("|---|---:|---:|---|")
    print(
        f"| solve, from the ready pose | {s['median_ms']:.3f} | {s['p99_ms']:.3f} | "
        f"success {100 * s['success_rate']:.2f} % ({s['n_failures']} failures), max {s['max_ms']:.2f} ms |"
    )
    print(
        f"| solve_all, from the drawn q | {a['median_ms']:.3f} | {a['p99_ms']:.3f} | "
        f"nearest = drawn q {100 * a['nearest_is_drawn_q_rate']:.2f} %, solutions mean {a['solutions_mean']:.1f}, "
        f"max {a['solutions_max']} |"
    )
    print(f"| closed_form_ik, all poses at once | {result['closed_form_batch_us_per_pose'] / 1e3:.4f} per pose | | |")
    print(
        f"| unreachable (1.3 m out), {u['poses']} poses | {u['median_ms']:.1f} | {u['p99_ms']:.1f} | "
        "UnreachableError after the fallback |"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
