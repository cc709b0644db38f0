"""Sampled collision checks of a joint path: which configurations to check, a vectorized
broad phase over all of them, and the narrow phase in Pinocchio/coal, in path order.

Which configurations: the path comes as joint vectors (K,6) (e.g. a trajectory sampled at the
controller rate). Turning joint i by ``dq_i`` moves no point of the bodies it carries more than
``R_i |dq_i|`` (``R_i`` from :meth:`CollisionScene.reach_bounds`, a bound over all
configurations), so between two configurations no point moves more than ``sum_i R_i |dq_i|``
summed over the path's steps between them. :func:`checkpoints` keeps the configurations at
which that bound reaches ``max_check_step_m`` (or a joint has moved ``max_check_joint_step_rad``)
since the last one kept, and subdivides a single step that exceeds it by linear interpolation
in joint space (the arm's path between two controller samples 2 ms apart is that line to within
micro-radians). With clearances of at least half the step, a path whose checkpoints are all
clear touches nothing in between (:class:`CollisionConfig`).

Broad phase: the world bounding box of every collision object at every checkpoint, from the
vectorized kinematics (:class:`placebot.motion.chain_fk.ChainFK`); a pair is a candidate at a
checkpoint when the boxes, grown by the pair's clearance, overlap. Static objects are tested
group by group (table, area, released object): only a moving object near a group's box is
tested against the group's parts. Narrow phase: for each checkpoint with candidates, in path
order, Pinocchio places the objects (``updateGeometryPlacements``) and coal checks each
candidate (``computeCollision``, with the pair's clearance as coal's security margin); the first
pair found is reported.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from placebot.motion.collision.result import Collision
from placebot.motion.collision.scene import CollisionScene
from placebot.motion.errors import CollisionError


def checkpoints(
    q: np.ndarray,
    reach_m: np.ndarray,
    max_step_m: float,
    max_joint_step_rad: float,
    t: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray | None]:
    """The configurations (M,6) [rad] of path ``q`` (K,6) to check (and their times (M,) [s]
    from ``t`` (K,), when given): the first, the last, and enough between them that no point
    moves more than ``max_step_m`` [m] (bound ``sum_i reach_m[i] |dq_i|``) and no joint more
    than ``max_joint_step_rad`` [rad] from one to the next."""
    Q = np.asarray(q, dtype=float)
    if Q.ndim != 2 or len(Q) < 1 or Q.shape[1] != len(reach_m):
        raise CollisionError(f"a path must be joint vectors (K, {len(reach_m)}), got shape {Q.shape}")
    T = None if t is None else np.asarray(t, dtype=float)
    if T is not None and T.shape != (len(Q),):
        raise CollisionError(f"path times must have shape ({len(Q)},), got {T.shape}")
    if len(Q) == 1:
        return Q.copy(), None if T is None else T.copy()
    d = np.abs(np.diff(Q, axis=0))
    pieces = np.maximum(1, np.ceil(np.maximum(d @ reach_m / max_step_m, d.max(axis=1) / max_joint_step_rad) - 1e-9))
    pieces = pieces.astype(int)
    if np.any(pieces > 1):  # subdivide long steps: linear interpolation within each
        seg = np.repeat(np.arange(len(d)), pieces)
        frac = (np.arange(pieces.sum()) - np.repeat(np.cumsum(pieces) - pieces, pieces)) / np.repeat(pieces, pieces)
        Q = np.concatenate([Q[seg] + frac[:, None] * (Q[seg + 1] - Q[seg]), Q[-1:]])
        if T is not None:
            T = np.append(T[seg] + frac * (T[seg + 1] - T[seg]), T[-1])
        d = np.abs(np.diff(Q, axis=0))
    keep = [0]
    acc_m = acc_j = 0.0
    lim_m, lim_j = max_step_m * (1 + 1e-9), max_joint_step_rad * (1 + 1e-9)
    for i, (im, ij) in enumerate(zip((d @ reach_m).tolist(), d.max(axis=1).tolist())):
        if acc_m + im > lim_m or acc_j + ij > lim_j:  # the step to i + 1 would go too far: keep i
            keep.append(i)
            acc_m = acc_j = 0.0
        acc_m += im
        acc_j += ij
    if keep[-1] != len(Q) - 1:
        keep.append(len(Q) - 1)
    idx = np.array(keep)
    return Q[idx], None if T is None else T[idx]


def _within(gap: np.ndarray, limit: np.ndarray | float) -> np.ndarray:
    """Whether the box gaps (..., 3) [m] are at most ``limit`` (broadcast to ``gap.shape[:-1]``)
    along all three axes: the grown boxes overlap."""
    return (gap[..., 0] <= limit) & (gap[..., 1] <= limit) & (gap[..., 2] <= limit)


def _boxes(scene: CollisionScene, joint_poses: np.ndarray, objects: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World bounding boxes of ``objects`` at every configuration, as centres and half sizes
    (len(objects), M, 3) each [m]: each object's box in its joint's frame, turned with the
    joint (a static object's is the same at every configuration)."""
    tab = scene.geometry_table()
    c_j, h_j = tab.joint_centre[objects], tab.joint_half[objects]
    M, G = len(joint_poses), len(objects)
    centre = np.empty((G, M, 3))
    half = np.empty((G, M, 3))
    joints = tab.parent_joint[objects]
    for j in np.unique(joints).tolist():
        on = np.flatnonzero(joints == j)
        if j == 0:
            centre[on] = c_j[on][:, None, :]
            half[on] = h_j[on][:, None, :]
            continue
        R, t = joint_poses[:, j, :3, :3], joint_poses[:, j, :3, 3]  # (M,3,3), (M,3)
        centre[on] = np.moveaxis(R @ c_j[on].T + t[:, :, None], 2, 0)  # (n, M, 3)
        half[on] = np.moveaxis(np.abs(R) @ h_j[on].T, 2, 0)
    return centre, half


def candidate_pairs(
    scene: CollisionScene, q: np.ndarray, mode: str, pair_mask: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Broad phase: ``(k, pair_id)`` (C,) each, the checkpoints ``k`` of ``q`` (M,6) and the
    pairs of ``mode`` (those selected by ``pair_mask`` (P,), when given) whose grown boxes
    overlap there, sorted by checkpoint then pair."""
    mp = scene.mode_pairs(mode)
    tab = scene.geometry_table()
    sel = np.arange(len(mp.pair_ids)) if pair_mask is None else np.flatnonzero(pair_mask)
    if len(sel) == 0 or len(q) == 0:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    a, b = mp.first[sel], mp.second[sel]
    if np.any(tab.static[a] & tab.static[b]):
        raise CollisionError("a pair of two static objects cannot be checked on a path")
    swap = tab.static[a]  # orient every pair as (moving, other)
    mv, ot = np.where(swap, b, a), np.where(swap, a, b)
    objects = np.unique(np.concatenate([mv, ot]))
    local = np.full(len(tab.static), -1)
    local[objects] = np.arange(len(objects))
    J = scene.chain.joint_poses(q)
    centre, half = _boxes(scene, J, objects)  # (M, G, 3)
    lookup = np.full((len(objects), len(objects)), -1)  # (moving, other) -> index into sel
    lookup[local[mv], local[ot]] = np.arange(len(sel))
    margin = mp.clearance_m[sel]
    ks_all, ps_all = [], []
    mm = np.flatnonzero(~tab.static[ot])
    if len(mm):  # moving - moving: all checkpoints at once
        am, bm = local[mv[mm]], local[ot[mm]]
        gap = np.abs(centre[am] - centre[bm]) - half[am] - half[bm]  # (|mm|, M, 3)
        p, k = np.nonzero(_within(gap, margin[mm][:, None]))
        ks_all.append(k)
        ps_all.append(mm[p])
    ms = np.flatnonzero(tab.static[ot])
    groups = scene.static_group[ot[ms]]
    for g in np.unique(groups).tolist():  # moving - static, one group of static objects at a time
        gp = ms[groups == g]
        members = local[np.unique(ot[gp])]
        movers = local[np.unique(mv[gp])]
        sc, sh = centre[members, 0], half[members, 0]  # static: the same at every k
        lo, hi = (sc - sh).min(axis=0), (sc + sh).max(axis=0)
        grow = float(margin[gp].max())
        near = _within(np.abs(centre[movers] - (lo + hi) / 2.0) - half[movers] - (hi - lo) / 2.0, grow)
        i, k = np.nonzero(near)
        if len(k) == 0:
            continue
        m = movers[i]
        gap = np.abs(centre[m, k][:, None] - sc[None]) - half[m, k][:, None] - sh[None]
        pair = lookup[m[:, None], members[None, :]]  # (C, members)
        hit = (pair >= 0) & _within(gap, np.where(pair >= 0, margin[pair], 0.0))
        c, j = np.nonzero(hit)
        ks_all.append(k[c])
        ps_all.append(pair[c, j])
    if not ks_all:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    k = np.concatenate(ks_all)
    p = np.concatenate(ps_all)
    order = np.lexsort((p, k))
    return k[order], mp.pair_ids[sel[p[order]]]


def first_collision(
    scene: CollisionScene,
    q: np.ndarray,
    mode: str,
    t: np.ndarray | None = None,
    pair_mask: np.ndarray | None = None,
) -> Collision | None:
    """The first collision along the configurations ``q`` (M,6) [rad] (all of them checked,
    in order; ``t`` (M,) [s] their times), or None. ``pair_mask`` (P,) selects some of the
    mode's pairs."""
    Q = np.asarray(q, dtype=float)
    ks, pairs = candidate_pairs(scene, Q, mode, pair_mask)
    if len(ks) == 0:
        return None
    gd = scene.geometry_data(mode)
    gm, model, data = scene.geometry_model, scene.model, scene.data
    starts = np.flatnonzero(np.diff(np.concatenate([[-1], ks])))
    ends = np.append(starts[1:], len(ks))
    for s, e in zip(starts.tolist(), ends.tolist()):
        k = int(ks[s])
        pin.updateGeometryPlacements(model, data, gm, gd, Q[k])
        for pid in pairs[s:e].tolist():
            if pin.computeCollision(gm, gd, pid):
                return scene.collision_of(pid, mode, index=k, t_s=None if t is None else float(t[k]), q=Q[k].copy())
    return None


def check_path(
    scene: CollisionScene,
    q: np.ndarray,
    mode: str,
    t: np.ndarray | None = None,
    pair_mask: np.ndarray | None = None,
) -> Collision | None:
    """The first collision on the path ``q`` (K,6) [rad] (times ``t`` (K,) [s]) checked at
    :func:`checkpoints` with the scene's ``max_check_step_m`` and ``max_check_joint_step_rad``,
    or None when it is free."""
    cfg = scene.config
    qs, ts = checkpoints(q, scene.reach_bounds(mode), cfg.max_check_step_m, cfg.max_check_joint_step_rad, t)
    return first_collision(scene, qs, mode, ts, pair_mask)


def swept_pair_mask(scene: CollisionScene, mode: str) -> np.ndarray:
    """(P,) the pairs of ``mode`` between an object on the last joint (the flange, the gripper,
    the held object) and a static one: those a straight-line sweep checks exactly
    (:mod:`placebot.motion.collision.swept`)."""
    mp = scene.mode_pairs(mode)
    tab = scene.geometry_table()
    ja, jb = tab.parent_joint[mp.first], tab.parent_joint[mp.second]
    last = scene.last_joint
    return ((ja == last) & tab.static[mp.second]) | ((jb == last) & tab.static[mp.first])
