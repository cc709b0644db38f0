"""Recorded raw Bumblebee2 frames played back as if from the camera (for CI and for re-running
a session): an ``.npz`` file with ``frames`` (N, height, 2 x width) uint8 interleaved buffers,
``stamps_s`` (N,), and the camera's ``tile`` ("RGGB"..., or "" for mono), ``first``
("right"/"left"), ``guid``, ``model``, ``serial``. :func:`record` writes one atomically."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from drivers.bumblebee2.source import CameraNotFoundError, CaptureError, FrameSource, RawFrame, SourceInfo
from placebot.io.atomic import write_npz_atomic


def record(path: str | Path, frames: np.ndarray, info: SourceInfo, stamps_s: np.ndarray | None = None) -> Path:
    frames = np.asarray(frames, dtype=np.uint8)
    stamps = np.arange(len(frames), dtype=float) if stamps_s is None else np.asarray(stamps_s, dtype=float)
    return write_npz_atomic(
        path,
        frames=frames,
        stamps_s=stamps,
        tile=np.array(info.tile or ""),
        first=np.array(info.first),
        guid=np.array(info.guid),
        model=np.array(info.model),
        serial=np.array(info.serial),
    )


class ReplaySource(FrameSource):
    """Frames of the recording at ``path``, in a loop, at ``rate_hz`` [Hz]."""

    def __init__(self, path: str | Path, rate_hz: float = 10.0) -> None:
        self.path, self.period_s = Path(path), 1.0 / rate_hz
        self._frames: np.ndarray | None = None
        self._i = 0
        self._next = 0.0

    def open(self) -> SourceInfo:
        try:
            with np.load(self.path) as z:
                frames = z["frames"]
                meta = {k: str(z[k]) for k in ("tile", "first", "guid", "model", "serial")}
        except FileNotFoundError as exc:
            raise CameraNotFoundError(
                f"no IEEE-1394 camera found: the replay file {str(self.path)!r} does not exist"
            ) from exc
        except (OSError, KeyError, ValueError) as exc:
            raise CameraNotFoundError(f"the replay file {str(self.path)!r} is not a recording: {exc}") from exc
        if frames.ndim != 3 or frames.dtype != np.uint8 or frames.shape[2] % 2 or len(frames) == 0:
            raise CameraNotFoundError(
                f"the replay file {str(self.path)!r} holds frames {frames.dtype} {frames.shape}; expected (N, H, 2W) uint8"
            )
        self._frames = frames
        h, w2 = frames.shape[1:]
        self.info = SourceInfo(
            meta["guid"], meta["model"], meta["serial"], w2 // 2, h, meta["tile"] or None, meta["first"]
        )
        self._next = time.monotonic()
        return self.info

    def grab(self, timeout_s: float) -> RawFrame:
        if self._frames is None:
            raise CaptureError("the replay source is closed")
        wait = self._next - time.monotonic()
        if wait > timeout_s:
            raise CaptureError(f"no frame within {timeout_s} s")
        if wait > 0:
            time.sleep(wait)
        self._next = max(self._next + self.period_s, time.monotonic())
        f = self._frames[self._i % len(self._frames)]
        self._i += 1
        return RawFrame(time.time(), f)

    def close(self) -> None:
        self._frames = None
