"""Each camera's calibration as a ROS ``camera_info`` YAML file (what ``camera_calibration``
writes and ``camera_info_manager`` reads): image size, ``camera_matrix`` (K), ``plumb_bob``
``distortion_coefficients`` (D), ``rectification_matrix`` (R1 or R2) and ``projection_matrix``
(P1 or P2). Numbers are written with Python's shortest round-trip repr: read back, they are
bit-identical."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from placebot.calibration.errors import CalibrationFileError
from placebot.calibration.files.opencv_errors import reason as _reason
from placebot.calibration.stereo import StereoCalibration
from placebot.io.atomic import write_text_atomic


@dataclass(frozen=True, eq=False)
class CameraInfo:
    """One camera's ``camera_info``: ``K`` (3,3), ``D`` (5,), ``R`` (3,3), ``P`` (3,4), image
    ``width``/``height`` [px] and the camera's name."""

    camera_name: str
    width: int
    height: int
    K: np.ndarray
    D: np.ndarray
    R: np.ndarray
    P: np.ndarray


def camera_infos(cal: StereoCalibration) -> tuple[CameraInfo, CameraInfo]:
    """The left and right cameras' ``camera_info`` of a stereo calibration."""
    w, h = cal.image_size
    return (
        CameraInfo("left", w, h, cal.left.K, cal.left.D, cal.R1, cal.P1),
        CameraInfo("right", w, h, cal.right.K, cal.right.D, cal.R2, cal.P2),
    )


def _block(name: str, m: np.ndarray) -> str:
    m = np.asarray(m, dtype=np.float64)
    rows, cols = (1, m.size) if m.ndim == 1 else m.shape
    data = ", ".join(repr(float(x)) for x in m.ravel())
    return f"{name}:\n  rows: {rows}\n  cols: {cols}\n  data: [{data}]\n"


def camera_info_text(info: CameraInfo) -> str:
    """The YAML text of ``info``."""
    return (
        f"image_width: {info.width}\nimage_height: {info.height}\ncamera_name: {info.camera_name}\n"
        + _block("camera_matrix", info.K)
        + "distortion_model: plumb_bob\n"
        + _block("distortion_coefficients", np.asarray(info.D).ravel())
        + _block("rectification_matrix", info.R)
        + _block("projection_matrix", info.P)
    )


def write_camera_info(path: str | Path, info: CameraInfo) -> Path:
    """Write ``info`` to ``path`` atomically."""
    return write_text_atomic(path, camera_info_text(info))


def _read_block(fs: cv2.FileStorage, name: str, shape: tuple[int, int], path: Path) -> np.ndarray:
    node = fs.getNode(name)
    data = node.getNode("data") if not node.empty() else node
    rows, cols = (int(node.getNode(k).real()) if not node.empty() else 0 for k in ("rows", "cols"))
    if node.empty() or data.empty() or (rows, cols) != shape or data.size() != rows * cols:
        raise CalibrationFileError(f"{str(path)!r}: {name} must be a {shape[0]}x{shape[1]} block (rows, cols, data)")
    values = np.array([data.at(i).real() for i in range(data.size())], dtype=np.float64)
    return values.reshape(shape)


def read_camera_info(path: str | Path) -> CameraInfo:
    """A ``camera_info`` file's contents; :class:`CalibrationFileError` naming what is wrong."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise CalibrationFileError(f"camera_info file {str(p)!r} does not exist") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise CalibrationFileError(f"camera_info file {str(p)!r} cannot be read: {exc}") from exc
    try:
        fs = cv2.FileStorage(text, cv2.FILE_STORAGE_READ | cv2.FILE_STORAGE_MEMORY)
    except (cv2.error, SystemError) as exc:  # OpenCV's parser errors surface as either
        raise CalibrationFileError(f"camera_info file {str(p)!r} is not YAML: {_reason(exc)}") from exc
    model = fs.getNode("distortion_model").string()
    if model != "plumb_bob":
        raise CalibrationFileError(f"{str(p)!r}: distortion_model is {model!r}; accepted: 'plumb_bob'")
    return CameraInfo(
        fs.getNode("camera_name").string(),
        int(fs.getNode("image_width").real()),
        int(fs.getNode("image_height").real()),
        _read_block(fs, "camera_matrix", (3, 3), p),
        _read_block(fs, "distortion_coefficients", (1, 5), p).ravel(),
        _read_block(fs, "rectification_matrix", (3, 3), p),
        _read_block(fs, "projection_matrix", (3, 4), p),
    )
