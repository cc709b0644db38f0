"""The camera node's Zenoh keys and its binary frame format (docs/protocol.md, "The camera node").

A camera node (the simulated Bumblebee2 in ``sim_backend/``, or the real one in
``drivers/bumblebee2``) serves, under ``{prefix}/{camera}`` (default ``placebot/camera``):

- ``stereo`` (it publishes, at its configured rate): one frame per publication;
- ``capture`` (its queryable): replies with one frame captured after the query arrived;
- ``alive``: its liveliness token, held while it can capture.

A frame's payload is binary::

    [4-byte big-endian unsigned N][N bytes of UTF-8 JSON header][left image][right image]

The header (:class:`FrameHeader`) gives ``stamp_s``, ``seq``, ``width``, ``height``,
``encoding`` (``"mono8"`` or ``"rgb8"``), ``rectified``, the left camera's ``fx``, ``fy``,
``cx``, ``cy`` [px], ``baseline_m`` and the byte length of each image (``left_bytes``,
``right_bytes``); the images are row-major, ``height x width`` (x 3 for rgb8) uint8. The
simulated camera sends an ideal rectified pinhole pair (``rectified: true``); the real
Bumblebee2 sends raw images (``rectified: false``) that the daemon rectifies with the
calibration files. The simulated cell also answers ``{prefix}/sim/camera/ground_truth``.

Encoders and decoders here are shared by the client (:mod:`placebot.devices.zenoh_camera`),
the simulated camera and the drivers.
"""

from __future__ import annotations

import json
import struct
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from placebot.devices.camera import StereoFrame, StereoIntrinsics
from placebot.devices.errors import CameraProtocolError
from placebot.errors import choices

ENCODINGS: dict[str, int] = {"mono8": 1, "rgb8": 3}
"""Accepted image encodings and their channels per pixel."""
MAX_HEADER_BYTES = 65536
"""The longest JSON header accepted [bytes]."""
MAX_SIDE_PX = 8192
"""The largest image width or height accepted [px]."""
_LENGTH = struct.Struct(">I")


class CameraKeys(BaseModel):
    """Key expressions of one camera node: ``{prefix}/{camera}/...``."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    prefix: str = Field(default="placebot", min_length=1)
    camera: str = Field(default="camera", min_length=1)

    @property
    def base(self) -> str:
        return f"{self.prefix}/{self.camera}"

    @property
    def stereo(self) -> str:
        return f"{self.base}/stereo"

    @property
    def capture(self) -> str:
        return f"{self.base}/capture"

    @property
    def alive(self) -> str:
        return f"{self.base}/alive"

    @property
    def sim_ground_truth(self) -> str:
        return f"{self.prefix}/sim/camera/ground_truth"


class FrameHeader(BaseModel):
    """The JSON header of a camera frame: what the two images are and how to read them."""

    model_config = ConfigDict(
        frozen=True, extra="forbid", strict=True, allow_inf_nan=False, title="camera frame header"
    )

    stamp_s: float = Field(description="capture time on the camera node's clock [s]")
    seq: int = Field(ge=0, description="frame counter of the camera node, from 0")
    width: int = Field(gt=0, le=MAX_SIDE_PX, description="image width [px]")
    height: int = Field(gt=0, le=MAX_SIDE_PX, description="image height [px]")
    encoding: Literal["mono8", "rgb8"] = Field(description="pixel format of both images")
    rectified: bool = Field(description="true: an ideal rectified pinhole pair; false: raw images")
    fx: float = Field(gt=0, description="the left camera's focal length along x [px]")
    fy: float = Field(gt=0, description="the left camera's focal length along y [px]")
    cx: float = Field(description="the left camera's principal point x [px]")
    cy: float = Field(description="the left camera's principal point y [px]")
    baseline_m: float = Field(gt=0, description="distance between the two optical centres [m]")
    left_bytes: int = Field(ge=0, description="byte length of the left image")
    right_bytes: int = Field(ge=0, description="byte length of the right image")

    @property
    def image_bytes(self) -> int:
        """The byte length of one image of this size and encoding."""
        return self.width * self.height * ENCODINGS[self.encoding]

    @property
    def shape(self) -> tuple[int, ...]:
        """The numpy shape of one image."""
        c = ENCODINGS[self.encoding]
        return (self.height, self.width) if c == 1 else (self.height, self.width, c)

    @model_validator(mode="after")
    def _sizes_add_up(self) -> FrameHeader:
        n = self.image_bytes
        for side, got in (("left", self.left_bytes), ("right", self.right_bytes)):
            if got != n:
                raise ValueError(
                    f"{side}_bytes is {got} but a {self.width}x{self.height} {self.encoding} image has {n} bytes"
                )
        return self

    def intrinsics(self) -> StereoIntrinsics:
        return StereoIntrinsics(fx=self.fx, fy=self.fy, cx=self.cx, cy=self.cy, baseline_m=self.baseline_m)


FRAME_HEADER_SCHEMA: dict[str, Any] = FrameHeader.model_json_schema()
CAMERA_SCHEMAS: dict[str, dict[str, Any]] = {"frame_header": FRAME_HEADER_SCHEMA}


def _validation_message(exc: ValidationError) -> str:
    parts = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"])
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = f"unknown field; accepted: {choices(FrameHeader.model_fields)}"
        elif err["type"] == "missing":
            msg = "missing"
        parts.append(f"{loc}: {msg}" if loc else msg)
    return "; ".join(parts)


def _image_encoding(img: np.ndarray, side: str) -> str:
    if img.dtype != np.uint8:
        raise CameraProtocolError(f"the {side} image must be uint8, got {img.dtype}")
    if img.ndim == 2:
        return "mono8"
    if img.ndim == 3 and img.shape[2] == 3:
        return "rgb8"
    raise CameraProtocolError(f"the {side} image must be (H,W) mono8 or (H,W,3) rgb8, got shape {img.shape}")


def make_header(
    left: np.ndarray,
    right: np.ndarray,
    *,
    stamp_s: float,
    seq: int,
    intrinsics: StereoIntrinsics,
    rectified: bool,
) -> FrameHeader:
    """The header of a frame of these two images; raises ``CameraProtocolError`` when they
    differ in shape or are not uint8 mono8 / rgb8."""
    enc = _image_encoding(left, "left")
    if _image_encoding(right, "right") != enc or left.shape != right.shape:
        raise CameraProtocolError(f"the left {left.shape} and right {right.shape} images must have the same shape")
    fields = {
        "stamp_s": float(stamp_s),
        "seq": int(seq),
        "width": int(left.shape[1]),
        "height": int(left.shape[0]),
        "encoding": enc,
        "rectified": bool(rectified),
        "fx": float(intrinsics.fx),
        "fy": float(intrinsics.fy),
        "cx": float(intrinsics.cx),
        "cy": float(intrinsics.cy),
        "baseline_m": float(intrinsics.baseline_m),
        "left_bytes": int(left.nbytes),
        "right_bytes": int(right.nbytes),
    }
    try:
        return FrameHeader.model_validate(fields)
    except ValidationError as exc:
        raise CameraProtocolError(f"camera frame header: {_validation_message(exc)}") from exc


def encode_frame(header: FrameHeader, left: np.ndarray, right: np.ndarray) -> bytes:
    """The binary payload of one frame: length, JSON header, left bytes, right bytes."""
    for side, img in (("left", left), ("right", right)):
        if img.dtype != np.uint8 or img.shape != header.shape:
            raise CameraProtocolError(
                f"the {side} image is {img.dtype} {img.shape}, the header says uint8 {header.shape}"
            )
    text = json.dumps(header.model_dump(), separators=(",", ":"), allow_nan=False).encode("utf-8")
    return b"".join(
        (_LENGTH.pack(len(text)), text, np.ascontiguousarray(left).tobytes(), np.ascontiguousarray(right).tobytes())
    )


def encode_stereo_frame(frame: StereoFrame) -> bytes:
    """The payload of a :class:`StereoFrame` that carries its intrinsics."""
    if frame.intrinsics is None:
        raise CameraProtocolError("a frame needs its intrinsics (fx, fy, cx, cy, baseline_m) to be sent")
    header = make_header(
        frame.left,
        frame.right,
        stamp_s=frame.stamp_s,
        seq=frame.seq,
        intrinsics=frame.intrinsics,
        rectified=frame.rectified,
    )
    return encode_frame(header, frame.left, frame.right)


def _reject_constant(token: str) -> Any:
    raise CameraProtocolError(f"camera frame header holds {token}; numbers must be finite")


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise CameraProtocolError(f"camera frame header has the key {k!r} twice")
        out[k] = v
    return out


def decode_header(payload: bytes) -> tuple[FrameHeader, int]:
    """The header of a frame payload and the offset of its left image [bytes]."""
    view = memoryview(payload)
    if len(view) < _LENGTH.size:
        raise CameraProtocolError(
            f"camera frame is truncated: {len(view)} bytes, shorter than its 4-byte header length"
        )
    (n,) = _LENGTH.unpack_from(view, 0)
    if n == 0 or n > MAX_HEADER_BYTES:
        raise CameraProtocolError(f"camera frame header length {n} is outside 1..{MAX_HEADER_BYTES} bytes")
    if len(view) < _LENGTH.size + n:
        raise CameraProtocolError(
            f"camera frame is truncated: its header needs {n} bytes, only {len(view) - _LENGTH.size} follow"
        )
    raw = bytes(view[_LENGTH.size : _LENGTH.size + n])
    try:
        obj = json.loads(raw.decode("utf-8"), object_pairs_hook=_no_duplicates, parse_constant=_reject_constant)
    except UnicodeDecodeError as exc:
        raise CameraProtocolError(f"camera frame header is not UTF-8 (byte {exc.start})") from exc
    except json.JSONDecodeError as exc:
        raise CameraProtocolError(f"camera frame header is not JSON: {exc.msg} at byte {exc.pos}") from exc
    if not isinstance(obj, dict):
        raise CameraProtocolError(f"camera frame header must be a JSON object, got {type(obj).__name__}")
    try:
        header = FrameHeader.model_validate(obj)
    except ValidationError as exc:
        raise CameraProtocolError(f"camera frame header: {_validation_message(exc)}") from exc
    return header, _LENGTH.size + n


def decode_frame(payload: bytes) -> StereoFrame:
    """The :class:`StereoFrame` of a payload; raises ``CameraProtocolError`` naming what is
    wrong when it is truncated, has trailing bytes or its header is corrupt."""
    header, offset = decode_header(payload)
    need = offset + header.left_bytes + header.right_bytes
    if len(payload) != need:
        what = "truncated" if len(payload) < need else "too long"
        raise CameraProtocolError(
            f"camera frame is {what}: {len(payload)} bytes, its header says {need} "
            f"({offset} + left {header.left_bytes} + right {header.right_bytes})"
        )
    buf = np.frombuffer(payload, dtype=np.uint8, count=header.left_bytes + header.right_bytes, offset=offset)
    left = buf[: header.left_bytes].reshape(header.shape).copy()
    right = buf[header.left_bytes :].reshape(header.shape).copy()
    return StereoFrame(
        stamp_s=header.stamp_s,
        left=left,
        right=right,
        seq=header.seq,
        rectified=header.rectified,
        intrinsics=header.intrinsics(),
    )


CAPTURE_ERROR_CODES: dict[str, str] = {
    "busy": "a capture is under way; the node takes one at a time",
    "fault": "the camera failed (the message says how)",
}


def encode_capture_error(code: str, message: str) -> bytes:
    """The node side: the JSON payload of a refused capture (sent with ``reply_err``)."""
    if code not in CAPTURE_ERROR_CODES:
        raise CameraProtocolError(f"unknown capture error code {code!r}; valid: {choices(CAPTURE_ERROR_CODES)}")
    return json.dumps({"error": {"code": code, "message": message}}).encode("utf-8")


def is_capture_error(payload: bytes) -> bool:
    """Whether an error reply is the camera node's own (a JSON ``{"error": ...}``), not one
    that Zenoh made (its "Timeout" when the node did not answer in time)."""
    try:
        return isinstance(json.loads(bytes(payload).decode("utf-8")).get("error"), dict)
    except (UnicodeDecodeError, json.JSONDecodeError, AttributeError):
        return False


def decode_capture_error(payload: bytes) -> str:
    """The client side: ``"code: message"`` of an error reply to a capture."""
    try:
        err = json.loads(bytes(payload).decode("utf-8"))["error"]
        return f"{err['code']}: {err['message']}"
    except (UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError):
        text = bytes(payload)[:200].decode("utf-8", "replace")
        if text and text.isprintable() and "\ufffd" not in text:
            return f"an error reply that is not the camera's: {text!r}"  # e.g. Zenoh's own "Timeout"
        return f"an unreadable error reply ({len(payload)} bytes)"
