"""The client of a camera node over Zenoh (``{prefix}/{camera}/capture``, docs/protocol.md):
one query per capture, answered with a frame captured after the query arrived."""

from __future__ import annotations

import logging
import math
from typing import Any

from placebot.devices.camera import Camera, StereoFrame
from placebot.devices.camera_protocol import CameraKeys, decode_capture_error, decode_frame, is_capture_error
from placebot.devices.errors import CameraError
from placebot.devices.registry import register_device

log = logging.getLogger(__name__)


@register_device("camera", "zenoh")
class ZenohCamera(Camera):
    """The camera node ``{prefix}/{node}`` on ``session``."""

    def __init__(self, session: Any, prefix: str = "placebot", node: str = "camera") -> None:
        self.keys = CameraKeys(prefix=prefix, camera=node)
        self._session = session

    def alive(self, timeout_s: float = 1.0) -> bool:
        """The node's liveliness token is declared."""
        try:
            return any(r.ok is not None for r in self._session.liveliness().get(self.keys.alive, timeout=timeout_s))
        except Exception as exc:
            log.debug("liveliness query on %s failed: %s", self.keys.alive, exc)
            return False

    def capture(self, timeout_s: float) -> StereoFrame:
        """A frame captured after this call, within ``timeout_s`` [s]; ``CameraError`` when
        none comes (the node is gone, or stopped answering), the node refuses, or the payload
        is malformed (``CameraProtocolError``)."""
        if isinstance(timeout_s, bool) or not isinstance(timeout_s, (int, float)) or not math.isfinite(timeout_s):
            raise CameraError(f"capture timeout_s must be a positive number of seconds, got {timeout_s!r}")
        if timeout_s <= 0:
            raise CameraError(f"capture timeout_s must be a positive number of seconds, got {timeout_s!r}")
        replies = list(self._session.get(self.keys.capture, timeout=float(timeout_s)))
        for r in replies:
            if r.ok is not None:
                return decode_frame(r.ok.payload.to_bytes())
        errors = [r.err.payload.to_bytes() for r in replies if r.err is not None]
        refusals = [e for e in errors if is_capture_error(e)]  # Zenoh's own ("Timeout"): no frame came
        if refusals:
            raise CameraError(
                f"the camera on {self.keys.capture} refused the capture: {decode_capture_error(refusals[0])}"
            )
        state = "alive" if self.alive(0.5) else "not alive"
        raise CameraError(
            f"no frame from {self.keys.capture} within {timeout_s:g} s (the camera node is {state}; "
            f"is it running and connected?)"
        )
