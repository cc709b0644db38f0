"""The stereo calibration as an OpenCV FileStorage YAML file (``cv2.FileStorage`` reads it).

Keys: ``image_width``, ``image_height`` [px]; ``K1``, ``D1``, ``K2``, ``D2`` (each camera's
matrix [px] and distortion k1 k2 p1 p2 k3); ``R``, ``T`` (left to right, T [m]); ``E``, ``F``;
``R1``, ``R2``, ``P1``, ``P2``, ``Q`` (rectification, ``cv2.stereoRectify``); ``rms_px``,
``rms_left_px``, ``rms_right_px``; ``calibrated_at`` (UTC, ISO 8601) and ``board``. After
hand-eye calibration also ``T_base_camera`` (the left camera's optical frame in the robot's base
frame [m]), ``T_tool_board``, ``hand_eye_rms_px`` and ``hand_eye_at``: the daemon's ``[camera]
T_base_camera`` must equal the file's, else the calibration is stale.

Doubles are written with 17 significant digits: read back, every number is bit-identical.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from placebot.calibration.errors import CalibrationFileError
from placebot.calibration.files.opencv_errors import reason as _reason
from placebot.calibration.stereo import CameraModel, StereoCalibration
from placebot.io.atomic import write_text_atomic

MATRICES: dict[str, tuple[int, int]] = {
    "K1": (3, 3),
    "D1": (1, 5),
    "K2": (3, 3),
    "D2": (1, 5),
    "R": (3, 3),
    "T": (3, 1),
    "E": (3, 3),
    "F": (3, 3),
    "R1": (3, 3),
    "R2": (3, 3),
    "P1": (3, 4),
    "P2": (3, 4),
    "Q": (4, 4),
}
HAND_EYE_MATRICES = ("T_base_camera", "T_tool_board")


@dataclass(frozen=True, eq=False)
class HandEyeRecord:
    """The hand-eye part of the file: ``T_base_camera``, ``T_tool_board`` [m], the RMS
    reprojection error [px] and when it was solved (UTC, ISO 8601)."""

    T_base_camera: np.ndarray
    T_tool_board: np.ndarray
    rms_px: float
    solved_at: str


@dataclass(frozen=True, eq=False)
class StereoFile:
    """A stereo calibration file's contents."""

    calibration: StereoCalibration
    calibrated_at: str
    board: str
    hand_eye: HandEyeRecord | None = None


def stereo_yaml_text(content: StereoFile) -> str:
    """The FileStorage YAML text of ``content``."""
    cal = content.calibration
    fs = cv2.FileStorage("calibration.yaml", cv2.FILE_STORAGE_WRITE | cv2.FILE_STORAGE_MEMORY)
    fs.write("image_width", int(cal.image_size[0]))
    fs.write("image_height", int(cal.image_size[1]))
    values = {
        "K1": cal.left.K,
        "D1": cal.left.D,
        "K2": cal.right.K,
        "D2": cal.right.D,
        "R": cal.R,
        "T": cal.T,
        "E": cal.E,
        "F": cal.F,
        "R1": cal.R1,
        "R2": cal.R2,
        "P1": cal.P1,
        "P2": cal.P2,
        "Q": cal.Q,
    }
    for key, shape in MATRICES.items():
        fs.write(key, np.asarray(values[key], dtype=np.float64).reshape(shape))
    fs.write("rms_px", float(cal.rms_px))
    fs.write("rms_left_px", float(cal.left.rms_px))
    fs.write("rms_right_px", float(cal.right.rms_px))
    fs.write("calibrated_at", content.calibrated_at)
    fs.write("board", content.board)
    if content.hand_eye is not None:
        he = content.hand_eye
        fs.write("T_base_camera", np.asarray(he.T_base_camera, np.float64))
        fs.write("T_tool_board", np.asarray(he.T_tool_board, np.float64))
        fs.write("hand_eye_rms_px", float(he.rms_px))
        fs.write("hand_eye_at", he.solved_at)
    return fs.releaseAndGetString()


def write_stereo_yaml(path: str | Path, content: StereoFile) -> Path:
    """Write ``content`` to ``path`` atomically."""
    return write_text_atomic(path, stereo_yaml_text(content))


def _open(path: Path, what: str) -> cv2.FileStorage:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise CalibrationFileError(
            f"{what} {str(path)!r} does not exist; run 'placebot calibrate stereo' (and then 'hand-eye') first"
        ) from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise CalibrationFileError(f"{what} {str(path)!r} cannot be read: {exc}") from exc
    try:
        fs = cv2.FileStorage(text, cv2.FILE_STORAGE_READ | cv2.FILE_STORAGE_MEMORY)
    except (cv2.error, SystemError) as exc:  # OpenCV's parser errors surface as either
        raise CalibrationFileError(f"{what} {str(path)!r} is not an OpenCV YAML file: {_reason(exc)}") from exc
    if not fs.isOpened():
        raise CalibrationFileError(f"{what} {str(path)!r} is not an OpenCV YAML file")
    return fs


def _matrix(fs: cv2.FileStorage, key: str, shape: tuple[int, int], path: Path) -> np.ndarray:
    node = fs.getNode(key)
    m = None if node.empty() else node.mat()
    if m is None or m.shape != shape:
        got = "missing" if m is None else f"{m.shape[0]}x{m.shape[1]}"
        raise CalibrationFileError(f"{str(path)!r}: {key} must be a {shape[0]}x{shape[1]} matrix, got {got}")
    if not np.all(np.isfinite(m)):
        raise CalibrationFileError(f"{str(path)!r}: {key} has non-finite entries")
    return m.astype(np.float64)


def _number(fs: cv2.FileStorage, key: str, path: Path) -> float:
    node = fs.getNode(key)
    if node.empty() or not node.isReal() and not node.isInt():
        raise CalibrationFileError(f"{str(path)!r}: {key} must be a number")
    return float(node.real())


def read_stereo_yaml(path: str | Path) -> StereoFile:
    """The contents of a stereo calibration file; :class:`CalibrationFileError` naming the file
    and the key when it is missing, unreadable or malformed."""
    p = Path(path)
    fs = _open(p, "stereo calibration file")
    size = (int(_number(fs, "image_width", p)), int(_number(fs, "image_height", p)))
    m = {key: _matrix(fs, key, shape, p) for key, shape in MATRICES.items()}
    rms = _number(fs, "rms_px", p)
    left = CameraModel(m["K1"], m["D1"].ravel(), size, _number(fs, "rms_left_px", p))
    right = CameraModel(m["K2"], m["D2"].ravel(), size, _number(fs, "rms_right_px", p))
    cal = StereoCalibration(
        left, right, m["R"], m["T"].ravel(), m["E"], m["F"], m["R1"], m["R2"], m["P1"], m["P2"], m["Q"], rms
    )
    hand_eye = None
    if not fs.getNode("T_base_camera").empty():
        hand_eye = HandEyeRecord(
            _matrix(fs, "T_base_camera", (4, 4), p),
            _matrix(fs, "T_tool_board", (4, 4), p),
            _number(fs, "hand_eye_rms_px", p),
            fs.getNode("hand_eye_at").string(),
        )
    return StereoFile(cal, fs.getNode("calibrated_at").string(), fs.getNode("board").string(), hand_eye)
