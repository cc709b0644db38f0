"""Choosing the views a calibration uses: each view is kept, or rejected with a reason.

- **too few corners**: fewer than ``min_corners`` of the board's corners were found;
- **blur**: the image is not sharp where the board is (the variance of the Laplacian over the
  board's bounding box relative to the grey levels' variance there, below ``min_sharpness``);
- **near-duplicate pose**: the board's corners lie, on average, within ``duplicate_px`` [px]
  of where they were in a view already kept (the corners both views share, at least half of
  them): it adds nothing but weight.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from placebot.calibration.detection import Detection, to_gray


class ViewFilter(BaseModel):
    """Thresholds of view rejection."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    min_corners: int = Field(default=8, ge=4, description="corners a view must show")
    min_sharpness: float = Field(
        default=0.15, ge=0.0, description="variance of the Laplacian over the board relative to its contrast [1]"
    )
    duplicate_px: float = Field(
        default=4.0, ge=0.0, description="mean corner shift below which a view repeats one [px]"
    )


@dataclass(frozen=True)
class ViewVerdict:
    """Whether view ``index`` (its ``name``) is kept, and if not, why (``reason``)."""

    index: int
    name: str
    kept: bool
    reason: str = ""
    corners: int = 0
    sharpness: float = float("nan")


def sharpness(image: np.ndarray, detection: Detection) -> float:
    """Variance of the Laplacian over the detected corners' bounding box, divided by the grey
    levels' variance there (so that it does not depend on the lighting's contrast) [1]."""
    gray = to_gray(image)
    x0, y0 = np.floor(detection.image_points.min(axis=0)).astype(int)
    x1, y1 = np.ceil(detection.image_points.max(axis=0)).astype(int)
    h, w = gray.shape
    roi = gray[max(y0, 0) : min(y1 + 1, h), max(x0, 0) : min(x1 + 1, w)]
    if roi.size < 9:
        return 0.0
    contrast = float(roi.astype(np.float64).var())
    return float(cv2.Laplacian(roi, cv2.CV_64F).var()) / max(contrast, 1.0)


def mean_shift_px(a: Detection, b: Detection) -> float | None:
    """Mean distance [px] of the corners two detections share; None when they share fewer than
    half of the smaller one's."""
    common, ia, ib = np.intersect1d(a.ids, b.ids, return_indices=True)
    if len(common) == 0 or len(common) < 0.5 * min(a.count, b.count):
        return None
    return float(np.linalg.norm(a.image_points[ia] - b.image_points[ib], axis=1).mean())


def select_views(
    images: list[np.ndarray],
    detections: list[Detection],
    names: list[str],
    config: ViewFilter,
    extra: list[list[Detection]] | None = None,
) -> list[ViewVerdict]:
    """The verdict on every view, in order; a view is compared with the views kept before it.
    ``extra``: detections of the same views in other images (the right camera of a pair) that
    must pass the corner and sharpness tests too; a view is a duplicate only if it is one in all."""
    kept: list[int] = []
    verdicts: list[ViewVerdict] = []
    others = extra or []
    for i, (img, det, name) in enumerate(zip(images, detections, names)):
        per = [det] + [o[i] for o in others]
        fewest = min(d.count for d in per)
        if fewest < config.min_corners:
            reason = f"too few corners: {fewest} found, at least {config.min_corners} needed"
            verdicts.append(ViewVerdict(i, name, False, reason, fewest))
            continue
        sharp = sharpness(img, det)
        if sharp < config.min_sharpness:
            reason = f"blur: sharpness {sharp:.3f} below {config.min_sharpness:g} (Laplacian variance / contrast)"
            verdicts.append(ViewVerdict(i, name, False, reason, fewest, sharp))
            continue
        dup = _duplicate_of(i, kept, [detections] + others, config.duplicate_px)
        if dup is not None:
            reason = f"near-duplicate pose of view {names[dup]!r} (corners within {config.duplicate_px:g} px)"
            verdicts.append(ViewVerdict(i, name, False, reason, fewest, sharp))
            continue
        kept.append(i)
        verdicts.append(ViewVerdict(i, name, True, "", fewest, sharp))
    return verdicts


def _duplicate_of(i: int, kept: list[int], streams: list[list[Detection]], limit_px: float) -> int | None:
    for k in kept:
        shifts = [mean_shift_px(s[i], s[k]) for s in streams]
        if all(d is not None and d < limit_px for d in shifts):
            return k
    return None
