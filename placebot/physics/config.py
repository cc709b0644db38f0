"""Typed, validated settings of the rigid-body simulation and of the stability judgement.

Defaults and why:
- ``time_step_s`` 1/480 s and 50 solver iterations: thin parts (a 1.2 mm disc, 3 mm rack
  wires) rest without jitter or tunnelling at this step.
- ``friction`` 0.5 for every contact (ceramic, glass, steel or plastic on coated wire, wood or
  plastic is 0.3-0.6); ``rolling_friction`` 0.1 mm, the rolling resistance of hard objects on
  hard surfaces (without it a plate standing in a slot or a glass on its side rolls on for
  ever at the slightest push); no spinning friction, no restitution, no damping: the object
  only loses energy through contact, as real objects do.
- ``collision_margin_m`` 0.2 mm: Bullet inflates convex hulls by their margin; a small margin
  keeps contact 0.4 mm off the true surfaces (rest heights are checked in the tests).
- Stability (paper, Simulation): simulate until the kinetic energy settles, i.e. its change
  per check interval stays below ``energy_delta_j_per_kg`` (per kg of the object, so one
  threshold serves a 15 g disc and a 0.6 kg plate) for ``settle_window_s`` and the object is
  slower than ``settle_speed_m_s``, or until ``max_time_s``; then the placement is stable when
  the rest pose is within ``translation_tol_m`` and ``rotation_tol_deg`` of the initial pose.
  The paper thresholds ``|T_s - T_0|^2 + |R_s - R_0|^2 < delta_s``; we keep the two terms
  apart so that each has a unit: the centre of mass moves at most 3 cm and the object turns
  at most 20 degrees by default. (A 25 cm plate that leans 12 degrees onto a rack's peg moves
  its centre 2.6 cm and turns it 12-18 degrees; one that falls or topples moves far more.)
- A placement that already moved ``abort_factor`` times a tolerance is unstable; its
  simulation stops there.
- Settling (spec, Clarifications): a placement still moving at ``max_time_s`` has not come to
  rest and, with ``require_settled`` (the default), is unstable, wherever it stands then. The
  cap is 5 s, as long as the simulated cell watches a released object: a candy cane turning
  slowly about the hook's rod, 3-17 degrees at 3 s and 15-23 at 10 s, is no placement (bench/settling.py).
- Small perturbations (paper, Features: "even better to be able to stand small
  perturbations"): a placement stable after a release at rest is released once more with a
  nudge, ``perturb_speed_m_s`` (5 mm/s) sideways, and ``perturb_second_after_s`` (0.25 s) later
  a second one at right angles (so a balance on a line is nudged across it, whatever the
  line's direction), and must stay put again. Far less than a
  tap; but a knife-edge balance (a glass foot centred on one wire, a disc on edge on a rod),
  which only a perfectly symmetric simulation keeps and another engine does not, grows from
  any nudge and falls, while a placement that is merely free to roll (a plate in a slot)
  drifts a few millimetres.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from placebot.physics.errors import PhysicsConfigError
from placebot.validation import check_int, check_nonnegative, check_positive


@dataclass(frozen=True)
class PhysicsConfig:
    """Settings of one PyBullet world."""

    time_step_s: float = 1.0 / 480.0
    solver_iterations: int = 50
    gravity_m_s2: float = 9.81
    friction: float = 0.5
    rolling_friction: float = 0.0001
    spinning_friction: float = 0.0
    restitution: float = 0.0
    linear_damping: float = 0.0
    angular_damping: float = 0.0
    collision_margin_m: float = 0.0002

    def __post_init__(self) -> None:
        check_positive(self, "time_step_s", "gravity_m_s2", error=PhysicsConfigError)
        check_nonnegative(
            self,
            "friction",
            "rolling_friction",
            "spinning_friction",
            "restitution",
            "linear_damping",
            "angular_damping",
            "collision_margin_m",
            error=PhysicsConfigError,
        )
        check_int(self, "solver_iterations", 1, PhysicsConfigError)
        if self.time_step_s > 0.01:
            raise PhysicsConfigError(
                f"PhysicsConfig.time_step_s {self.time_step_s} s is too coarse; accepted: <= 0.01 s"
            )
        if self.restitution > 1:
            raise PhysicsConfigError(f"PhysicsConfig.restitution must be in [0, 1], got {self.restitution}")


@dataclass(frozen=True)
class StabilityConfig:
    """How a placement is simulated and judged stable."""

    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    max_time_s: float = 5.0
    min_time_s: float = 0.3
    settle_window_s: float = 0.25
    check_every_steps: int = 4
    energy_delta_j_per_kg: float = 1e-6
    settle_speed_m_s: float = 0.01
    translation_tol_m: float = 0.03
    rotation_tol_deg: float = 20.0
    abort_factor: float = 3.0
    batch_size: int = 32
    perturb: bool = True
    perturb_speed_m_s: float = 0.005
    perturb_second_after_s: float = 0.25
    require_settled: bool = True

    def __post_init__(self) -> None:
        check_positive(
            self,
            "max_time_s",
            "min_time_s",
            "settle_window_s",
            "energy_delta_j_per_kg",
            "settle_speed_m_s",
            "translation_tol_m",
            "rotation_tol_deg",
            "perturb_second_after_s",
            error=PhysicsConfigError,
        )
        if self.perturb_second_after_s + self.min_time_s > self.max_time_s:
            raise PhysicsConfigError(
                f"StabilityConfig.perturb_second_after_s ({self.perturb_second_after_s}) + min_time_s "
                f"({self.min_time_s}) must not exceed max_time_s ({self.max_time_s})"
            )
        check_nonnegative(self, "perturb_speed_m_s", error=PhysicsConfigError)
        for name in ("perturb", "require_settled"):
            if not isinstance(getattr(self, name), bool):
                raise PhysicsConfigError(f"StabilityConfig.{name} must be true or false, got {getattr(self, name)!r}")
        if self.min_time_s > self.max_time_s:
            raise PhysicsConfigError(
                f"StabilityConfig.min_time_s ({self.min_time_s}) must not exceed max_time_s ({self.max_time_s})"
            )
        if self.abort_factor < 1:
            raise PhysicsConfigError(f"StabilityConfig.abort_factor must be >= 1, got {self.abort_factor}")
        check_int(self, "check_every_steps", 1, PhysicsConfigError)
        check_int(self, "batch_size", 1, PhysicsConfigError)

    def to_json(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "physics"}
        out["physics"] = {f.name: getattr(self.physics, f.name) for f in fields(self.physics)}
        return out
