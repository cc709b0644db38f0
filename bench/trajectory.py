"""Trajectory computation speed: Ruckig joint moves and timed 10 cm Cartesian lines.

    .venv/bin/python bench/trajectory.py [--pairs 1000] [--repeats 20] [--no-save]

1. Joint moves: ``--pairs`` random start/goal pairs (seed 0) drawn uniformly within the Viper
   s850's position limits (0.05 rad inside them), default MotionLimits (500 Hz).
   Timed per pair (wall clock, ``time.perf_counter_ns``; median and p99):
   - ``ruckig``: the bare ``Ruckig.calculate`` call (input prepared beforehand);
   - ``joint_trajectory(verify=False)``: input checks, Ruckig, the numpy phase form;
   - ``joint_trajectory``: the same plus sampling at 500 Hz and checking every sample.
2. Cartesian lines: a 10 cm line from the flange (``tool0``) pointing down at (0.55, 0.10,
   0.30) m, down by 10 cm while turning 20 degrees, and sideways by 10 cm, with placebot's
   inverse kinematics (:class:`placebot.motion.ik.InverseKinematics`, the solution nearest the
   previous sample) on the URDF model (:class:`placebot.motion.robot_model.RobotModel`), step
   2 mm, checked against the line with the model's forward kinematics. ``--repeats`` runs each; the time is
   split into IK, the path timing search, and the rest. Also the motion's duration, that of
   the joint-space move between the same two configurations, and the peak fraction of each
   limit used.

Writes bench/results/trajectory.json (unless ``--no-save``) and prints Markdown tables.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np
import ruckig
from cartesian_trajectory import cartesian_trajectory  # bench/cartesian_trajectory.py (this directory)
from ruckig import DurationDiscretization, InputParameter, Result, Ruckig
from ruckig import Trajectory as RuckigTrajectory

from placebot.geometry.transforms import make_pose, rot_x, rot_z
from placebot.io.atomic import write_json_atomic
from placebot.motion.ik import InverseKinematics
from placebot.motion.limits_config import MotionLimits
from placebot.motion.robot_model import RobotModel
from placebot.motion.trajectory import joint_trajectory, time_path


class _Viper:
    """The arm model, its IK on the flange frame and the lines' poses."""

    def __init__(self) -> None:
        self.robot = RobotModel()
        self.ik = InverseKinematics(self.robot)
        self.Q_MIN, self.Q_MAX = self.robot.limits.lower, self.robot.limits.upper
        self.T_ABOVE = make_pose(rot_x(np.pi), [0.55, 0.10, 0.30])  # flange pointing down, 30 cm up
        self.Q_ABOVE = self.ik.solve(self.T_ABOVE, np.radians([10.0, -60.0, 160.0, 5.0, 40.0, 0.0]), frame="tool0")
        self.T_BELOW = make_pose(rot_z(np.radians(20.0)) @ rot_x(np.pi), [0.55, 0.10, 0.20])  # down 10 cm, turned
        self.T_SIDE = make_pose(rot_x(np.pi), [0.55, 0.20, 0.30])  # 10 cm sideways

    def ik_near(self, T_base_tool0: np.ndarray, q_near: np.ndarray) -> np.ndarray:
        return self.ik.solve(T_base_tool0, q_near, frame="tool0")

    def fk(self, q: np.ndarray) -> np.ndarray:
        return self.robot.fk(q, "tool0")

    @staticmethod
    def deviation_from_segment_m(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Distances [m] of points p (K,3) from the segment a-b."""
        ab = b - a
        s = np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)
        return np.linalg.norm(p - (a + s[:, None] * ab), axis=1)


viper = _Viper()


def _stats_us(ns: list[int]) -> dict[str, float]:
    a = np.asarray(ns, dtype=float) / 1e3
    return {"median_us": float(np.median(a)), "p99_us": float(np.percentile(a, 99)), "max_us": float(a.max())}


def bench_joint(pairs: int, limits: MotionLimits) -> dict:
    rng = np.random.default_rng(0)
    starts = rng.uniform(viper.Q_MIN + 0.05, viper.Q_MAX - 0.05, size=(pairs, 6))
    goals = rng.uniform(viper.Q_MIN + 0.05, viper.Q_MAX - 0.05, size=(pairs, 6))
    v, a, j = limits.velocity(), limits.acceleration(), limits.jerk()
    otg, out = Ruckig(6, limits.period_s), RuckigTrajectory(6)
    raw, bare, full, durations = [], [], [], []
    for q0, q1 in zip(starts, goals):
        inp = InputParameter(6)
        inp.current_position, inp.target_position = q0.tolist(), q1.tolist()
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = v.tolist(), a.tolist(), j.tolist()
        inp.duration_discretization = DurationDiscretization.Discrete
        t0 = time.perf_counter_ns()
        res = otg.calculate(inp, out)
        raw.append(time.perf_counter_ns() - t0)
        assert res == Result.Working, res
        t0 = time.perf_counter_ns()
        joint_trajectory(q0, q1, limits, q_min=viper.Q_MIN, q_max=viper.Q_MAX, verify=False)
        bare.append(time.perf_counter_ns() - t0)
        t0 = time.perf_counter_ns()
        traj = joint_trajectory(q0, q1, limits, q_min=viper.Q_MIN, q_max=viper.Q_MAX)
        full.append(time.perf_counter_ns() - t0)
        durations.append(traj.duration_s)
    d = np.asarray(durations)
    return {
        "pairs": pairs,
        "ruckig_calculate": _stats_us(raw),
        "joint_trajectory_unverified": _stats_us(bare),
        "joint_trajectory": _stats_us(full),
        "motion_duration_s": {"median": float(np.median(d)), "min": float(d.min()), "max": float(d.max())},
    }


def bench_line(name: str, T_goal: np.ndarray, repeats: int, limits: MotionLimits) -> dict:
    ik_ns = [0]

    def timed_ik(T, q_near):
        t0 = time.perf_counter_ns()
        q = viper.ik_near(T, q_near)
        ik_ns[0] += time.perf_counter_ns() - t0
        return q

    total, ik, timing = [], [], []
    for _ in range(repeats):
        ik_ns[0] = 0
        t0 = time.perf_counter_ns()
        traj = cartesian_trajectory(
            viper.T_ABOVE, T_goal, timed_ik, viper.Q_ABOVE, limits, q_min=viper.Q_MIN, q_max=viper.Q_MAX, fk_fn=viper.fk
        )
        total.append(time.perf_counter_ns() - t0)
        ik.append(ik_ns[0])
        t0 = time.perf_counter_ns()
        time_path(traj.path, limits)
        timing.append(time.perf_counter_ns() - t0)
    s = traj.sample(limits.rate_hz)
    direct = joint_trajectory(viper.Q_ABOVE, s.q[-1], limits)
    T = np.stack([viper.fk(q) for q in s.q])
    dev = viper.deviation_from_segment_m(T[:, :3, 3], viper.T_ABOVE[:3, 3], T_goal[:3, 3])
    peak = {
        k: float((np.abs(x) / lim).max())
        for k, x, lim in (
            ("velocity", s.qd, limits.velocity()),
            ("acceleration", s.qdd, limits.acceleration()),
            ("jerk", s.qddd, limits.jerk()),
        )
    }
    return {
        "line": name,
        "length_m": float(np.linalg.norm(T_goal[:3, 3] - viper.T_ABOVE[:3, 3])),
        "ik_samples": len(traj.path.samples),
        "repeats": repeats,
        "total": _stats_us(total),
        "ik": _stats_us(ik),
        "path_timing": _stats_us(timing),
        "motion_duration_s": traj.duration_s,
        "joint_space_duration_s": direct.duration_s,
        "max_deviation_m": float(dev.max()),
        "peak_fraction_of_limit": peak,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pairs", type=int, default=1000, help="random joint start/goal pairs")
    ap.add_argument("--repeats", type=int, default=20, help="runs of each Cartesian line")
    ap.add_argument("--no-save", action="store_true", help="do not write bench/results/trajectory.json")
    args = ap.parse_args()
    limits = MotionLimits()
    joint = bench_joint(args.pairs, limits)
    lines = [
        bench_line(n, T, args.repeats, limits)
        for n, T in (("down 10 cm, turn 20 deg", viper.T_BELOW), ("sideways 10 cm", viper.T_SIDE))
    ]
    result = {
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "ruckig": ruckig.__version__,
        "rate_hz": limits.rate_hz,
        "joint": joint,
        "cartesian": lines,
    }
    if not args.no_save:
        out = Path(__file__).parent / "results"
        out.mkdir(exist_ok=True)
        write_json_atomic(out / "trajectory.json", result)
    print(f"Trajectories ({result['machine']}, Ruckig {result['ruckig']}, {result['date']}), wall clock:\n")
    print(
        f"Joint moves, {joint['pairs']} random pairs (motion {joint['motion_duration_s']['min']:.2f}-"
        f"{joint['motion_duration_s']['max']:.2f} s, median {joint['motion_duration_s']['median']:.2f} s):\n"
    )
    print("| step | median us | p99 us |")
    print("|---|---:|---:|")
    for key, label in (
        ("ruckig_calculate", "Ruckig.calculate"),
        ("joint_trajectory_unverified", "joint_trajectory(verify=False)"),
        ("joint_trajectory", "joint_trajectory (with the 500 Hz check)"),
    ):
        print(f"| {label} | {joint[key]['median_us']:.1f} | {joint[key]['p99_us']:.1f} |")
    print("\nCartesian lines (median of the runs; ms):\n")
    print(
        "| line | IK samples | total ms | IK ms | path timing ms | motion s | joint-space s | max deviation mm | peak v / a / j |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---|")
    for r in lines:
        p = r["peak_fraction_of_limit"]
        print(
            f"| {r['line']} | {r['ik_samples']} | {r['total']['median_us'] / 1e3:.1f} | {r['ik']['median_us'] / 1e3:.1f} | "
            f"{r['path_timing']['median_us'] / 1e3:.1f} | {r['motion_duration_s']:.3f} | {r['joint_space_duration_s']:.3f} | "
            f"{r['max_deviation_m'] * 1e3:.1e} | {p['velocity']:.2f} / {p['acceleration']:.2f} / {p['jerk']:.2f} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
