"""Stability of placements by rigid-body simulation (paper: Simulation).

The object is released at rest at ``T_area_object`` above the static area, under gravity,
and stepped until its kinetic energy settles or a time cap; the placement is stable when the
rest pose is close to the initial pose (thresholds in :class:`StabilityConfig`); one still
moving at the cap is unstable (``require_settled``).

Placements are simulated in batches: ``batch_size`` copies of the object share one world with
the area, and collision filtering lets each copy touch only the area, never another copy; each
placement gets a fresh body (no contact caches carried over). Its motion is then the same as
alone, bit for bit, for simple shapes (a box, tested); but Bullet's solver stops iterating once
the residual over all the world's contacts is small, so a placement of a shape with many parts
can come to rest about 1e-7 m differently in other company (a mug on the flat area, simulated
alone and among eight: 1.0e-7 m apart), far below every threshold of the judgement.
Deterministic: the same placements in the same order give the same outputs.
"""

from __future__ import annotations

import logging
import zlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from placebot.geometry.transforms import rotation_angle, validate_pose
from placebot.physics.config import StabilityConfig
from placebot.physics.errors import PhysicsError
from placebot.physics.world import Body, PhysicsWorld
from placebot.shapes.base import Shape

log = logging.getLogger(__name__)

AREA_GROUP = 1
OBJECT_GROUP = 2


@dataclass(frozen=True)
class StabilityResult:
    """Outcome of simulating N placements (arrays of length N)."""

    rest_poses: np.ndarray  # (N,4,4) T_area_object at rest (or where the simulation stopped)
    translation_m: np.ndarray  # (N,) how far the centre of mass moved [m]
    rotation_rad: np.ndarray  # (N,) angle of R_0^T R_rest [rad]
    stable: np.ndarray  # (N,) bool
    settled: np.ndarray  # (N,) bool: kinetic energy settled before the time cap
    sim_time_s: np.ndarray  # (N,) simulated time [s]
    stable_at_rest: np.ndarray | None = None  # (N,) bool: stable after the release at rest alone

    def __len__(self) -> int:
        return len(self.stable)


def _check_poses(T_area_object: np.ndarray) -> np.ndarray:
    T = np.asarray(T_area_object, dtype=float)
    if T.ndim not in (2, 3) or T.shape[-2:] != (4, 4):
        raise PhysicsError(f"placements must have shape (N,4,4) or (4,4), got {T.shape}")
    if T.ndim == 2:
        T = T[None]
    for i, Ti in enumerate(T):
        validate_pose(Ti, f"placement {i}")
    return T


def perturbation_kicks(poses: np.ndarray, config: StabilityConfig) -> tuple[np.ndarray, np.ndarray]:
    """The two nudges of each placement's second release, horizontal velocities (N,3) [m/s]
    of ``perturb_speed_m_s``: one at the release, one at right angles to it
    ``perturb_second_after_s`` later, so that a balance on a line (a wire, an edge) is nudged
    across it whatever the line's direction. The direction is a hash of the placement itself,
    so a placement gets the same nudges in any batch."""
    n = len(poses)
    theta = np.empty(n)
    for i, T in enumerate(poses):
        theta[i] = zlib.crc32(np.round(T, 9).tobytes()) / 2**32 * 2.0 * np.pi
    first = np.stack([np.cos(theta), np.sin(theta), np.zeros(n)], axis=1)
    second = np.stack([-np.sin(theta), np.cos(theta), np.zeros(n)], axis=1)
    return config.perturb_speed_m_s * first, config.perturb_speed_m_s * second


def simulate_placements(
    obj: Shape,
    area: Shape,
    T_area_object: np.ndarray,
    config: StabilityConfig | None = None,
    progress: Callable[[int], None] | None = None,
    more_work: Callable[[int], None] | None = None,
) -> StabilityResult:
    """Simulate each placement (N,4,4) of ``obj`` in ``area`` and judge its stability.

    A placement is stable when it stays put after a release at rest and, with
    ``config.perturb`` (the default), also after a release with two small nudges
    (:func:`perturbation_kicks`): a knife-edge balance that only a perfectly symmetric
    simulation keeps is not a placement. ``progress(k)`` reports ``k`` more simulations done;
    ``more_work(k)`` announces ``k`` simulations beyond the first ``N`` (the nudged ones).
    """
    cfg = config or StabilityConfig()
    poses = _check_poses(T_area_object)
    res = _simulate_pass(obj, area, poses, None, cfg, progress)
    if not cfg.perturb or not res.stable.any():
        return res
    idx = np.flatnonzero(res.stable)
    if more_work is not None:
        more_work(len(idx))
    nudged = _simulate_pass(obj, area, poses[idx], perturbation_kicks(poses[idx], cfg), cfg, progress)
    stable = res.stable.copy()
    stable[idx] = nudged.stable
    return StabilityResult(
        res.rest_poses,
        res.translation_m,
        res.rotation_rad,
        stable,
        res.settled,
        res.sim_time_s,
        stable_at_rest=res.stable,
    )


def _simulate_pass(
    obj: Shape,
    area: Shape,
    poses: np.ndarray,
    kicks: tuple[np.ndarray, np.ndarray] | None,
    cfg: StabilityConfig,
    progress: Callable[[int], None] | None,
) -> StabilityResult:
    """One release of every placement: at rest, or with ``kicks`` (velocities (N,3) [m/s] of
    the centre of mass added at the release and ``perturb_second_after_s`` later)."""
    n = len(poses)
    rest = np.repeat(np.eye(4)[None], n, axis=0)
    trans = np.zeros(n)
    rot = np.zeros(n)
    stable = np.zeros(n, dtype=bool)
    settled = np.zeros(n, dtype=bool)
    sim_time = np.zeros(n)
    if n == 0:
        return StabilityResult(rest, trans, rot, stable, settled, sim_time)

    dt = cfg.physics.time_step_s
    steps_per_check = cfg.check_every_steps
    check_dt = dt * steps_per_check
    max_checks = int(np.ceil(cfg.max_time_s / check_dt))
    min_checks = int(np.ceil(cfg.min_time_s / check_dt))
    window_checks = max(1, int(np.ceil(cfg.settle_window_s / check_dt)))
    kick_check = max(1, int(round(cfg.perturb_second_after_s / check_dt)))
    first_done = min_checks + (kick_check if kicks is not None else 0)
    rot_tol = np.deg2rad(cfg.rotation_tol_deg)
    e_tol = cfg.energy_delta_j_per_kg * obj.mass_kg
    v_tol = cfg.settle_speed_m_s
    inertia = obj.inertia_kg_m2
    mass = obj.mass_kg
    com = obj.com_m
    com0 = np.einsum("nij,j->ni", poses[:, :3, :3], com) + poses[:, :3, 3]

    with PhysicsWorld(cfg.physics) as world:
        area_body = world.add_static(area)
        world.set_collision_group(area_body, AREA_GROUP, OBJECT_GROUP)
        # the first body ever made in a world is stepped slightly differently (Bullet's caches
        # are empty); one made and removed here makes every placement's world the same
        world.remove(world.add_dynamic(obj, poses[0]))
        # every placement gets a fresh body: a reused one would keep contact caches (warm
        # starts) from its previous placement and so depend on the batch's history
        slots: list[Body | None] = [None] * min(cfg.batch_size, n)
        # per-slot state
        slot_item = [-1] * len(slots)
        slot_checks = [0] * len(slots)
        slot_energy = [0.0] * len(slots)
        slot_calm = [0] * len(slots)
        next_item = 0

        def load(s: int) -> None:
            nonlocal next_item
            old = slots[s]
            if old is not None:
                world.remove(old)
                slots[s] = None
            if next_item < n:
                slot_item[s] = next_item
                body = world.add_dynamic(obj, poses[next_item])
                world.set_collision_group(body, OBJECT_GROUP, AREA_GROUP)
                if kicks is not None:
                    world.set_velocity(body, kicks[0][next_item], np.zeros(3))
                slots[s] = body
                next_item += 1
            else:
                slot_item[s] = -1
            slot_checks[s] = 0
            slot_energy[s] = 0.0
            slot_calm[s] = 0

        for s in range(len(slots)):
            load(s)

        while any(i >= 0 for i in slot_item):
            for _ in range(steps_per_check):
                world.step()
            finished = 0
            for s, body in enumerate(slots):
                i = slot_item[s]
                if i < 0 or body is None:
                    continue
                slot_checks[s] += 1
                T = world.pose(body)
                v, w = world.velocity(body)
                if kicks is not None and slot_checks[s] == kick_check:
                    v = v + kicks[1][i]
                    world.set_velocity(body, v, w)
                    slot_calm[s] = 0
                w_model = T[:3, :3].T @ w
                energy = 0.5 * mass * float(v @ v) + 0.5 * float(w_model @ inertia @ w_model)
                d_energy = abs(energy - slot_energy[s])
                slot_energy[s] = energy
                t_err = float(np.linalg.norm(T[:3, :3] @ com + T[:3, 3] - com0[i]))
                r_err = float(rotation_angle(poses[i][:3, :3], T[:3, :3]))
                calm = d_energy < e_tol and float(np.linalg.norm(v)) < v_tol
                slot_calm[s] = slot_calm[s] + 1 if calm else 0
                done_settled = slot_checks[s] >= first_done and slot_calm[s] >= window_checks
                aborted = t_err > cfg.abort_factor * cfg.translation_tol_m or r_err > cfg.abort_factor * rot_tol
                capped = slot_checks[s] >= max_checks
                if done_settled or aborted or capped:
                    rest[i] = T
                    trans[i] = t_err
                    rot[i] = r_err
                    settled[i] = done_settled
                    # one still moving at the cap has not come to rest: not a placement
                    at_rest = done_settled or not cfg.require_settled
                    stable[i] = at_rest and (not aborted) and t_err <= cfg.translation_tol_m and r_err <= rot_tol
                    sim_time[i] = slot_checks[s] * check_dt
                    finished += 1
                    load(s)
            if progress is not None and finished:
                progress(finished)
    return StabilityResult(rest, trans, rot, stable, settled, sim_time)
