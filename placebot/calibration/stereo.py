"""Stereo calibration: each camera's intrinsics (``cv2.calibrateCamera``), then the pair's
extrinsics refined with them (``cv2.stereoCalibrate``), then rectification
(``cv2.stereoRectify``).

Frames: ``R``, ``T`` take a point from the left camera's frame to the right's
(``p_right = R p_left + T``, T [m]); ``R1``/``R2`` rotate each camera's frame into its rectified
frame; ``P1``/``P2`` project rectified points [px]; ``Q`` maps (u, v, disparity, 1) to the left
rectified frame [m] (``cv2.reprojectImageTo3D``). OpenCV's optical frames: x right, y down,
z forward.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from placebot.calibration.detection import Detection
from placebot.calibration.errors import DegenerateInputError

MIN_VIEWS = 3
MIN_POINTS_PER_VIEW = 6


class StereoOptions(BaseModel):
    """How the cameras are modelled."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    fix_k3: bool = Field(default=True, description="keep the third radial coefficient at 0 (few views overfit it)")
    zero_tangential: bool = Field(default=False, description="keep p1, p2 at 0")
    rectify_alpha: float = Field(
        default=0.0, ge=-1.0, le=1.0, description="stereoRectify's alpha: 0 only valid pixels, 1 all pixels"
    )

    @property
    def flags(self) -> int:
        f = cv2.CALIB_FIX_K3 if self.fix_k3 else 0
        return f | (cv2.CALIB_ZERO_TANGENT_DIST if self.zero_tangential else 0)


@dataclass(frozen=True, eq=False)
class CameraModel:
    """One camera: ``K`` (3,3) [px], ``D`` (5,) (k1 k2 p1 p2 k3), ``image_size`` (w, h) [px],
    and the RMS reprojection error [px] of its own calibration."""

    K: np.ndarray
    D: np.ndarray
    image_size: tuple[int, int]
    rms_px: float


@dataclass(frozen=True, eq=False)
class StereoCalibration:
    """A calibrated, rectified stereo pair (see the module's frames); ``rms_px`` is
    stereoCalibrate's RMS reprojection error over both cameras [px]."""

    left: CameraModel
    right: CameraModel
    R: np.ndarray
    T: np.ndarray
    E: np.ndarray
    F: np.ndarray
    R1: np.ndarray
    R2: np.ndarray
    P1: np.ndarray
    P2: np.ndarray
    Q: np.ndarray
    rms_px: float

    @property
    def image_size(self) -> tuple[int, int]:
        return self.left.image_size

    @property
    def baseline_m(self) -> float:
        """Distance between the optical centres [m]."""
        return float(np.linalg.norm(self.T))


def check_image_sizes(sizes: list[tuple[int, int]], names: list[str]) -> tuple[int, int]:
    """The one image size of all views; :class:`DegenerateInputError` naming the odd ones."""
    if not sizes:
        raise DegenerateInputError("no views were given; capture or record at least 15 views of the board")
    values, counts = np.unique(np.asarray(sizes), axis=0, return_counts=True)
    if len(values) > 1:
        common = tuple(int(v) for v in values[np.argmax(counts)])
        odd = [f"{n!r} ({w}x{h})" for n, (w, h) in zip(names, sizes) if (w, h) != common][:5]
        raise DegenerateInputError(
            f"inconsistent image sizes: most views are {common[0]}x{common[1]} px but {', '.join(odd)} "
            "differ; every view must come from the same camera in the same video mode"
        )
    return int(values[0][0]), int(values[0][1])


def _points(dets: list[Detection]) -> tuple[list[np.ndarray], list[np.ndarray]]:
    obj = [d.object_points.astype(np.float32).reshape(-1, 1, 3) for d in dets]
    img = [d.image_points.astype(np.float32).reshape(-1, 1, 2) for d in dets]
    return obj, img


def calibrate_camera(dets: list[Detection], size: tuple[int, int], options: StereoOptions) -> CameraModel:
    """One camera's intrinsics from its views' detections."""
    usable = [d for d in dets if d.count >= MIN_POINTS_PER_VIEW]
    if len(usable) < MIN_VIEWS:
        raise DegenerateInputError(
            f"only {len(usable)} views show at least {MIN_POINTS_PER_VIEW} corners; need at least {MIN_VIEWS} "
            "(15 or more, the board tilted and in every part of the image, is better)"
        )
    obj, img = _points(usable)
    rms, K, D, _, _ = cv2.calibrateCamera(obj, img, size, None, None, flags=options.flags)
    return CameraModel(K, D.ravel()[:5].copy(), size, float(rms))


def common_corners(a: Detection, b: Detection) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Object points and both images' points of the corners two detections share."""
    _, ia, ib = np.intersect1d(a.ids, b.ids, return_indices=True)
    return a.object_points[ia], a.image_points[ia], b.image_points[ib]


def calibrate_stereo(left: list[Detection], right: list[Detection], options: StereoOptions) -> StereoCalibration:
    """The stereo pair from detections of the same views in the left and right images."""
    size = check_image_sizes([d.image_size for d in left + right], [f"view {i}" for i in range(len(left + right))])
    cam_l = calibrate_camera(left, size, options)
    cam_r = calibrate_camera(right, size, options)
    obj, pl, pr = [], [], []
    for a, b in zip(left, right):
        o, ua, ub = common_corners(a, b)
        if len(o) >= MIN_POINTS_PER_VIEW:
            obj.append(o.astype(np.float32).reshape(-1, 1, 3))
            pl.append(ua.astype(np.float32).reshape(-1, 1, 2))
            pr.append(ub.astype(np.float32).reshape(-1, 1, 2))
    if len(obj) < MIN_VIEWS:
        raise DegenerateInputError(
            f"only {len(obj)} views show at least {MIN_POINTS_PER_VIEW} of the same corners in both cameras; need "
            f"at least {MIN_VIEWS}: hold the board where both cameras see it"
        )
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-12)
    flags = cv2.CALIB_USE_INTRINSIC_GUESS | options.flags
    out = cv2.stereoCalibrate(
        obj, pl, pr, cam_l.K.copy(), cam_l.D.copy(), cam_r.K.copy(), cam_r.D.copy(), size, flags=flags, criteria=crit
    )
    rms, K1, D1, K2, D2, R, T, E, F = out[:9]
    R1, R2, P1, P2, Q, _, _ = cv2.stereoRectify(
        K1, D1, K2, D2, size, R, T, flags=cv2.CALIB_ZERO_DISPARITY, alpha=options.rectify_alpha
    )
    return StereoCalibration(
        left=CameraModel(K1, D1.ravel()[:5].copy(), size, cam_l.rms_px),
        right=CameraModel(K2, D2.ravel()[:5].copy(), size, cam_r.rms_px),
        R=R,
        T=T.ravel().copy(),
        E=E,
        F=F,
        R1=R1,
        R2=R2,
        P1=P1,
        P2=P2,
        Q=Q,
        rms_px=float(rms),
    )
