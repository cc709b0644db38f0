"""Perception's goals (issue 11) on scenes rendered by the simulated Bumblebee2.

    .venv/bin/python bench/perception.py            # everything (tens of minutes on a loaded machine)
    .venv/bin/python bench/perception.py --quick    # one view per shape
    .venv/bin/python bench/perception.py --quick --only rack-1,flat

- **Stereo**: the share of the area's (object's) pixels with a valid disparity, the median
  absolute disparity error against the rendered depth [px], and the depth RMS of the table
  at 1 m [mm], textured and untextured (the control).
- **Completion**: every area and object of the database standing on the table, seen from
  three viewpoints (the third with its sizing parameter 8 % off the default), each segment
  classified among all areas (objects) and completed: the right-model rate, the pose errors
  (position [mm], yaw [deg], modulo the shape's symmetry about z), the parameter error [%].
  The region searched is the shape's footprint around its true pose grown by
  ``search_margin_m`` (the paper's "good initial guess").
- **Speed**: frame to completed model [s] (``locate_area`` with one model; classification
  among all models), beside the render time of the frame.

Results are printed as Markdown and saved to bench/results/perception.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from placebot.geometry.transforms import make_pose, rot_z
from placebot.perception.config import PerceptionConfig, camera_config, look_at
from placebot.perception.locate import locate_area
from placebot.perception.models import FIT_PARAMS, default_model
from placebot.perception.scene import complete_segment, region_segment, see
from placebot.perception.stereo import disparity
from placebot.shapes.registry import AREA_NAMES, OBJECT_NAMES, get_family
from sim_backend.camera_scene import still_scene

# Rotational symmetry about z of each shape (its pose's yaw error is taken modulo 360/n; 0: round).
SYMMETRY = {"plate": 0, "bowl": 0, "disc": 0, "martini": 0, "pen-holder": 0, "flat": 4, "stemware-holder": 2}
# Where an area stands (its frame's height: flat's frame is its top face, the hook's rod 0.3 m up).
HEIGHT_M = {"flat": 0.03, "hook": 0.3}
VIEWS = ((0.0, 1.0), (35.0, 0.9), (-30.0, 1.1))  # azimuth [deg] about the shape, distance [m]


def camera_for(target: np.ndarray, azimuth_deg: float, distance_m: float, elevation_deg: float = 40.0) -> dict:
    a, e = np.radians(azimuth_deg), np.radians(elevation_deg)
    eye = target + distance_m * np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    return {"T_base_camera": look_at(eye, target).tolist()}


def shape_with(name: str, factor: float):
    fam = get_family(name)
    p = fam.default_params()
    key = FIT_PARAMS[name]
    return fam.build(replace(p, **{key: getattr(p, key) * factor})), getattr(p, key) * factor


def pose_for(name: str, kind: str, shape, yaw_deg: float) -> np.ndarray:
    z = HEIGHT_M.get(name, 0.0) if kind == "area" else -float(shape.bounds[0, 2])
    return make_pose(rot_z(np.radians(yaw_deg)), [0.5, 0.0, z])


def yaw_error_deg(T: np.ndarray, T_true: np.ndarray, n: int) -> float:
    d = np.degrees(np.arctan2(T[1, 0], T[0, 0]) - np.arctan2(T_true[1, 0], T_true[0, 0]))
    if n == 0:
        return 0.0
    period = 360.0 / n
    return float(abs((d + period / 2) % period - period / 2))


def stereo_goals() -> list[dict]:
    rows = []
    cfg = PerceptionConfig()
    rack = get_family("rack-1").build()
    T = pose_for("rack-1", "area", rack, 15.0)
    for textured in (True, False):
        cam = camera_config({**camera_for(np.array([0.5, 0.0, 0.05]), 10.0, 1.0), "sim": {"textured": textured}})
        scene = still_scene([("area", rack, T)])
        cap = scene.render(cam)
        d = disparity(cap.frame.left, cap.frame.right, cfg)
        k = cap.frame.intrinsics
        truth = k.fx * k.baseline_m / cap.depth_m
        row: dict = {"textured": textured}
        for label, mask in (("area", scene.mask(cap, "area")), ("table", scene.mask(cap, "table"))):
            ok = mask & np.isfinite(d)
            row[f"{label}_valid"] = float(ok.sum() / max(1, mask.sum()))
            row[f"{label}_median_err_px"] = float(np.median(np.abs(d[ok] - truth[ok]))) if ok.any() else None
        at1 = scene.mask(cap, "table") & np.isfinite(d) & (np.abs(cap.depth_m - 1.0) < 0.05)
        z = k.fx * k.baseline_m / d[at1]
        row["depth_rms_1m_mm"] = float(1000 * np.sqrt(np.mean((z - cap.depth_m[at1]) ** 2))) if at1.any() else None
        row["depth_pixels_1m"] = int(at1.sum())
        rows.append(row)
        scene.close()
    return rows


def completion_goals(quick: bool, only: tuple[str, ...] = ()) -> list[dict]:
    cfg = PerceptionConfig()
    rows = []
    jobs = [(n, "area") for n in AREA_NAMES] + [(n, "object") for n in OBJECT_NAMES]
    jobs = [j for j in jobs if not only or j[0] in only]
    views = VIEWS[:1] if quick else VIEWS
    for name, kind in tqdm(jobs, desc="shapes"):
        families = AREA_NAMES if kind == "area" else OBJECT_NAMES
        for i, (az, dist) in enumerate(views):
            factor = 1.08 if i == 2 else 1.0
            shape, true_param = shape_with(name, factor)
            T_true = pose_for(name, kind, shape, 20.0 * i - 10.0)
            target = T_true[:3, 3] + np.array([0.0, 0.0, 0.05])
            cam = camera_config(camera_for(target, az, dist if kind == "area" else 0.7 * dist))
            scene = still_scene([("shape", shape, T_true)])
            t0 = time.perf_counter()
            cap = scene.render(cam)
            render_s = time.perf_counter() - t0
            scene.close()
            t1 = time.perf_counter()
            s = see(cap.frame, cam.pose(), cfg)
            seg = region_segment(s, T_true, default_model(name, cfg.model_points, cfg.seed), cfg.search_margin_m, cfg)
            row = {"shape": name, "kind": kind, "view": i, "param_factor": factor, "render_s": render_s}
            if seg is None:
                rows.append(row | {"model": None, "reason": "no segment"})
                continue
            comp = complete_segment(s, seg, families, cam.pose()[:3, 3], cfg)
            row["classify_s"] = time.perf_counter() - t1
            best = comp.best or max(comp.fits, key=lambda f: f.score)
            T = best.T_base_model
            row |= {
                "model": comp.best.model.family if comp.best else "unknown",
                "closest": best.model.family,
                "fitness": best.fitness,
                "rmse_mm": 1000 * best.rmse_m,
                "coverage": best.coverage,
                "position_err_mm": float(1000 * np.linalg.norm(T[:3, 3] - T_true[:3, 3])),
                "yaw_err_deg": yaw_error_deg(T, T_true, SYMMETRY.get(name, 1)),
            }
            if best.model.family == name:
                fitted = best.model.params[FIT_PARAMS[name]]
                row["param_err_pct"] = float(100 * abs(fitted - true_param) / true_param)
            t2 = time.perf_counter()
            if kind == "area":
                try:
                    locate_area(cap.frame, name, T_true, cam, cfg.model_copy(update={"fit_parameters": False}))
                    row["locate_s"] = time.perf_counter() - t2
                except Exception as exc:  # recorded, not hidden
                    row["locate_error"] = str(exc)
            rows.append(row)
    return rows


def summary(rows: list[dict]) -> dict:
    out = {}
    for kind in ("area", "object"):
        r = [x for x in rows if x["kind"] == kind]
        right = [x for x in r if x.get("model") == x["shape"]]
        pos = [x["position_err_mm"] for x in right]
        yaw = [x["yaw_err_deg"] for x in right]
        par = [x["param_err_pct"] for x in right if "param_err_pct" in x]
        lim_deg = 3.0 if kind == "area" else 10.0
        out[kind] = {
            "views": len(r),
            "right_model": len(right),
            "pose_ok": sum(1 for x in right if x["position_err_mm"] <= 10 and x["yaw_err_deg"] <= lim_deg),
            "median_position_err_mm": float(np.median(pos)) if pos else None,
            "median_yaw_err_deg": float(np.median(yaw)) if yaw else None,
            "params_within_10pct": sum(1 for p in par if p <= 10.0),
            "params_checked": len(par),
            "median_classify_s": float(np.median([x["classify_s"] for x in r if "classify_s" in x])) if r else None,
            "median_locate_s": (
                float(np.median([x["locate_s"] for x in r if "locate_s" in x]))
                if any("locate_s" in x for x in r)
                else None
            ),
            "median_render_s": float(np.median([x["render_s"] for x in r])) if r else None,
        }
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one view per shape")
    ap.add_argument("--only", default="", help="comma-separated shape names (default: all 15)")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "perception.json"))
    a = ap.parse_args(argv)
    t0 = time.time()
    stereo = stereo_goals()
    rows = completion_goals(a.quick, tuple(x for x in a.only.split(",") if x))
    res = {
        "machine": f"{platform.node()} {platform.processor() or platform.machine()}, {os.cpu_count()} cores",
        "load_average": os.getloadavg(),
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "command": " ".join(["bench/perception.py"] + (argv if argv is not None else sys.argv[1:])),
        "wall_s": time.time() - t0,
        "stereo": stereo,
        "summary": summary(rows),
        "views": rows,
    }
    Path(a.out).write_text(json.dumps(res, indent=1))
    print(json.dumps({k: res[k] for k in ("machine", "date", "load_average", "stereo", "summary")}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
