"""Calibration accuracy on simulated views with known truth, and the sim cell's whole run.

    .venv/bin/python bench/calibration.py             # stereo and hand-eye accuracy (a few minutes)
    .venv/bin/python bench/calibration.py --cell      # plus a whole run: placebot sim + placebot calibrate hand-eye

- **stereo**: 20 views of the ChArUco board rendered by ray casting (calibration/synthetic.py)
  through two cameras with the sim camera's focal length, a little distortion, a 120 mm
  baseline and 1 grey level of noise: RMS [px], baseline and focal errors against the truth.
- **hand-eye**: the simulated cell holds the board (sim_backend/calibration_board.py); the
  simulated Bumblebee2 renders it (its sensor noise, 1.5 grey levels) at 20 generated poses;
  the arm's reported joints get a seeded N(0, 2e-5 rad) encoder noise; T_base_camera's error
  against the configured one [mm, deg].
- **cell**: the wall time of ``placebot calibrate hand-eye --poses 15`` against ``placebot sim``
  (realtime factor 0) over Zenoh on loopback.

Goals (issue 13): RMS <= 0.3 px, baseline within 0.5 mm of 120 mm, focal within 0.5 %;
T_base_camera within 1 mm and 0.2 deg from >= 15 poses; a whole run <= 3 min.
Results are printed as Markdown and saved to bench/results/calibration.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np

from calibration.synthetic import BoardRenderer, PinholeCamera, random_board_poses
from placebot.calibration.board import BoardSpec
from placebot.calibration.detection import BoardDetector
from placebot.calibration.hand_eye import refine_eye_to_hand
from placebot.calibration.held_board import BOARD_OBJECT, BoardMount
from placebot.calibration.poses import PoseGoals, diverse, reachable_poses
from placebot.calibration.stereo_views import StereoPair, stereo_from_pairs
from placebot.geometry.transforms import make_pose, rotation_angle
from placebot.motion.collision.scene import CollisionScene
from placebot.motion.robot_model import VIPER_S850_READY_Q, RobotModel
from placebot.perception.config import CameraConfig
from placebot.physics._pybullet import pb
from placebot.shapes.registry import get_shape
from sim_backend.camera_node import painted_bodies
from sim_backend.cell import SimCell
from sim_backend.config import SimConfig
from sim_backend.stereo_camera import render_stereo, whiten

T_BASE_AREA = make_pose(t=[0.5, 0.0, 0.03])


def bench_stereo(views: int, seed: int) -> dict:
    cfg = CameraConfig()
    f = cfg.fx_px
    K = np.array([[f, 0.0, cfg.cx_px], [0.0, f, cfg.cy_px], [0.0, 0.0, 1.0]])
    D = np.array([-0.03, 0.01, 0.0, 0.0, 0.0])
    cam = PinholeCamera(K, D, (cfg.width_px, cfg.height_px))
    T_right_left = make_pose(t=[-0.12, 0.0, 0.0])
    board = BoardSpec()
    r = BoardRenderer(board)
    t0 = time.perf_counter()
    pairs = []
    for i, T in enumerate(random_board_poses(cam, board, views, seed, distance_m=(0.45, 0.85))):
        left = r.render(cam, T, noise_std=1.0, seed=2 * i)
        right = r.render(cam, T_right_left @ T, noise_std=1.0, seed=2 * i + 1)
        pairs.append(StereoPair(f"v{i}", left, right))
    t_render = time.perf_counter() - t0
    t0 = time.perf_counter()
    run = stereo_from_pairs(pairs, board)
    cal = run.calibration
    return {
        "views": views,
        "kept": run.kept,
        "rms_px": cal.rms_px,
        "baseline_error_mm": abs(cal.baseline_m - 0.12) * 1e3,
        "focal_error_pct": 100 * max(abs(cal.left.K[0, 0] / f - 1), abs(cal.right.K[0, 0] / f - 1)),
        "render_s": t_render,
        "calibrate_s": time.perf_counter() - t0,
    }


def bench_hand_eye(poses: int, seed: int, joint_noise_rad: float) -> dict:
    cfg = CameraConfig()
    K = np.array([[cfg.fx_px, 0.0, cfg.cx_px], [0.0, cfg.fx_px, cfg.cy_px], [0.0, 0.0, 1.0]])
    mount, robot = BoardMount(), RobotModel()
    area = get_shape("flat", "area")
    scene = CollisionScene(robot, area, mount.shape())
    scene.set_area_pose(T_BASE_AREA)
    scene.set_grasp(mount.T_board_tcp(), mount.thickness_m)
    t0 = time.perf_counter()
    found = reachable_poses(robot, scene, cfg.pose(), K, (648, 488), mount, VIPER_S850_READY_Q, PoseGoals(seed=seed))
    chosen = diverse(found, poses)
    t_plan = time.perf_counter() - t0
    cell = SimCell(SimConfig(object=BOARD_OBJECT, area="flat"), mount.shape(), area, T_BASE_AREA)
    rng = np.random.default_rng(seed)
    A, dets, t_render = [], [], 0.0
    try:
        whiten(cell.client_id)
        paint = painted_bodies(cell)
        detector = BoardDetector(mount.board)
        for i, p in enumerate(chosen):
            for j, q in zip(cell._arm, p.q):
                pb.resetJointState(cell.robot, j, float(q), 0.0, physicsClientId=cell.client_id)
            cell.world.set_pose(cell.object_body, cell.T_base_tcp() @ mount.T_tool_board())
            t1 = time.perf_counter()
            frame = render_stereo(cell.client_id, cfg, 0.0, i, paint).frame
            t_render += time.perf_counter() - t1
            det = detector.detect(frame.left)
            if det.count >= 8:
                A.append(robot.fk(p.q + rng.normal(0.0, joint_noise_rad, 6), "tcp"))
                dets.append(det)
    finally:
        cell.close()
    t0 = time.perf_counter()
    res = refine_eye_to_hand([str(i) for i in range(len(A))], A, dets, K, np.zeros(5))
    T = cfg.pose()
    return {
        "poses": len(A),
        "joint_noise_rad": joint_noise_rad,
        "sensor_noise_grey": cfg.sim.noise_std,
        "translation_error_mm": 1e3 * float(np.linalg.norm(res.T_base_camera[:3, 3] - T[:3, 3])),
        "rotation_error_deg": float(np.rad2deg(rotation_angle(res.T_base_camera[:3, :3], T[:3, :3]))),
        "rms_px": res.rms_px,
        "plan_s": t_plan,
        "render_s": t_render,
        "solve_s": time.perf_counter() - t0,
    }


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def bench_cell(poses: int) -> dict:
    exe = str(ROOT / ".venv" / "bin" / "placebot")
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "cell.toml"
        cfg.write_text(
            '[sim]\nobject = "calibration-board"\narea = "flat"\nrealtime_factor = 0.0\n\n[camera.sim]\nstream_rate_hz = 0.0\n'
        )
        ep = f"tcp/127.0.0.1:{free_port()}"
        sim = subprocess.Popen([exe, "sim", "--config", str(cfg), "--listen", ep], stderr=subprocess.PIPE, text=True)
        try:
            for line in sim.stderr:  # wait until the cell is ready
                if "simulated cell ready" in line:
                    break
            t0 = time.perf_counter()
            out = subprocess.run(
                [exe, "calibrate", "hand-eye", "--config", str(cfg), "--connect", ep, "--poses", str(poses),
                 "--out", str(Path(tmp) / "out")],
                capture_output=True, text=True, check=False,
            )  # fmt: skip
            wall = time.perf_counter() - t0
            report = json.loads((Path(tmp) / "out" / "hand_eye.json").read_text()) if out.returncode == 0 else {}
        finally:
            sim.terminate()
            sim.wait(30)
    if out.returncode != 0:
        return {"wall_s": wall, "error": out.stderr.strip().splitlines()[-1]}
    T = np.array(report["T_base_camera"])
    T0 = CameraConfig().pose()
    return {
        "wall_s": wall,
        "poses": len(report["poses"]),
        "translation_error_mm": 1e3 * float(np.linalg.norm(T[:3, 3] - T0[:3, 3])),
        "rotation_error_deg": float(np.rad2deg(rotation_angle(T[:3, :3], T0[:3, :3]))),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cell", action="store_true", help="also time a whole run in the simulated cell")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    out = {
        "machine": f"{platform.node()} {platform.machine()}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}",
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "stereo": bench_stereo(20, args.seed),
        "hand_eye": bench_hand_eye(20, args.seed, 2e-5),
    }
    if args.cell:
        out["cell"] = bench_cell(15)
    s, h = out["stereo"], out["hand_eye"]
    print(f"{out['machine']}, {out['date']}\n")
    print("| measure | result | goal |\n|---|---:|---:|")
    print(f"| stereo RMS ({s['kept']} of {s['views']} views) | {s['rms_px']:.3f} px | <= 0.3 px |")
    print(f"| baseline error | {s['baseline_error_mm']:.3f} mm | <= 0.5 mm |")
    print(f"| focal error | {s['focal_error_pct']:.3f} % | <= 0.5 % |")
    print(f"| T_base_camera translation ({h['poses']} poses) | {h['translation_error_mm']:.3f} mm | <= 1 mm |")
    print(f"| T_base_camera rotation | {h['rotation_error_deg']:.4f} deg | <= 0.2 deg |")
    if "cell" in out:
        c = out["cell"]
        print(f"| whole run in the sim cell | {c['wall_s']:.0f} s | <= 180 s |")
    res = ROOT / "bench" / "results"
    res.mkdir(exist_ok=True)
    (res / "calibration.json").write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
