"""Disparity of a rectified pair (OpenCV StereoSGBM) and, for raw frames, rectification with
the stereo calibration (hardware.md: stereoRectify -> initUndistortRectifyMap -> remap)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from placebot.devices.camera import StereoFrame, StereoIntrinsics
from placebot.perception.config import PerceptionConfig
from placebot.perception.errors import CalibrationError, PerceptionError


def _gray(img: np.ndarray) -> np.ndarray:
    return img if img.ndim == 2 else cv2.cvtColor(img, cv2.COLOR_RGB2GRAY)


def disparity(left: np.ndarray, right: np.ndarray, cfg: PerceptionConfig) -> np.ndarray:
    """SGBM disparity (H,W) float32 [px] of a rectified pair; NaN where it found no match."""
    if left.shape != right.shape:
        raise PerceptionError(f"left {left.shape} and right {right.shape} images differ in size", "bad_frame")
    b = cfg.block_size
    channels = 1
    sgbm = cv2.StereoSGBM_create(  # type: ignore[attr-defined]
        minDisparity=0,
        numDisparities=cfg.num_disparities,
        blockSize=b,
        P1=8 * channels * b * b,
        P2=32 * channels * b * b,
        disp12MaxDiff=1,
        uniquenessRatio=5,
        speckleWindowSize=100,
        speckleRange=2,
        mode=cv2.STEREO_SGBM_MODE_SGBM_3WAY,
    )
    d = sgbm.compute(_gray(left), _gray(right)).astype(np.float32) / 16.0  # SGBM returns x16
    d[d <= 0.0] = np.nan
    return d


@dataclass(frozen=True, eq=False)
class StereoCalibration:
    """A stereo calibration (OpenCV FileStorage: K1, D1, K2, D2, R, T [m], image size)."""

    K1: np.ndarray
    D1: np.ndarray
    K2: np.ndarray
    D2: np.ndarray
    R: np.ndarray
    T: np.ndarray


def read_calibration(path: str | Path) -> StereoCalibration:
    """Read ``K1, D1, K2, D2, R, T`` from an OpenCV YAML file; ``CalibrationError`` naming
    what is missing."""
    p = Path(path)
    if not p.is_file():
        raise CalibrationError(f"the stereo calibration file {str(p)!r} does not exist")
    fs = cv2.FileStorage(str(p), cv2.FILE_STORAGE_READ)
    try:
        mats = {k: fs.getNode(k).mat() for k in ("K1", "D1", "K2", "D2", "R", "T")}
    finally:
        fs.release()
    missing = [k for k, v in mats.items() if v is None]
    if missing:
        raise CalibrationError(f"{str(p)!r} lacks {', '.join(missing)}; a stereo calibration has K1, D1, K2, D2, R, T")
    return StereoCalibration(**{k: np.asarray(v, dtype=float) for k, v in mats.items()})


def rectify(
    frame: StereoFrame, calibration: StereoCalibration | None
) -> tuple[np.ndarray, np.ndarray, StereoIntrinsics]:
    """The rectified pair and its pinhole intrinsics: a rectified frame as it is, a raw frame
    through the calibration (``CalibrationError`` without one)."""
    if frame.rectified:
        if frame.intrinsics is None:
            raise PerceptionError("a rectified frame came without its intrinsics", "bad_frame")
        return frame.left, frame.right, frame.intrinsics
    if calibration is None:
        raise CalibrationError(
            "the camera sent raw (unrectified) images and no stereo calibration is configured "
            "([camera] calibration = FILE from `placebot calibrate stereo`)"
        )
    c = calibration
    h, w = frame.left.shape[:2]
    R1, R2, P1, P2, _, _, _ = cv2.stereoRectify(c.K1, c.D1, c.K2, c.D2, (w, h), c.R, c.T, alpha=0)
    m1 = cv2.initUndistortRectifyMap(c.K1, c.D1, R1, P1, (w, h), cv2.CV_32FC1)
    m2 = cv2.initUndistortRectifyMap(c.K2, c.D2, R2, P2, (w, h), cv2.CV_32FC1)
    left = cv2.remap(frame.left, m1[0], m1[1], cv2.INTER_LINEAR)
    right = cv2.remap(frame.right, m2[0], m2[1], cv2.INTER_LINEAR)
    k = StereoIntrinsics(
        fx=float(P1[0, 0]),
        fy=float(P1[1, 1]),
        cx=float(P1[0, 2]),
        cy=float(P1[1, 2]),
        baseline_m=float(-P2[0, 3] / P2[0, 0]),
    )
    return left, right, k
