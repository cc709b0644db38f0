"""The gripper interface: open, close to a width, and its state."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass


@dataclass(frozen=True)
class GripperState:
    """Opening ``width_m`` [m] at ``stamp_s`` [s, the node's clock]; ``holding`` when the
    plates closed on something before reaching the commanded width."""

    stamp_s: float
    width_m: float
    holding: bool
    moving: bool


class Gripper(ABC):
    """A parallel-plate gripper. Implementations: ``placebot.devices.zenoh_gripper.ZenohGripper``."""

    @abstractmethod
    def open(self, width_m: float | None = None) -> GripperState:
        """Open to ``width_m`` [m] (fully when None) and return the state once there."""

    @abstractmethod
    def close(self, width_m: float = 0.0) -> GripperState:
        """Close towards ``width_m`` [m] and return the state once stopped (``holding`` if it gripped)."""

    @abstractmethod
    def state(self) -> GripperState:
        """The latest state; raises ``GripperError`` when there is none."""

    def close_connection(self) -> None:
        """Release the gripper's resources."""
