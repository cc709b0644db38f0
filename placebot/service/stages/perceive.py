"""The perceive stage: the area's pose (and sizing parameter) from the camera instead of the
configuration. Capture a frame, locate the configured area around its configured pose
(:func:`placebot.perception.locate.locate_area`), and hand the perceived ``T_base_area`` to the
stages after it. Any failure is ``perception_failed`` with the reason, and nothing moves."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from placebot.devices.camera import Camera
from placebot.errors import choices
from placebot.perception.config import CameraConfig, PerceptionConfig
from placebot.perception.errors import PerceptionError
from placebot.perception.locate import capture, locate_area
from placebot.perception.stereo import StereoCalibration
from placebot.service.errors import RequestError
from placebot.shapes.registry import AREA_NAMES


@dataclass(frozen=True, eq=False)
class PerceptionSetup:
    """What the stage needs: the camera (None: none configured), its configuration, the
    perception settings and the stereo calibration (for raw frames)."""

    camera: Camera | None
    camera_config: CameraConfig
    config: PerceptionConfig
    calibration: StereoCalibration | None = None


def perceive_stage(
    setup: PerceptionSetup | None, area_name: str, shape: str, T_base_prior: np.ndarray, request_id: str
) -> tuple[np.ndarray, dict[str, Any]]:
    """``(T_base_area, the reply's perception section)``; ``RequestError("perception_failed")``
    naming the reason (``no_camera``, ``no_frame``, ``no_calibration``, ``no_points``,
    ``no_segment``, ``poor_fit``)."""
    if setup is None or setup.camera is None:
        raise RequestError(
            "perception_failed",
            f'no_camera: area {area_name!r} is to be perceived but no camera is configured ([camera] driver = "none")',
            request_id,
        )
    if shape not in AREA_NAMES:
        raise RequestError(
            "perception_failed",
            f"unsupported: area {area_name!r} is the mesh {shape!r}; perception completes the database's "
            f"parameterized areas ({choices(AREA_NAMES)})",
            request_id,
        )
    t0 = time.perf_counter()
    try:
        frame = capture(setup.camera, setup.camera_config.capture_timeout_s)
        t1 = time.perf_counter()
        located = locate_area(frame, shape, T_base_prior, setup.camera_config, setup.config, setup.calibration)
    except PerceptionError as exc:
        raise RequestError("perception_failed", f"{exc.reason}: {exc}", request_id) from exc
    section = located.to_json()
    section["area"] = area_name
    section["moved_m"] = round(float(np.linalg.norm(located.T_base_area[:3, 3] - T_base_prior[:3, 3])), 5)
    section["timings_s"] |= {"capture_s": round(t1 - t0, 4), "perceive_s": round(time.perf_counter() - t0, 4)}
    return located.T_base_area, section
