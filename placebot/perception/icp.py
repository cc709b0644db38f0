"""Point-to-plane ICP for an upright model: four degrees of freedom (x, y, z and the yaw about
the vertical), the model's z axis kept parallel to the table's normal. Pure numpy and a k-d
tree; a standing area or object gets no tilt it cannot have."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from placebot.geometry.transforms import invert, make_pose, rot_z


@dataclass(frozen=True)
class IcpResult:
    """``T_base_model`` (4,4) and the share of points matched within the last distance with
    their RMSE [m]."""

    T_base_model: np.ndarray
    fitness: float
    rmse_m: float


def icp_upright(
    points: np.ndarray,
    model_tree: cKDTree,
    model_normals: np.ndarray,
    T_base_model: np.ndarray,
    max_distance_m: float,
    iterations: int = 20,
) -> IcpResult:
    """Refine ``T_base_model`` (upright: its rotation a yaw) so that the base-frame ``points`` (N,3) lie on the model (its
    points in ``model_tree``, their unit normals (M,3), model frame), pairs farther than
    ``max_distance_m`` [m] left out."""
    T_mb = invert(T_base_model)
    d = np.full(len(points), np.inf)
    for _ in range(iterations):
        p = points @ T_mb[:3, :3].T + T_mb[:3, 3]
        d, j = model_tree.query(p, k=1, distance_upper_bound=max_distance_m)
        ok = np.isfinite(d)
        if ok.sum() < 6:
            break
        p, n = p[ok], model_normals[j[ok]]
        q = model_tree.data[j[ok]]
        A = np.stack([n[:, 1] * p[:, 0] - n[:, 0] * p[:, 1], n[:, 0], n[:, 1], n[:, 2]], axis=1)
        b = -np.einsum("ij,ij->i", n, p - q)
        x, *_ = np.linalg.lstsq(A, b, rcond=None)
        T_mb = make_pose(rot_z(float(x[0])), x[1:]) @ T_mb
        if abs(x[0]) < 1e-5 and np.linalg.norm(x[1:]) < 1e-5:
            break
    p = points @ T_mb[:3, :3].T + T_mb[:3, 3]
    d, _ = model_tree.query(p, k=1, distance_upper_bound=max_distance_m)
    ok = np.isfinite(d)
    fitness = float(ok.mean()) if len(points) else 0.0
    rmse = float(np.sqrt(np.mean(d[ok] ** 2))) if ok.any() else float("inf")
    T = invert(T_mb)
    yaw = float(np.arctan2(T[1, 0], T[0, 0]))  # an exact yaw, without the products' round-off
    return IcpResult(make_pose(rot_z(yaw), T[:3, 3]), fitness, rmse)
