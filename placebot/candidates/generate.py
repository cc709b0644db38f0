"""Candidate placements of an object in an area (see :class:`CandidateConfig` for the rules)."""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from placebot.candidates.config import CandidateConfig
from placebot.candidates.orientations import NUM_ORIENTATIONS, orientation_matrices
from placebot.physics.config import PhysicsConfig
from placebot.physics.world import Body, PhysicsWorld
from placebot.shapes.base import Shape

log = logging.getLogger(__name__)

NEAR_M = 0.02
"""Distance queries look this far [m]: farther parts are culled by the broad phase, which keeps
each query cheap; beyond it the object may drop this much at once."""
SIGN_M = 0.001
"""Range [m] of the queries that only need to know whether two bodies intersect."""


@dataclass(frozen=True)
class CandidateSet:
    """Candidates of one pair and split. Arrays over all ``num_locations x 18`` draws, in
    order location-major; ``poses`` and ``collision_free`` select the kept ones."""

    locations: np.ndarray  # (L,3) drawn locations of the placing point [m], area frame
    start_poses: np.ndarray  # (L*18,4,4) T_area_object as drawn
    collision_free: np.ndarray  # (L*18,) bool
    poses: np.ndarray  # (K,4,4) T_area_object after lowering, K = collision_free.sum()
    location_index: np.ndarray  # (K,) int
    orientation_index: np.ndarray  # (K,) int
    supported: np.ndarray  # (K,) bool: lowering found a support below

    @property
    def num_drawn(self) -> int:
        return len(self.start_poses)


def placing_region(obj: Shape, area: Shape, config: CandidateConfig) -> np.ndarray:
    """The box (2,3) [m] the locations are drawn in."""
    lo, hi = area.bounds.copy()
    diag = float(np.linalg.norm(obj.bounds[1] - obj.bounds[0]))
    hi[2] += config.headroom_factor * diag
    return np.stack([lo, hi])


def draw_locations(obj: Shape, area: Shape, config: CandidateConfig, rng: np.random.Generator) -> np.ndarray:
    """``num_locations`` locations (L,3): uniform in the placing region, then on the area's
    surface (see :class:`CandidateConfig`)."""
    n_surface = int(round(config.surface_fraction * config.num_locations))
    n_uniform = config.num_locations - n_surface
    lo, hi = placing_region(obj, area, config)
    # Latin hypercube: each axis split into n_uniform strata, one location per stratum, so that
    # the locations cover the region evenly (a narrow slot is hit as often as its width says)
    strata = np.stack([rng.permutation(n_uniform) for _ in range(3)], axis=1)
    unit = (strata + rng.random((n_uniform, 3))) / max(n_uniform, 1)
    uniform = lo + unit * (hi - lo)
    if n_surface == 0:
        return uniform
    surface = area.sample_surface(n_surface, seed=int(rng.integers(0, 2**31 - 1)))
    return np.concatenate([uniform, surface])


def start_poses(obj: Shape, locations: np.ndarray) -> np.ndarray:
    """Every location x orientation as ``T_area_object`` with the bbox centre at the location."""
    Rs = orientation_matrices()
    verts = np.concatenate([p.vertices for p in obj.parts])
    out = np.repeat(np.eye(4)[None], len(locations) * NUM_ORIENTATIONS, axis=0)
    for j, R in enumerate(Rs):
        rv = verts @ R.T
        centre = (rv.min(axis=0) + rv.max(axis=0)) / 2.0
        idx = np.arange(len(locations)) * NUM_ORIENTATIONS + j
        out[idx, :3, :3] = R
        out[idx, :3, 3] = locations - centre
    return out


def lower_onto(
    world: PhysicsWorld, ob: Body, ab: Body, obj: Shape, area: Shape, T0: np.ndarray, cfg: CandidateConfig
) -> tuple[np.ndarray, bool]:
    """Lower ``obj`` (body ``ob``) from ``T0`` along -z to ``contact_gap_m`` above the first
    support in ``area`` (body ``ab``); returns the pose and whether a support was found.

    The search stops once the object's top is below the area's bottom: nothing can hold it.

    Conservative advancement: a vertical drop of d cannot make two bodies at distance d
    intersect. Where the distance stays small but the object can still pass (a wire beside
    it), it advances by ``min_drop_step_m``, which is thinner than any part, and checks.
    """
    verts = np.concatenate([p.vertices for p in obj.parts])
    top_z = float((verts @ T0[:3, :3].T)[:, 2].max() + T0[2, 3])
    z_floor = T0[2, 3] - (top_z - area.bounds[0, 2]) - 0.01
    T = T0.copy()
    gap = cfg.contact_gap_m

    def dist_at(z: float, reach_m: float = NEAR_M) -> float:
        Tz = T.copy()
        Tz[2, 3] = z
        world.set_pose(ob, Tz)
        return world.min_distance(ob, ab, reach_m)

    z = T0[2, 3]
    d = dist_at(z)
    for _ in range(cfg.max_lowering_iterations):
        if z < z_floor:
            return T0.copy(), False
        # inf: nothing within NEAR_M, so a drop of almost NEAR_M is safe
        step = max(d - gap, cfg.min_drop_step_m) if np.isfinite(d) else NEAR_M - gap
        z_new = z - step
        d_new = dist_at(z_new)
        if d_new >= 0.0:
            z, d = z_new, d_new
            continue
        # the support is between z_new and z: bisect for the first contact
        lo, hi = z_new, z
        while hi - lo > cfg.search_tol_m:
            mid = (lo + hi) / 2.0
            if dist_at(mid, SIGN_M) >= 0.0:
                hi = mid
            else:
                lo = mid
        z_c = hi
        z_final = z_c + gap
        if z_final > z:
            z_final = z
        T[2, 3] = z_final
        return T, True
    T[2, 3] = z
    return T, True


def generate_candidates(
    obj: Shape,
    area: Shape,
    seed: int,
    config: CandidateConfig | None = None,
    physics: PhysicsConfig | None = None,
    progress: Callable[[int], None] | None = None,
) -> CandidateSet:
    """Draw, collision-check and lower the candidates of ``obj`` in ``area``; same seed, same set."""
    cfg = config or CandidateConfig()
    rng = np.random.default_rng(seed)
    locations = draw_locations(obj, area, cfg, rng)
    starts = start_poses(obj, locations)
    n = len(starts)
    free = np.zeros(n, dtype=bool)
    kept, supported = [], []
    with PhysicsWorld(physics) as world:
        ab = world.add_static(area)
        ob = world.add_dynamic(obj)
        for i, T0 in enumerate(starts):
            if progress is not None and i > 0 and i % NUM_ORIENTATIONS == 0:
                progress(NUM_ORIENTATIONS)
            world.set_pose(ob, T0)
            if world.min_distance(ob, ab, SIGN_M) < 0.0:
                continue
            free[i] = True
            T, ok = lower_onto(world, ob, ab, obj, area, T0, cfg) if cfg.lower else (T0.copy(), False)
            kept.append(T)
            supported.append(ok)
        if progress is not None and n:
            progress(NUM_ORIENTATIONS)
    idx = np.flatnonzero(free)
    poses = np.stack(kept) if kept else np.zeros((0, 4, 4))
    return CandidateSet(
        locations=locations,
        start_poses=starts,
        collision_free=free,
        poses=poses,
        location_index=idx // NUM_ORIENTATIONS,
        orientation_index=idx % NUM_ORIENTATIONS,
        supported=np.asarray(supported, dtype=bool),
    )
