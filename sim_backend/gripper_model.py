"""The parallel gripper's opening in time: plates that move at a constant speed towards a
commanded width and stop on an object they close on. Pure logic; the cell drives the finger
joints to follow the opening and attaches or releases the object on its events."""

from __future__ import annotations

from dataclasses import dataclass

RELEASE_MARGIN_M = 0.001
"""Plates that open this far [m] beyond the held object's width have let it go."""


@dataclass
class GripperEvents:
    """What happened during one step: the plates ``arrived`` (stopped: at the target, or on
    the object), ``grasped`` the object, or ``released`` it."""

    arrived: bool = False
    grasped: bool = False
    released: bool = False


class GripperModel:
    """Opening ``width_m`` [m] in [0, ``max_opening_m``], moving at ``speed_m_s`` [m/s]
    towards ``target_m``; ``holding`` while the plates press on an object of width
    ``held_width_m`` [m]."""

    def __init__(
        self, max_opening_m: float, speed_m_s: float, width_m: float, held_width_m: float | None = None
    ) -> None:
        self.max_opening_m = float(max_opening_m)
        self.speed_m_s = float(speed_m_s)
        self.width_m = float(width_m)
        self.target_m = float(width_m)
        self.held_width_m = held_width_m
        self.moving = False

    @property
    def holding(self) -> bool:
        return self.held_width_m is not None

    def command(self, target_m: float) -> None:
        """Move towards ``target_m`` [m], within [0, max_opening_m] (checked by the caller)."""
        self.target_m = float(target_m)
        self.moving = True

    def advance(self, time_step_s: float, graspable_width_m: float | None) -> GripperEvents:
        """One step of ``time_step_s`` [s]. ``graspable_width_m`` [m]: the width of an object
        that lies between the plates (None when there is none)."""
        ev = GripperEvents()
        if not self.moving:
            return ev
        if self.holding and self.target_m < self.width_m:  # already pressing on the object
            self.moving = False
            ev.arrived = True
            return ev
        closing = self.target_m < self.width_m
        step = self.speed_m_s * time_step_s
        new = max(self.target_m, self.width_m - step) if closing else min(self.target_m, self.width_m + step)
        if closing and graspable_width_m is not None and new <= graspable_width_m <= self.width_m:
            self.width_m = graspable_width_m
            self.held_width_m = graspable_width_m
            self.moving = False
            ev.arrived = ev.grasped = True
            return ev
        self.width_m = new
        if self.holding and self.width_m > self.held_width_m + RELEASE_MARGIN_M:  # type: ignore[operator]
            self.held_width_m = None
            ev.released = True
        if self.width_m == self.target_m:
            self.moving = False
            ev.arrived = True
        return ev
