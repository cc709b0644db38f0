"""Exact collision check of a straight-line translation of the tool: the swept volumes of the
bodies on the last joint (flange, gripper, fingers, held object) against the static objects
(table, area, released object).

When the tool moves on a straight line without turning (the place motion's descent and
retreat), every body fixed to the flange translates by the same vector ``delta``. A convex body
``C`` translated from 0 to ``delta`` sweeps ``C + [0, 1] delta``, the convex hull of ``C`` and
``C + delta``; it comes within a distance ``m`` of a static convex part exactly when its swept
hull does. So one coal check per pair decides the whole line, however thin the gap: no
sampling, which is what lets the held object come within ``contact_clearance_m`` (0.2 mm) of
the area on its way into the placement. The arm's primitives become convex point sets first
(:func:`placebot.motion.collision.convex.shape_vertices`, conservative for cylinders). The
links that do not translate (joints 1-5) are checked by sampling
(:func:`placebot.motion.collision.path.check_path`).

A colliding pair is then located on the line for the message: the first path parameter ``s``
in [0, 1] (0: start, 1: end) at which the pair is closer than its clearance, found on a grid
of at most 0.2 mm steps.
"""

from __future__ import annotations

import math

import coal
import numpy as np

from placebot.motion.collision.convex import convex_hull
from placebot.motion.collision.path import swept_pair_mask
from placebot.motion.collision.result import Collision
from placebot.motion.collision.scene import CollisionScene
from placebot.motion.errors import CollisionError

LOCATE_STEP_M = 0.0002  # grid step [m] along the line when locating a collision for its message


def _transform(T: np.ndarray) -> coal.Transform3s:
    return coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def check_translation(scene: CollisionScene, q_start: np.ndarray, delta_m: np.ndarray, mode: str) -> Collision | None:
    """The first pair (in pair order) between a body on the last joint at configuration
    ``q_start`` (6,) [rad] translated by ``delta_m`` (3,) [m] (base frame) and a static object
    that comes closer than the pair's clearance anywhere on the way, located on the line
    (``Collision.s``); None when the whole sweep is clear."""
    D = np.asarray(delta_m, dtype=float)
    if D.shape != (3,) or not np.all(np.isfinite(D)):
        raise CollisionError(f"a translation must be 3 finite numbers [m], got {delta_m!r}")
    Q = scene.robot.check_joints(q_start, "q_start")
    mp = scene.mode_pairs(mode)
    tab = scene.geometry_table()
    sel = np.flatnonzero(swept_pair_mask(scene, mode))
    if len(sel) == 0:
        return None
    J_last = scene.chain.joint_poses(Q[None])[0, scene.last_joint]
    a, b = mp.first[sel], mp.second[sel]
    mover = np.where(tab.static[a], b, a)
    other = np.where(tab.static[a], a, b)
    # broad phase: the sweep's box (the union of the start and end boxes) against the part's
    movers, which = np.unique(mover, return_inverse=True)
    verts: dict[int, np.ndarray] = {}
    for m in movers.tolist():
        W = J_last @ tab.placement[m]
        verts[m] = scene.vertices(m) @ W[:3, :3].T + W[:3, 3]
    v_lo = np.stack([verts[m].min(axis=0) for m in movers.tolist()])
    v_hi = np.stack([verts[m].max(axis=0) for m in movers.tolist()])
    lo_m = np.minimum(v_lo, v_lo + D)[which]
    hi_m = np.maximum(v_hi, v_hi + D)[which]
    P = tab.placement[other]
    lo, hi = tab.local_aabb[other, 0], tab.local_aabb[other, 1]
    c = (P[:, :3, :3] @ ((lo + hi) / 2.0)[..., None])[..., 0] + P[:, :3, 3]
    h = (np.abs(P[:, :3, :3]) @ ((hi - lo) / 2.0)[..., None])[..., 0]
    margin = mp.clearance_m[sel]
    near = np.all((lo_m - margin[:, None] <= c + h) & (hi_m + margin[:, None] >= c - h), axis=1)
    gm = scene.geometry_model
    hulls: dict[int, coal.ConvexBase] = {}
    ident = coal.Transform3s()
    req, res = coal.CollisionRequest(), coal.CollisionResult()
    for j in np.flatnonzero(near).tolist():
        m, o = int(mover[j]), int(other[j])
        hull = hulls.get(m)
        if hull is None:
            hull = convex_hull(np.concatenate([verts[m], verts[m] + D]))
            hulls[m] = hull
        req.security_margin = float(margin[j])
        res.clear()
        if coal.collide(hull, ident, gm.geometryObjects[o].geometry, _transform(P[j]), req, res):
            return _locate(scene, J_last @ tab.placement[m], m, o, D, float(margin[j]), Q)
    return None


def _locate(
    scene: CollisionScene, W: np.ndarray, mover: int, other: int, D: np.ndarray, margin: float, q: np.ndarray
) -> Collision:
    """The first s on the line where ``mover`` (at ``W`` for s = 0) is closer than ``margin``
    to ``other``, or the nearest s when the grid misses the spot."""
    gm = scene.geometry_model
    g_m = gm.geometryObjects[mover].geometry
    g_o = gm.geometryObjects[other].geometry
    T_o = _transform(scene.geometry_table().placement[other])
    n = max(1, math.ceil(float(np.linalg.norm(D)) / LOCATE_STEP_M))
    best = (math.inf, 0.0)
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    for s in np.linspace(0.0, 1.0, n + 1):
        T = W.copy()
        T[:3, 3] += s * D
        res.clear()
        coal.distance(g_m, _transform(T), g_o, T_o, req, res)
        d = float(res.min_distance)
        if d < margin:
            best = (d, float(s))
            break
        if d < best[0]:
            best = (d, float(s))
    return Collision(scene.names[mover], scene.names[other], best[0], margin, s=best[1], q=q.copy())
