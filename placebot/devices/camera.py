"""The camera interface: one rectifiable stereo pair at a time (the Bumblebee2, hardware.md)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class StereoFrame:
    """A stereo pair captured at ``stamp_s`` [s]: ``left`` and ``right`` (H,W) or (H,W,3) uint8."""

    stamp_s: float
    left: np.ndarray
    right: np.ndarray


class Camera(ABC):
    """A stereo camera. The Zenoh camera client comes with perception (issue 7)."""

    @abstractmethod
    def capture(self, timeout_s: float) -> StereoFrame:
        """The next stereo pair, within ``timeout_s`` [s]; raises ``DeviceError`` otherwise."""

    def close(self) -> None:
        """Release the camera's resources."""
