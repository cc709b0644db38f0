"""3D points from disparity: Z = f B / d, in the camera's optical frame, then the base frame."""

from __future__ import annotations

import numpy as np

from placebot.devices.camera import StereoIntrinsics
from placebot.perception.config import PerceptionConfig


def camera_points(disp: np.ndarray, k: StereoIntrinsics, cfg: PerceptionConfig) -> tuple[np.ndarray, np.ndarray]:
    """Points (N,3) [m] in the left optical frame of the valid disparities of ``disp`` (H,W)
    [px] within ``min_depth_m .. max_depth_m``, and their pixels (N,2) as (row, column)."""
    valid = np.isfinite(disp)
    v, u = np.nonzero(valid)
    z = k.fx * k.baseline_m / disp[v, u].astype(np.float64)
    keep = (z >= cfg.min_depth_m) & (z <= cfg.max_depth_m)
    v, u, z = v[keep], u[keep], z[keep]
    pts = np.stack([(u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z], axis=1)
    return pts, np.stack([v, u], axis=1)


def to_base(points_cam: np.ndarray, T_base_camera: np.ndarray) -> np.ndarray:
    """Optical-frame points (N,3) in the base frame [m]."""
    return points_cam @ T_base_camera[:3, :3].T + T_base_camera[:3, 3]


def in_workspace(points: np.ndarray, cfg: PerceptionConfig) -> np.ndarray:
    """Mask (N,) of base-frame points inside the configured workspace box."""
    lo, hi = np.asarray(cfg.workspace_min_m), np.asarray(cfg.workspace_max_m)
    return np.all((points >= lo) & (points <= hi), axis=1)
