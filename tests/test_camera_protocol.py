"""The camera frame format (placebot.devices.camera_protocol): round trips, sizes, and clear
errors for truncated or corrupt payloads."""

import json
import struct

import jsonschema
import numpy as np
import pytest

from placebot.devices.camera import StereoFrame, StereoIntrinsics
from placebot.devices.camera_protocol import (
    CAPTURE_ERROR_CODES,
    FRAME_HEADER_SCHEMA,
    MAX_HEADER_BYTES,
    CameraKeys,
    FrameHeader,
    decode_capture_error,
    decode_frame,
    decode_header,
    encode_capture_error,
    encode_frame,
    encode_stereo_frame,
    make_header,
)
from placebot.devices.errors import CameraError, CameraProtocolError, DeviceError

INTR = StereoIntrinsics(fx=493.0, fy=493.0, cx=323.5, cy=243.5, baseline_m=0.12)


def pair(h=6, w=8, channels=1, seed=0):
    rng = np.random.default_rng(seed)
    shape = (h, w) if channels == 1 else (h, w, channels)
    return rng.integers(0, 256, shape, dtype=np.uint8), rng.integers(0, 256, shape, dtype=np.uint8)


def payload(header: dict, left: bytes, right: bytes) -> bytes:
    text = json.dumps(header).encode()
    return struct.pack(">I", len(text)) + text + left + right


def good_header(**over):
    h = make_header(*pair(), stamp_s=1.5, seq=3, intrinsics=INTR, rectified=True).model_dump()
    h.update(over)
    return h


def test_keys():
    k = CameraKeys(prefix="p", camera="cam")
    assert (k.stereo, k.capture, k.alive, k.sim_ground_truth) == (
        "p/cam/stereo",
        "p/cam/capture",
        "p/cam/alive",
        "p/sim/camera/ground_truth",
    )
    assert CameraKeys().stereo == "placebot/camera/stereo"


@pytest.mark.parametrize("channels,encoding", [(1, "mono8"), (3, "rgb8")])
def test_a_frame_round_trips_byte_for_byte(channels, encoding):
    left, right = pair(channels=channels)
    frame = StereoFrame(stamp_s=2.25, left=left, right=right, seq=7, rectified=False, intrinsics=INTR)
    data = encode_stereo_frame(frame)
    (n,) = struct.unpack(">I", data[:4])
    header = json.loads(data[4 : 4 + n])
    jsonschema.validate(header, FRAME_HEADER_SCHEMA)
    assert header["encoding"] == encoding and header["left_bytes"] == left.nbytes == header["right_bytes"]
    assert (header["width"], header["height"]) == (8, 6)
    assert data[4 + n :] == left.tobytes() + right.tobytes()
    back = decode_frame(data)
    assert np.array_equal(back.left, left) and np.array_equal(back.right, right)
    assert (back.stamp_s, back.seq, back.rectified, back.intrinsics) == (2.25, 7, False, INTR)
    assert encode_stereo_frame(back) == data


def test_the_layout_is_the_documented_one():
    """A payload written by hand from the contract decodes: big-endian length, JSON, left, right."""
    left = np.arange(12, dtype=np.uint8).reshape(3, 4)
    right = left[::-1].copy()
    h = good_header(width=4, height=3, left_bytes=12, right_bytes=12, stamp_s=1)
    f = decode_frame(payload(h, left.tobytes(), right.tobytes()))
    assert np.array_equal(f.left, left) and np.array_equal(f.right, right) and f.stamp_s == 1.0


@pytest.mark.parametrize(
    "data,message",
    [
        (b"", "camera frame is truncated: 0 bytes, shorter than its 4-byte header length"),
        (b"\x00\x00", "camera frame is truncated: 2 bytes, shorter than its 4-byte header length"),
        (b"\x00\x00\x00\x00", "camera frame header length 0 is outside 1..65536 bytes"),
        (struct.pack(">I", MAX_HEADER_BYTES + 1), "camera frame header length 65537 is outside 1..65536 bytes"),
        (struct.pack(">I", 100) + b"{}", "camera frame is truncated: its header needs 100 bytes, only 2 follow"),
        (struct.pack(">I", 2) + b"\xff\xfe", "camera frame header is not UTF-8 (byte 0)"),
        (struct.pack(">I", 3) + b"{x}", "camera frame header is not JSON: Expecting property name enclosed"),
        (struct.pack(">I", 2) + b"[]", "camera frame header must be a JSON object, got list"),
    ],
)
def test_truncated_and_corrupt_payloads(data, message):
    with pytest.raises(CameraProtocolError) as e:
        decode_frame(data)
    assert str(e.value).startswith(message)
    assert isinstance(e.value, CameraError) and isinstance(e.value, DeviceError)


def test_image_bytes_that_do_not_add_up():
    left, right = pair()
    data = encode_frame(FrameHeader(**good_header()), left, right)
    header, offset = decode_header(data)
    n = len(data)
    assert n == offset + 96 and header.left_bytes == 48
    with pytest.raises(CameraProtocolError) as e:
        decode_frame(data[:-1])
    assert (
        str(e.value) == f"camera frame is truncated: {n - 1} bytes, its header says {n} ({offset} + left 48 + right 48)"
    )
    with pytest.raises(CameraProtocolError, match=rf"^camera frame is too long: {n + 1} bytes, its header says {n} "):
        decode_frame(data + b"\x00")


@pytest.mark.parametrize(
    "over,message",
    [
        ({"encoding": "bgr8"}, "encoding: Input should be 'mono8' or 'rgb8'"),
        ({"width": 0}, "width: Input should be greater than 0"),
        ({"seq": -1}, "seq: Input should be greater than or equal to 0"),
        ({"seq": True}, "seq: Input should be a valid integer"),
        ({"width": "8"}, "width: Input should be a valid integer"),
        ({"rectified": 1}, "rectified: Input should be a valid boolean"),
        ({"fx": -1.0}, "fx: Input should be greater than 0"),
        ({"baseline_m": 0}, "baseline_m: Input should be greater than 0"),
        ({"left_bytes": 47}, "left_bytes is 47 but a 8x6 mono8 image has 48 bytes"),
        ({"encoding": "rgb8"}, "left_bytes is 48 but a 8x6 rgb8 image has 144 bytes"),
        ({"exposure_us": 10}, "exposure_us: unknown field; accepted: 'stamp_s', 'seq', 'width'"),
    ],
)
def test_corrupt_headers_name_the_field(over, message):
    left, right = pair()
    with pytest.raises(CameraProtocolError) as e:
        decode_frame(payload(good_header(**over), left.tobytes(), right.tobytes()))
    assert str(e.value).startswith("camera frame header: ")
    assert message in str(e.value)


def test_missing_fields_and_non_finite_numbers():
    left, right = pair()
    h = good_header()
    del h["fy"]
    with pytest.raises(CameraProtocolError, match="^camera frame header: fy: missing$"):
        decode_frame(payload(h, left.tobytes(), right.tobytes()))
    text = json.dumps(good_header()).replace('"stamp_s": 1.5', '"stamp_s": NaN').encode()
    with pytest.raises(CameraProtocolError, match="^camera frame header holds NaN; numbers must be finite$"):
        decode_frame(struct.pack(">I", len(text)) + text + left.tobytes() + right.tobytes())
    text = json.dumps(good_header()).replace('"stamp_s": 1.5', '"stamp_s": 1.5, "stamp_s": 2').encode()
    with pytest.raises(CameraProtocolError, match="^camera frame header has the key 'stamp_s' twice$"):
        decode_frame(struct.pack(">I", len(text)) + text + left.tobytes() + right.tobytes())


def test_encoding_refuses_images_that_do_not_match():
    left, right = pair()
    with pytest.raises(CameraProtocolError, match=r"left \(6, 8\) and right \(6, 9\) images must have the same shape"):
        make_header(left, np.zeros((6, 9), np.uint8), stamp_s=0, seq=0, intrinsics=INTR, rectified=True)
    with pytest.raises(CameraProtocolError, match="the left image must be uint8, got float32"):
        make_header(left.astype(np.float32), right, stamp_s=0, seq=0, intrinsics=INTR, rectified=True)
    with pytest.raises(CameraProtocolError, match=r"must be \(H,W\) mono8 or \(H,W,3\) rgb8, got shape \(6, 8, 4\)"):
        make_header(np.zeros((6, 8, 4), np.uint8), right, stamp_s=0, seq=0, intrinsics=INTR, rectified=True)
    with pytest.raises(CameraProtocolError, match=r"the right image is uint8 \(6, 7\), the header says uint8 \(6, 8\)"):
        encode_frame(FrameHeader(**good_header()), left, right[:, :7])
    with pytest.raises(CameraProtocolError, match="a frame needs its intrinsics"):
        encode_stereo_frame(StereoFrame(stamp_s=0, left=left, right=right))
    with pytest.raises(CameraProtocolError, match="stamp_s: Input should be a finite number"):
        make_header(left, right, stamp_s=float("inf"), seq=0, intrinsics=INTR, rectified=True)


def test_capture_errors():
    assert decode_capture_error(encode_capture_error("busy", "one at a time")) == "busy: one at a time"
    assert decode_capture_error(b"\xff") == "an unreadable error reply (1 bytes)"
    with pytest.raises(CameraProtocolError, match="unknown capture error code 'oops'; valid: 'busy', 'fault'"):
        encode_capture_error("oops", "")
    assert set(CAPTURE_ERROR_CODES) == {"busy", "fault"}


def test_the_document_describes_the_camera_node():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "protocol.md").read_text()
    k = CameraKeys(prefix="{prefix}", camera="{camera}")
    for key in (k.stereo, k.capture, k.alive, k.sim_ground_truth):
        assert f"`{key}`" in text, key
    for field in FrameHeader.model_fields:
        assert f"`{field}`" in text, field
