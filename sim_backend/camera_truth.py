"""The simulated camera's ground truth (``{prefix}/sim/camera/ground_truth``, sim only): the
left view's depth and segmentation of the last frame, and the poses it was rendered at.

Binary, like a frame: a 4-byte big-endian length N, N bytes of UTF-8 JSON header (``seq``,
``stamp_s``, ``width``, ``height``, ``T_base_camera``, ``T_base_area``, ``T_base_object``,
``area``, ``object``, ``labels``: body id -> ``table``, ``floor``, ``area``, ``object`` or
``robot``), then the depth as float32 [m] (inf where nothing is) and the body ids as int32
(-1: none), both row-major little-endian. The daemon never reads it.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass
from typing import Any

import numpy as np

from sim_backend.errors import SimError

_LEN = struct.Struct(">I")


@dataclass(frozen=True, eq=False)
class CameraTruth:
    header: dict[str, Any]
    depth_m: np.ndarray
    uid: np.ndarray

    def mask(self, label: str) -> np.ndarray:
        """Pixels (H,W) bool that show the body labelled ``label`` (``area``, ``object``, ...)."""
        ids = [int(k) for k, v in self.header["labels"].items() if v == label]
        return np.isin(self.uid, ids)

    def pose(self, name: str) -> np.ndarray:
        return np.asarray(self.header[name], dtype=float)


def encode_truth(header: dict[str, Any], depth_m: np.ndarray, uid: np.ndarray) -> bytes:
    h = dict(header, width=int(depth_m.shape[1]), height=int(depth_m.shape[0]))
    text = json.dumps(h, separators=(",", ":")).encode()
    return b"".join((_LEN.pack(len(text)), text, depth_m.astype("<f4").tobytes(), uid.astype("<i4").tobytes()))


def decode_truth(payload: bytes) -> CameraTruth:
    if len(payload) < 4:
        raise SimError(f"camera ground truth is truncated: {len(payload)} bytes")
    (n,) = _LEN.unpack_from(payload, 0)
    try:
        header = json.loads(bytes(payload[4 : 4 + n]).decode())
        w, h = int(header["width"]), int(header["height"])
    except (ValueError, KeyError, TypeError) as exc:
        raise SimError(f"camera ground truth header is unreadable: {exc}") from exc
    body = np.frombuffer(payload, dtype=np.uint8, offset=4 + n)
    if body.size != 8 * w * h:
        raise SimError(f"camera ground truth has {body.size} image bytes, expected {8 * w * h}")
    depth = body[: 4 * w * h].view("<f4").reshape(h, w).astype(np.float32)
    uid = body[4 * w * h :].view("<i4").reshape(h, w).astype(np.int32)
    return CameraTruth(header, depth, uid)
