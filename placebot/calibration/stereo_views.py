"""Stereo calibration from image pairs: detect the board in both images, reject the views that
do not help (with their reasons), calibrate, and draw the coverage of the kept views."""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from placebot.calibration.board import BoardSpec
from placebot.calibration.coverage import coverage_picture
from placebot.calibration.detection import BoardDetector, Detection, image_size
from placebot.calibration.errors import DegenerateInputError
from placebot.calibration.stereo import MIN_VIEWS, StereoCalibration, StereoOptions, calibrate_stereo, check_image_sizes
from placebot.calibration.views import ViewFilter, ViewVerdict, select_views

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class StereoPair:
    """One recorded view: its ``name`` and the ``left`` and ``right`` images (uint8)."""

    name: str
    left: np.ndarray
    right: np.ndarray


@dataclass(frozen=True, eq=False)
class StereoRun:
    """The calibration, the verdict on every view, and the coverage picture (RGB, left | right)."""

    calibration: StereoCalibration
    verdicts: list[ViewVerdict]
    coverage: np.ndarray

    @property
    def kept(self) -> int:
        return sum(v.kept for v in self.verdicts)


def reasons_summary(verdicts: list[ViewVerdict], limit: int = 5) -> str:
    """The first ``limit`` rejections as ``'name': reason`` pairs."""
    parts = [f"{v.name!r}: {v.reason}" for v in verdicts if not v.kept][:limit]
    more = sum(not v.kept for v in verdicts) - len(parts)
    return "; ".join(parts) + (f"; and {more} more" if more > 0 else "")


def detect_pairs(pairs: list[StereoPair], board: BoardSpec, progress: bool = False) -> tuple[list, list]:
    """Detections of the board in every pair's left and right image."""
    detector = BoardDetector(board)
    left, right = [], []
    for p in tqdm(pairs, desc="detecting the board", unit="view", disable=not progress):
        left.append(detector.detect(p.left))
        right.append(detector.detect(p.right))
    return left, right


def stereo_from_pairs(
    pairs: list[StereoPair],
    board: BoardSpec,
    views: ViewFilter | None = None,
    options: StereoOptions | None = None,
    progress: bool = False,
) -> StereoRun:
    """The stereo calibration of ``pairs``; :class:`DegenerateInputError` saying what to do when
    the images differ in size, the board is never seen, or too few views are left."""
    views, options = views or ViewFilter(), options or StereoOptions()
    names = [p.name for p in pairs]
    sizes = [image_size(p.left) for p in pairs] + [image_size(p.right) for p in pairs]
    size = check_image_sizes(sizes, [f"{n} (left)" for n in names] + [f"{n} (right)" for n in names])
    left, right = detect_pairs(pairs, board, progress)
    if not any(d.count for d in left + right):
        raise DegenerateInputError(
            f"the board was never seen in any of the {len(pairs)} views; check that the board definition "
            f"({board.kind}, {board.squares_x}x{board.squares_y} squares of {board.square_m * 1e3:g} mm, "
            f"{board.dictionary}) matches the printed board, that it is lit and in view of both cameras"
        )
    verdicts = select_views([p.left for p in pairs], left, names, views, extra=[right])
    for v in verdicts:
        if not v.kept:
            log.info("view %r rejected: %s", v.name, v.reason)
    keep = [v.index for v in verdicts if v.kept]
    if not keep:
        raise DegenerateInputError(f"all {len(pairs)} views were rejected ({reasons_summary(verdicts)})")
    if len(keep) < MIN_VIEWS:
        raise DegenerateInputError(
            f"only {len(keep)} of {len(pairs)} views were kept, at least {MIN_VIEWS} are needed (15 or more are "
            f"best): record more views, the board tilted and in every part of the image ({reasons_summary(verdicts)})"
        )
    kept_l: list[Detection] = [left[i] for i in keep]
    kept_r: list[Detection] = [right[i] for i in keep]
    calibration = calibrate_stereo(kept_l, kept_r, options)
    picture = np.concatenate([coverage_picture(kept_l, size, "left"), coverage_picture(kept_r, size, "right")], axis=1)
    return StereoRun(calibration, verdicts, picture)
