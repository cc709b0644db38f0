"""What the camera sees: a frame through stereo, the base-frame cloud, the table, the segments
on it and each segment's completion, with the time each step took."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from placebot.devices.camera import StereoFrame
from placebot.perception.cloud import camera_points, in_workspace, to_base
from placebot.perception.completion import Completion, complete
from placebot.perception.config import PerceptionConfig
from placebot.perception.errors import NoPointsError
from placebot.perception.models import ModelCloud
from placebot.perception.segments import Segment, cluster, voxel_indices
from placebot.perception.stereo import StereoCalibration, disparity, rectify
from placebot.perception.table import TablePlane, above_table, fit_table


@dataclass(eq=False)
class Scene:
    """Every intermediate result, for the reply, ``placebot perce`` pictures and benchmarks.

    ``points`` (N,3, base frame) is the cloud in the workspace at ``voxel_m`` voxels, ``pixels``
    (N,2) their (row, column); ``kept`` indexes the points above the table, and each
    segment's ``cloud_indices`` index ``kept``."""

    left: np.ndarray
    disparity: np.ndarray
    points: np.ndarray
    pixels: np.ndarray
    kept: np.ndarray
    table: TablePlane
    segments: list[Segment]
    completions: dict[int, Completion] = field(default_factory=dict)
    timings_s: dict[str, float] = field(default_factory=dict)

    def segment_pixels(self, seg: Segment) -> np.ndarray:
        return self.pixels[self.kept[seg.cloud_indices]]


def see(
    frame: StereoFrame,
    T_base_camera: np.ndarray,
    cfg: PerceptionConfig,
    calibration: StereoCalibration | None = None,
) -> Scene:
    """Stereo, cloud, table and segments of ``frame`` (no completion yet)."""
    t = {}
    t0 = time.perf_counter()
    left, right, k = rectify(frame, calibration)
    d = disparity(left, right, cfg)
    t1 = time.perf_counter()
    t["stereo_s"] = t1 - t0
    pc, pix = camera_points(d, k, cfg)
    pts = to_base(pc, T_base_camera)
    keep = np.nonzero(in_workspace(pts, cfg))[0]
    keep = keep[voxel_indices(pts[keep], cfg.voxel_m)]
    pts, pix = pts[keep], pix[keep]
    if len(pts) == 0:
        raise NoPointsError("stereo gave no valid points in the workspace (is the camera covered, or the scene dark?)")
    table = fit_table(pts, cfg)
    ds = np.nonzero(above_table(pts, table, cfg))[0]
    segs = cluster(pts[ds], cfg)
    t["cloud_s"] = time.perf_counter() - t1
    return Scene(left, d, pts, pix, ds, table, segs, {}, t)


def complete_segment(
    scene: Scene,
    seg: Segment,
    families: tuple[str, ...],
    camera_m: np.ndarray,
    cfg: PerceptionConfig,
    priors: dict[str, np.ndarray] | None = None,
) -> Completion:
    """Complete one segment of ``scene`` (kept in ``scene.completions``)."""
    t0 = time.perf_counter()
    table_z = table_height(scene, seg.centroid)
    comp = complete(seg.points, families, table_z, camera_m, cfg, priors)
    scene.completions[seg.index] = comp
    scene.timings_s["complete_s"] = scene.timings_s.get("complete_s", 0.0) + time.perf_counter() - t0
    return comp


def table_height(scene: Scene, xy_m: np.ndarray) -> float:
    """The table's height [m] at ``xy_m`` (x, y)."""
    n = scene.table.normal
    return float(-(scene.table.d + n[:2] @ np.asarray(xy_m)[:2]) / n[2])


def region_segment(
    scene: Scene, T_base_prior: np.ndarray, model: ModelCloud, margin_m: float, cfg: PerceptionConfig
) -> Segment | None:
    """The points above the table inside the model's vertical cylinder at ``T_base_prior``
    grown by ``margin_m`` [m] sideways and 3 cm up (the area where it is expected), clusters
    too small to be part of it left out; None when nothing stands there."""
    c = T_base_prior[:3, :3] @ model.centre_m + T_base_prior[:3, 3]
    r = float(np.max(np.linalg.norm(model.points[:, :2] - model.centre_m[:2], axis=1))) + margin_m
    top = float(np.max(model.points @ T_base_prior[2, :3] + T_base_prior[2, 3])) + 0.03
    pts = scene.points[scene.kept]
    inside = np.nonzero((np.linalg.norm(pts[:, :2] - c[:2], axis=1) <= r) & (pts[:, 2] <= top))[0]
    parts = cluster(pts[inside], cfg)
    if not parts:
        return None
    idx = np.sort(np.concatenate([inside[p.cloud_indices] for p in parts]))
    return Segment(-1, pts[idx], idx)


def nearest_segment(scene: Scene, position_m: np.ndarray, max_distance_m: float) -> Segment | None:
    """The segment whose footprint centre is nearest ``position_m`` (x, y) within ``max_distance_m``."""
    best, best_d = None, max_distance_m
    for s in scene.segments:
        b = s.bounds
        c = 0.5 * (b[0] + b[1])
        dist = float(np.linalg.norm(c[:2] - np.asarray(position_m)[:2]))
        if dist <= best_d:
            best, best_d = s, dist
    return best


def scene_json(scene: Scene) -> dict[str, Any]:
    return {
        "points": int(len(scene.points)),
        "table": {"normal": scene.table.normal.round(5).tolist(), "d_m": round(scene.table.d, 5)},
        "segments": [
            {
                "index": s.index,
                "points": int(len(s.points)),
                "centroid_m": s.centroid.round(4).tolist(),
                **({"completion": scene.completions[s.index].to_json()} if s.index in scene.completions else {}),
            }
            for s in scene.segments
        ],
        "timings_s": {k: round(v, 4) for k, v in scene.timings_s.items()},
    }
