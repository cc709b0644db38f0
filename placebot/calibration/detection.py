"""Finding the board in one image: ChArUco corners with ``cv2.aruco.CharucoDetector``, or the
inner corners of a chessboard (``cv2.findChessboardCornersSB``) as a fallback.

A chessboard looks the same turned by 180 degrees, so its corners are put in the order whose
first corner is nearer the image's top-left: the left and right images of a stereo pair then
agree; a chessboard is fit for stereo calibration, not for hand-eye (use ChArUco there).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from placebot.calibration.board import BoardSpec


@dataclass(frozen=True, eq=False)
class Detection:
    """The board's corners found in one image: ``ids`` (N,) into :attr:`BoardSpec.corners_m`,
    ``image_points`` (N, 2) [px], ``object_points`` (N, 3) [m, board frame], the image's
    ``image_size`` (width, height) [px]."""

    ids: np.ndarray
    image_points: np.ndarray
    object_points: np.ndarray
    image_size: tuple[int, int]

    @property
    def count(self) -> int:
        return len(self.ids)


def image_size(image: np.ndarray) -> tuple[int, int]:
    """(width, height) [px] of an image array."""
    return int(image.shape[1]), int(image.shape[0])


def to_gray(image: np.ndarray) -> np.ndarray:
    """A uint8 grey image from a grey (H, W) or RGB (H, W, 3) one."""
    if image.ndim == 3:
        return cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    return image


def _empty(board: BoardSpec, size: tuple[int, int]) -> Detection:
    return Detection(np.zeros(0, np.int32), np.zeros((0, 2)), np.zeros((0, 3)), size)


class BoardDetector:
    """Detects a :class:`BoardSpec` in images (one OpenCV detector, reused)."""

    def __init__(self, board: BoardSpec) -> None:
        self.board = board
        if board.kind == "charuco":
            params = cv2.aruco.CharucoParameters()
            params.minMarkers = 1
            det_params = cv2.aruco.DetectorParameters()
            det_params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_NONE
            self._charuco = cv2.aruco.CharucoDetector(board.cv_board(), params, det_params)

    def detect(self, image: np.ndarray) -> Detection:
        """The board's corners in ``image`` (grey or RGB uint8); an empty detection if none."""
        gray = to_gray(image)
        size = image_size(gray)
        if self.board.kind == "charuco":
            corners, ids, _, _ = self._charuco.detectBoard(gray)
            if ids is None or len(ids) == 0:
                return _empty(self.board, size)
            ids = ids.ravel().astype(np.int32)
            pts = corners.reshape(-1, 2).astype(np.float64)
        else:
            pattern = (self.board.squares_x - 1, self.board.squares_y - 1)
            found, corners = cv2.findChessboardCornersSB(gray, pattern, flags=cv2.CALIB_CB_ACCURACY)
            if not found:
                return _empty(self.board, size)
            pts = corners.reshape(-1, 2).astype(np.float64)
            if pts[0].sum() > pts[-1].sum():
                pts = pts[::-1].copy()
            ids = np.arange(len(pts), dtype=np.int32)
        return Detection(ids, pts, self.board.corners_m[ids], size)
