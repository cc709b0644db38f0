"""Where raw Bumblebee2 frames come from: the camera (:class:`drivers.bumblebee2.dc1394.Dc1394Source`)
or a recording (:class:`drivers.bumblebee2.replay.ReplaySource`), behind one small interface."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from placebot.errors import PlacebotError


class CameraNotFoundError(PlacebotError):
    """No IEEE-1394 camera: libdc1394 is missing, or it sees no camera (or not the one named)."""


class CaptureError(PlacebotError):
    """The camera failed while streaming (the message says which call)."""


@dataclass(frozen=True)
class SourceInfo:
    """What the source reads from the camera: GUID, model, serial, the sensor's image size
    [px], the Bayer tile (None: mono) and which camera's bytes come first."""

    guid: str
    model: str
    serial: str
    width: int
    height: int
    tile: str | None
    first: str


@dataclass(frozen=True, eq=False)
class RawFrame:
    """One interleaved frame: (height, 2 x width) uint8 bytes, captured at ``stamp_s`` [s]."""

    stamp_s: float
    data: np.ndarray


class FrameSource(ABC):
    """Open, then :meth:`grab` frames, then :meth:`close` (stops transmission, frees the camera)."""

    info: SourceInfo

    @abstractmethod
    def open(self) -> SourceInfo:
        """Start streaming; raises :class:`CameraNotFoundError`."""

    @abstractmethod
    def grab(self, timeout_s: float) -> RawFrame:
        """The next frame; raises :class:`CaptureError`."""

    @abstractmethod
    def close(self) -> None:
        """Stop transmission and free the camera; safe to call twice."""
