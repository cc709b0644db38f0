"""The camera interface: one rectifiable stereo pair at a time (the Bumblebee2, hardware.md)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StereoIntrinsics:
    """The left camera's pinhole intrinsics ``fx, fy, cx, cy`` [px] and the stereo baseline
    [m]. For a rectified pair both cameras share them and the right camera sits at
    ``+baseline_m`` along the left camera's x axis."""

    fx: float
    fy: float
    cx: float
    cy: float
    baseline_m: float

    def K(self) -> np.ndarray:
        """The 3x3 camera matrix [px]."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass(frozen=True, eq=False)
class StereoFrame:
    """A stereo pair captured at ``stamp_s`` [s]: ``left`` and ``right`` (H,W) or (H,W,3) uint8.

    ``seq`` counts the camera's frames; ``rectified`` says whether the pair is already an ideal
    rectified pinhole pair (the simulated camera) or raw (the real Bumblebee2: rectify with the
    calibration files); ``intrinsics`` are those the camera sent, None when it sent none."""

    stamp_s: float
    left: np.ndarray
    right: np.ndarray
    seq: int = 0
    rectified: bool = True
    intrinsics: StereoIntrinsics | None = None


class Camera(ABC):
    """A stereo camera (the Zenoh camera client is :mod:`placebot.devices.zenoh_camera`)."""

    @abstractmethod
    def capture(self, timeout_s: float) -> StereoFrame:
        """The next stereo pair captured after this call, within ``timeout_s`` [s]; raises
        ``CameraError`` otherwise."""

    def close(self) -> None:
        """Release the camera's resources."""
