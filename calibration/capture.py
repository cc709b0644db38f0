"""One stereo frame from a camera node: a query on ``{prefix}/{camera}/capture`` answered with a
frame captured after it arrived (docs/protocol.md, "The camera node"). A small client of the
camera protocol; the daemon's own client is perception's ``placebot.devices.zenoh_camera``."""

from __future__ import annotations

from typing import Any

from placebot.devices.camera import StereoFrame
from placebot.devices.camera_protocol import CameraKeys, decode_capture_error, decode_frame
from placebot.devices.errors import CameraError


def capture_frame(session: Any, keys: CameraKeys, timeout_s: float) -> StereoFrame:
    """The next frame of the camera node at ``keys``; :class:`CameraError` when none comes
    within ``timeout_s`` [s] or the node answers with an error."""
    replies = list(session.get(keys.capture, timeout=timeout_s))
    if not replies:
        raise CameraError(
            f"no camera answered {keys.capture!r} within {timeout_s:g} s; is the camera node (or placebot sim) running?"
        )
    reply = replies[0]
    if reply.ok is None:
        payload = reply.err.payload.to_bytes()
        if payload == b"Timeout":  # Zenoh's own reply when the queryable did not answer in time
            raise CameraError(f"the camera node {keys.capture!r} sent no frame within {timeout_s:g} s")
        raise CameraError(f"the camera node refused the capture: {decode_capture_error(payload)}")
    return decode_frame(reply.ok.payload.to_bytes())
