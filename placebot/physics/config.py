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

from pydantic import model_validator

from placebot.physics.errors import PhysicsConfigError
from placebot.validation.config_model import Bool, ConfigModel, Field, Float, Int


class PhysicsConfig(ConfigModel):
    """Settings of one PyBullet world: the step [s], solver iterations, gravity [m/s^2], the
    contact coefficients, damping, and Bullet's collision margin [m]."""

    config_error = PhysicsConfigError

    time_step_s: Float = Field(1.0 / 480.0, gt=0, le=0.01)
    solver_iterations: Int = Field(50, ge=1)
    gravity_m_s2: Float = Field(9.81, gt=0)
    friction: Float = Field(0.5, ge=0)
    rolling_friction: Float = Field(0.0001, ge=0)
    spinning_friction: Float = Field(0.0, ge=0)
    restitution: Float = Field(0.0, ge=0, le=1)
    linear_damping: Float = Field(0.0, ge=0)
    angular_damping: Float = Field(0.0, ge=0)
    collision_margin_m: Float = Field(0.0002, ge=0)


class StabilityConfig(ConfigModel):
    """How a placement is simulated and judged stable (the ``[physics]`` section: these keys,
    and the world's in ``[physics.world]``). The simulated cell judges a released object by
    the same thresholds."""

    config_error = PhysicsConfigError

    world: PhysicsConfig = Field(default_factory=PhysicsConfig)
    max_time_s: Float = Field(5.0, gt=0)
    min_time_s: Float = Field(0.3, gt=0)
    settle_window_s: Float = Field(0.25, gt=0)
    check_every_steps: Int = Field(4, ge=1)
    energy_delta_j_per_kg: Float = Field(1e-6, gt=0)
    settle_speed_m_s: Float = Field(0.01, gt=0)
    translation_tol_m: Float = Field(0.03, gt=0)
    rotation_tol_deg: Float = Field(20.0, gt=0)
    abort_factor: Float = Field(3.0, ge=1)
    batch_size: Int = Field(32, ge=1)
    perturb: Bool = True
    perturb_speed_m_s: Float = Field(0.005, ge=0)
    perturb_second_after_s: Float = Field(0.25, gt=0)
    require_settled: Bool = True

    @model_validator(mode="after")
    def _times(self) -> StabilityConfig:
        if self.min_time_s > self.max_time_s:
            raise ValueError(
                f"StabilityConfig.min_time_s ({self.min_time_s}) must not exceed max_time_s ({self.max_time_s})"
            )
        if self.perturb_second_after_s + self.min_time_s > self.max_time_s:
            raise ValueError(
                f"StabilityConfig.perturb_second_after_s ({self.perturb_second_after_s}) + min_time_s "
                f"({self.min_time_s}) must not exceed max_time_s ({self.max_time_s})"
            )
        return self

    @property
    def physics(self) -> PhysicsConfig:
        """The world's settings (``world``)."""
        return self.world

    def to_json(self) -> dict:
        out = self.model_dump(mode="json", exclude={"world"})
        out["physics"] = self.world.model_dump(mode="json")
        return out
