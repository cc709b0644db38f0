"""Where a configured area really is: capture, see, and complete the segment found around its
configured pose with its model (paper, "Perception": a good initial guess of its location).
Pure of the daemon: a :class:`~placebot.devices.camera.Camera` in, a located area out."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from placebot.devices.camera import Camera, StereoFrame
from placebot.devices.errors import CameraError
from placebot.perception.completion import Completion, Fit
from placebot.perception.config import CameraConfig, PerceptionConfig
from placebot.perception.errors import NoSegmentError, PerceptionError, PoorFitError
from placebot.perception.models import default_model
from placebot.perception.scene import Scene, complete_segment, region_segment, see
from placebot.perception.segments import Segment
from placebot.perception.stereo import StereoCalibration


@dataclass(eq=False)
class LocatedArea:
    """The area's perceived pose ``T_base_area`` (4,4), its fit, the scene and the timings [s]."""

    shape: str
    T_base_area: np.ndarray
    fit: Fit
    completion: Completion
    scene: Scene
    segment: Segment
    frame: StereoFrame
    timings_s: dict[str, float]

    def to_json(self) -> dict[str, Any]:
        """The reply's ``perception`` section."""
        f = self.fit
        return {
            "model": f.model.family,
            "params": f.model.params,
            "fitness": round(f.fitness, 4),
            "rmse_m": round(f.rmse_m, 5),
            "coverage": round(f.coverage, 4),
            "T_base_area": np.round(self.T_base_area, 6).tolist(),
            "segment_points": int(len(self.segment.points)),
            "frame": {"seq": self.frame.seq, "stamp_s": self.frame.stamp_s},
            "timings_s": {k: round(v, 4) for k, v in self.timings_s.items()},
        }


def capture(camera: Camera, timeout_s: float) -> StereoFrame:
    try:
        return camera.capture(timeout_s)
    except CameraError as exc:
        raise PerceptionError(str(exc), "no_frame") from exc


def locate_area(
    frame: StereoFrame,
    shape: str,
    T_base_prior: np.ndarray,
    camera: CameraConfig,
    cfg: PerceptionConfig,
    calibration: StereoCalibration | None = None,
) -> LocatedArea:
    """Find the area ``shape`` near ``T_base_prior`` in ``frame``; ``NoSegmentError`` (no
    area) or ``PoorFitError`` (what stands there is not it) otherwise."""
    t0 = time.perf_counter()
    T_bc = camera.pose()
    scene = see(frame, T_bc, cfg, calibration)
    model = default_model(shape, cfg.model_points, cfg.seed)
    seg = region_segment(scene, T_base_prior, model, cfg.search_margin_m, cfg)
    if seg is None:
        where = np.round(T_base_prior[:3, 3], 3).tolist()
        raise NoSegmentError(
            f"no area: nothing stands on the table within {cfg.search_margin_m:g} m of {shape!r}'s configured "
            f"footprint at {where} m"
        )
    comp = complete_segment(scene, seg, (shape,), T_bc[:3, 3], cfg, {shape: T_base_prior})
    if comp.best is None:
        raise PoorFitError(f"what stands where {shape!r} should be is unknown: {comp.reason}")
    timings = dict(scene.timings_s, total_s=time.perf_counter() - t0)
    return LocatedArea(shape, comp.best.T_base_model, comp.best, comp, scene, seg, frame, timings)
