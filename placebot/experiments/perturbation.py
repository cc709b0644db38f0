"""The seeded perturbation of a trial's starting conditions (pure).

Each trial starts from a jittered scene, as a real cell never starts twice alike: the
placing area's pose is shifted by up to ``area_shift_m`` [m] in the base frame's x and y and
turned by up to ``area_yaw_deg`` [deg] about its own z axis, and each of the arm's six
initial joints is offset by up to ``joint_deg`` [deg] from the ready pose; every offset is
drawn uniformly in [-bound, +bound] from ``numpy.random.default_rng(seed)``, so a seed gives
the same scene on every machine.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from placebot.experiments.errors import ExperimentError
from placebot.geometry.transforms import make_pose, rot_z, validate_pose
from placebot.validation.config_model import ConfigModel, Field, Float


class PerturbationBounds(ConfigModel):
    """The largest offsets: ``area_shift_m`` [m] in x and in y, ``area_yaw_deg`` [deg] about
    the area's z, ``joint_deg`` [deg] per joint (each >= 0; 0 turns that jitter off)."""

    config_error = ExperimentError

    area_shift_m: Float = Field(0.02, ge=0)
    area_yaw_deg: Float = Field(10.0, ge=0)
    joint_deg: Float = Field(5.0, ge=0)


@dataclass(frozen=True, eq=False)
class Perturbation:
    """One trial's drawn offsets and the resulting scene: ``dx_m``, ``dy_m`` [m], ``dyaw_deg``
    [deg], ``djoints_deg`` (6,) [deg]; ``T_base_area`` (4,4) the perturbed area pose and
    ``initial_joints_deg`` (6,) [deg] the arm's starting joints."""

    seed: tuple[int, ...]
    dx_m: float
    dy_m: float
    dyaw_deg: float
    djoints_deg: np.ndarray
    T_base_area: np.ndarray
    initial_joints_deg: np.ndarray

    def to_json(self) -> dict[str, Any]:
        return {
            "seed": list(self.seed),
            "dx_m": self.dx_m,
            "dy_m": self.dy_m,
            "dyaw_deg": self.dyaw_deg,
            "djoints_deg": self.djoints_deg.tolist(),
            "T_base_area": self.T_base_area.tolist(),
            "initial_joints_deg": self.initial_joints_deg.tolist(),
        }


def perturb(
    seed: Sequence[int],
    T_base_area: np.ndarray,
    ready_joints_deg: Sequence[float],
    bounds: PerturbationBounds | None = None,
) -> Perturbation:
    """The perturbed scene of the trial seeded by ``seed`` (non-negative integers, e.g.
    ``(run seed, pair index, trial)``) around the nominal area pose ``T_base_area`` (4,4) and
    the ready joints ``ready_joints_deg`` (6,) [deg]:
    ``T_base_area' = Trans(dx, dy, 0) · T_base_area · Rz(dyaw)``, joints + offsets."""
    seed_t = tuple(seed)
    if not seed_t or not all(isinstance(s, (int, np.integer)) and not isinstance(s, bool) and s >= 0 for s in seed_t):
        raise ExperimentError(f"a perturbation seed must be a non-empty sequence of integers >= 0, got {seed!r}")
    T = validate_pose(T_base_area, "T_base_area")
    q0 = np.asarray(ready_joints_deg, dtype=float)
    if q0.shape != (6,) or not np.all(np.isfinite(q0)):
        raise ExperimentError(f"ready_joints_deg must be 6 finite joint angles [deg], got {list(ready_joints_deg)!r}")
    bounds = bounds or PerturbationBounds()
    rng = np.random.default_rng([int(s) for s in seed_t])
    dx, dy = rng.uniform(-bounds.area_shift_m, bounds.area_shift_m, size=2)
    dyaw = rng.uniform(-bounds.area_yaw_deg, bounds.area_yaw_deg)
    dq = rng.uniform(-bounds.joint_deg, bounds.joint_deg, size=6)
    T_new = make_pose(t=np.array([dx, dy, 0.0])) @ T @ make_pose(rot_z(math.radians(dyaw)))
    return Perturbation(
        seed=tuple(int(s) for s in seed_t),
        dx_m=float(dx),
        dy_m=float(dy),
        dyaw_deg=float(dyaw),
        djoints_deg=dq,
        T_base_area=T_new,
        initial_joints_deg=q0 + dq,
    )
