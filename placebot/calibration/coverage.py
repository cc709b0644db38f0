"""Where the board has been seen: a grid over the image counting the corners in each cell, its
covered fraction, and a picture of it (the technician moves the board to the dark cells)."""

from __future__ import annotations

import cv2
import numpy as np

from placebot.calibration.detection import Detection

GRID = (8, 6)


def coverage_grid(detections: list[Detection], image_size: tuple[int, int], grid: tuple[int, int] = GRID) -> np.ndarray:
    """Corner counts (rows, cols) per cell of a ``grid`` (cols, rows) over the image."""
    w, h = image_size
    counts = np.zeros((grid[1], grid[0]), np.int64)
    for d in detections:
        if d.count == 0:
            continue
        c = np.clip((d.image_points[:, 0] / w * grid[0]).astype(int), 0, grid[0] - 1)
        r = np.clip((d.image_points[:, 1] / h * grid[1]).astype(int), 0, grid[1] - 1)
        np.add.at(counts, (r, c), 1)
    return counts


def covered_fraction(detections: list[Detection], image_size: tuple[int, int], grid: tuple[int, int] = GRID) -> float:
    """The share of the grid's cells with at least one corner, in [0, 1]."""
    return float(np.mean(coverage_grid(detections, image_size, grid) > 0))


def coverage_picture(detections: list[Detection], image_size: tuple[int, int], title: str) -> np.ndarray:
    """An RGB picture (h, w, 3) of the image area: cells shaded by how many corners fell in them
    (black: none), every corner a dot, the covered fraction in the corner."""
    w, h = image_size
    counts = coverage_grid(detections, image_size)
    heat = np.zeros((h, w, 3), np.uint8)
    top = max(int(counts.max()), 1)
    for r in range(counts.shape[0]):
        for c in range(counts.shape[1]):
            x0, x1 = c * w // GRID[0], (c + 1) * w // GRID[0]
            y0, y1 = r * h // GRID[1], (r + 1) * h // GRID[1]
            level = counts[r, c] / top
            heat[y0:y1, x0:x1] = (int(40 + 120 * level), int(60 + 160 * level), 40) if counts[r, c] else (0, 0, 0)
            cv2.rectangle(heat, (x0, y0), (x1 - 1, y1 - 1), (90, 90, 90), 1)
    for d in detections:
        for x, y in d.image_points:
            cv2.circle(heat, (int(round(x)), int(round(y))), 1, (255, 230, 80), -1)
    frac = covered_fraction(detections, image_size)
    text = f"{title}: {len([d for d in detections if d.count])} views, {100 * frac:.0f}% of cells"
    cv2.putText(heat, text, (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    return heat


def encode_png(rgb: np.ndarray) -> bytes:
    """PNG bytes of an RGB image."""
    ok, png = cv2.imencode(".png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    if not ok:  # pragma: no cover - OpenCV always encodes a uint8 RGB image
        raise ValueError("OpenCV could not encode the picture as PNG")
    return png.tobytes()
