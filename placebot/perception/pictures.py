"""Pictures of what the camera saw: the disparity, the segments over the left image, and the
completed models projected over it (PNG, written atomically)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from placebot.devices.camera import StereoIntrinsics
from placebot.geometry.transforms import invert
from placebot.io.atomic import write_bytes_atomic
from placebot.perception.completion import Fit
from placebot.perception.scene import Scene

_PALETTE = np.array(
    [[230, 25, 75], [60, 180, 75], [255, 225, 25], [0, 130, 200], [245, 130, 48], [145, 30, 180], [70, 240, 240]],
    dtype=np.uint8,
)


def _png(path: Path, rgb: np.ndarray) -> Path:
    ok, buf = cv2.imencode(".png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    if not ok:  # pragma: no cover - OpenCV encodes any uint8 RGB image
        raise ValueError("OpenCV could not encode the picture")
    return write_bytes_atomic(path, buf.tobytes())


def _base(left: np.ndarray) -> np.ndarray:
    g = left if left.ndim == 2 else cv2.cvtColor(left, cv2.COLOR_RGB2GRAY)
    return cv2.cvtColor((g * 0.6).astype(np.uint8), cv2.COLOR_GRAY2RGB)


def disparity_picture(disp: np.ndarray) -> np.ndarray:
    """The disparity as a colour map (RGB), black where invalid."""
    ok = np.isfinite(disp)
    hi = float(np.nanpercentile(disp, 99)) if ok.any() else 1.0
    v = np.zeros(disp.shape, np.uint8)
    v[ok] = np.clip(255.0 * disp[ok] / max(hi, 1e-6), 0, 255).astype(np.uint8)
    rgb = cv2.cvtColor(cv2.applyColorMap(v, cv2.COLORMAP_TURBO), cv2.COLOR_BGR2RGB)
    rgb[~ok] = 0
    return rgb


def segments_picture(scene: Scene) -> np.ndarray:
    """The left image with each segment's pixels in its colour (the palette's order)."""
    img = _base(scene.left)
    for s in scene.segments:
        px = scene.segment_pixels(s)
        c = _PALETTE[s.index % len(_PALETTE)]
        for dv in (-1, 0, 1):
            for du in (-1, 0, 1):
                v = np.clip(px[:, 0] + dv, 0, img.shape[0] - 1)
                u = np.clip(px[:, 1] + du, 0, img.shape[1] - 1)
                img[v, u] = c
    return img


def completion_picture(left: np.ndarray, fits: list[Fit], T_base_camera: np.ndarray, k: StereoIntrinsics) -> np.ndarray:
    """The left image with every completed model's points projected over it (green)."""
    img = _base(left)
    T_cb = invert(T_base_camera)
    for f in fits:
        p = f.model.points @ (T_cb @ f.T_base_model)[:3, :3].T + (T_cb @ f.T_base_model)[:3, 3]
        p = p[p[:, 2] > 0.05]
        u = np.rint(k.fx * p[:, 0] / p[:, 2] + k.cx).astype(int)
        v = np.rint(k.fy * p[:, 1] / p[:, 2] + k.cy).astype(int)
        ok = (u >= 0) & (u < img.shape[1]) & (v >= 0) & (v < img.shape[0])
        img[v[ok], u[ok]] = (40, 255, 60)
    return img


def write_pictures(
    out_dir: str | Path, scene: Scene, fits: list[Fit], T_base_camera: np.ndarray, k: StereoIntrinsics
) -> list[Path]:
    """``disparity.png``, ``segments.png`` and ``completed.png`` in ``out_dir``."""
    d = Path(out_dir)
    return [
        _png(d / "disparity.png", disparity_picture(scene.disparity)),
        _png(d / "segments.png", segments_picture(scene)),
        _png(d / "completed.png", completion_picture(scene.left, fits, T_base_camera, k)),
    ]
