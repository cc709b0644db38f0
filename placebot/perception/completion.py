"""Model completion (paper, "Perception"): a segment is registered against the database's
parameterized models and the best-fitting model stands in for its whole geometry.

For each family: a multi-start registration (the model upright on the table at
``yaw_starts`` yaws, its footprint over the segment's; or given initial poses), each start
refined by an upright point-to-plane ICP (:mod:`placebot.perception.icp`), coarse then fine; then the family's sizing parameter
is fitted (:data:`placebot.perception.models.FIT_PARAMS`) from the best pose. A model is
judged by its ``fitness`` (the segment's points within ``fit_distance_m`` of it), its
``rmse_m`` over those, and its ``coverage`` (the model's points visible from the camera that
were seen); the best model is the one with the largest fitness x coverage. A segment whose
best model misses ``min_fitness``, ``min_coverage`` or ``max_rmse_m`` is unknown: it is never
forced onto the nearest model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import open3d as o3d
from scipy.spatial import cKDTree

from placebot.geometry.transforms import invert, make_pose, rot_z
from placebot.perception.config import PerceptionConfig
from placebot.perception.icp import icp_upright
from placebot.perception.models import ModelCloud, default_model, variants
from placebot.perception.segments import voxel_indices

COARSE_VOXEL_M = 0.01
ON_TABLE_M = 0.03
"""A segment whose lowest point is within this of the table stands on it [m]."""


@dataclass(frozen=True, eq=False)
class Fit:
    """One model registered to a segment: ``T_base_model`` (4,4), the scores."""

    model: ModelCloud
    T_base_model: np.ndarray
    fitness: float
    rmse_m: float
    coverage: float

    @property
    def score(self) -> float:
        return self.fitness * self.coverage

    def to_json(self) -> dict[str, Any]:
        return {
            "model": self.model.family,
            "params": self.model.params,
            "fitness": round(self.fitness, 4),
            "rmse_m": round(self.rmse_m, 5),
            "coverage": round(self.coverage, 4),
        }


@dataclass(frozen=True, eq=False)
class Completion:
    """The outcome for one segment: ``best`` (None when unknown), why, and every family's fit."""

    best: Fit | None
    reason: str
    fits: list[Fit] = field(default_factory=list)

    @property
    def known(self) -> bool:
        return self.best is not None

    def to_json(self) -> dict[str, Any]:
        top = self.best or (max(self.fits, key=lambda f: f.score) if self.fits else None)
        out: dict[str, Any] = {"model": self.best.model.family if self.best else "unknown", "reason": self.reason}
        if top is not None:
            out |= {k: v for k, v in top.to_json().items() if k != "model"}
            out["T_base_model"] = np.round(top.T_base_model, 6).tolist()
            if self.best is None:
                out["closest"] = top.model.family
        out["candidates"] = [f.to_json() for f in sorted(self.fits, key=lambda f: -f.score)]
        return out


def upright_starts(points: np.ndarray, model: ModelCloud, table_z: float, yaw_starts: int) -> list[np.ndarray]:
    """``T_base_model`` starts: the model upright at ``yaw_starts`` yaws, its footprint centre
    over the segment's, standing on the table (or at the segment's height when it floats)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    c = 0.5 * (lo + hi)
    mc = model.centre_m
    out = []
    for yaw in np.arange(yaw_starts) * (2 * np.pi / yaw_starts):
        R = rot_z(yaw)
        t = c - R @ mc
        t[2] = table_z - model.bottom_z_m if lo[2] - table_z < ON_TABLE_M else c[2] - mc[2]
        out.append(make_pose(R, t))
    return out


def coverage(model_base: np.ndarray, seen: cKDTree, camera_m: np.ndarray, dist: float) -> float:
    """Fraction of the model's points (N,3, base frame) visible from ``camera_m`` (hidden
    point removal, Open3D) that have a seen point within ``dist`` [m]."""
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(model_base))
    radius = 100.0 * float(np.linalg.norm(model_base.mean(axis=0) - camera_m))
    try:
        _, visible = pc.hidden_point_removal(camera_m.tolist(), radius)
    except RuntimeError:  # a degenerate hull (a flat model seen edge-on)
        visible = list(range(len(model_base)))
    vis = np.asarray(visible, dtype=int)
    if len(vis) == 0:
        return 0.0
    d, _ = seen.query(model_base[vis], k=1, distance_upper_bound=dist)
    return float(np.mean(np.isfinite(d)))


def evaluate(
    points: np.ndarray, seen: cKDTree, model: ModelCloud, T: np.ndarray, camera_m: np.ndarray, cfg: PerceptionConfig
) -> Fit:
    """The scores of ``model`` at ``T`` (``T_base_model``) for the segment ``points``."""
    T_mb = invert(T)
    d, _ = model.tree.query(points @ T_mb[:3, :3].T + T_mb[:3, 3], k=1, distance_upper_bound=cfg.fit_distance_m)
    inl = np.isfinite(d)
    fitness = float(inl.mean()) if len(points) else 0.0
    rmse = float(np.sqrt(np.mean(d[inl] ** 2))) if inl.any() else float("inf")
    mp = model.points @ T[:3, :3].T + T[:3, 3]
    return Fit(model, T, fitness, rmse, coverage(mp, seen, camera_m, 1.5 * cfg.fit_distance_m))


def register(
    points: np.ndarray,
    model: ModelCloud,
    starts: list[np.ndarray],
    camera_m: np.ndarray,
    cfg: PerceptionConfig,
    seen: cKDTree | None = None,
) -> Fit:
    """The best of ``starts`` (upright ``T_base_model``): each refined by a coarse upright ICP
    (every fourth model point, the segment at 1 cm voxels, 3x the fit distance), the best two
    by a fine one (every point, the fit distance), judged by :func:`evaluate`."""
    seen = seen if seen is not None else cKDTree(points)
    coarse_pts = points[voxel_indices(points, COARSE_VOXEL_M)]
    cm = model.coarse
    results = [icp_upright(coarse_pts, cm.tree, cm.normals, T0, 3.0 * cfg.fit_distance_m, 15) for T0 in starts]
    order = sorted(range(len(results)), key=lambda i: (-results[i].fitness, results[i].rmse_m, i))
    best: Fit | None = None
    for i in order[:2]:
        r = icp_upright(points, model.tree, model.normals, results[i].T_base_model, 1.5 * cfg.fit_distance_m, 20)
        r = icp_upright(points, model.tree, model.normals, r.T_base_model, cfg.fit_distance_m, 10)
        fit = evaluate(points, seen, model, r.T_base_model, camera_m, cfg)
        if best is None or fit.score > best.score:
            best = fit
    assert best is not None
    return best


def fit_parameters(points: np.ndarray, fit: Fit, camera_m: np.ndarray, cfg: PerceptionConfig, seen: cKDTree) -> Fit:
    """The family's sizing parameter fitted: each variant refined from ``fit``'s pose."""
    best = fit
    for m in variants(fit.model.family, cfg.model_points, cfg.seed):
        f = register(points, m, [fit.T_base_model], camera_m, cfg, seen)
        if (f.rmse_m, -f.score) < (best.rmse_m, -best.score) and f.score >= 0.98 * best.score:
            best = f
    return best


def complete(
    points: np.ndarray,
    families: tuple[str, ...],
    table_z: float,
    camera_m: np.ndarray,
    cfg: PerceptionConfig,
    priors: dict[str, np.ndarray] | None = None,
) -> Completion:
    """Complete the segment ``points`` (N,3, base frame) with the best of ``families``.

    ``priors`` may give a family an extra start (e.g. its configured pose, or the nominal
    grasp for a held object); ``table_z`` [m] is the table's height under the segment."""
    seen = cKDTree(points)
    fits = []
    for name in families:
        model = default_model(name, cfg.model_points, cfg.seed)
        starts = upright_starts(points, model, table_z, cfg.yaw_starts)
        if priors and name in priors:
            starts.append(priors[name])
        fits.append(register(points, model, starts, camera_m, cfg, seen))
    top = max(fits, key=lambda f: f.score)
    why = _shortfall(top, cfg)
    if why:
        return Completion(None, why, fits)
    best = fit_parameters(points, top, camera_m, cfg, seen) if cfg.fit_parameters else top
    fits = [best if f is top else f for f in fits]
    return Completion(best, "", fits)


def _shortfall(fit: Fit, cfg: PerceptionConfig) -> str:
    name = fit.model.family
    if fit.fitness < cfg.min_fitness:
        return (
            f"the best model, {name}, explains {fit.fitness:.0%} of the segment's points (need {cfg.min_fitness:.0%})"
        )
    if fit.coverage < cfg.min_coverage:
        return (
            f"the best model, {name}, has {fit.coverage:.0%} of its visible surface seen (need {cfg.min_coverage:.0%})"
        )
    if fit.rmse_m > cfg.max_rmse_m:
        return f"the best model, {name}, fits with {1000 * fit.rmse_m:.1f} mm RMSE (at most {1000 * cfg.max_rmse_m:.1f} mm)"
    return ""
