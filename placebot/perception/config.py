"""The camera's and perception's configuration: the ``[camera]`` and ``[perception]`` tables.

``[camera]`` describes the stereo camera (the Bumblebee2, hardware.md): how the daemon reaches
it (``driver``, ``node``), its image size, lens and baseline, and where it is
(``T_base_camera``, the left camera's optical frame in the robot's base frame: x right, y down,
z along the optical axis). Give ``position_m`` and ``look_at_m`` (the optical axis through
that point, the image rows level), or a full ``T_base_camera`` (from hand-eye calibration).
``[camera.sim]`` is read only by the simulated camera. ``[perception]`` holds the stereo,
segmentation and completion settings. Units are in the key names.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from placebot.geometry.transforms import validate_pose
from placebot.perception.errors import PerceptionConfigError

Vec3 = tuple[float, float, float]
DEFAULT_POSITION_M: Vec3 = (1.15, 0.3, 0.7)
DEFAULT_LOOK_AT_M: Vec3 = (0.5, 0.0, 0.05)


def look_at(position_m: np.ndarray, target_m: np.ndarray) -> np.ndarray:
    """``T_base_camera`` (4,4) of an optical frame at ``position_m`` whose z axis points at
    ``target_m`` [m] and whose x axis is horizontal (rows level); z must not be vertical."""
    z = np.asarray(target_m, float) - np.asarray(position_m, float)
    n = np.linalg.norm(z)
    if n < 1e-6:
        raise PerceptionConfigError("camera.look_at_m must differ from camera.position_m")
    z = z / n
    x = np.cross(z, [0.0, 0.0, 1.0])
    if np.linalg.norm(x) < 1e-6:
        raise PerceptionConfigError("camera.look_at_m must not be straight above or below camera.position_m")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, position_m
    return T


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class SimCameraSettings(_Model):
    """``[camera.sim]``: the simulated Bumblebee2 (sim_backend/stereo_camera.py)."""

    enabled: bool = Field(default=True, description="the simulated cell serves the camera keys")
    stream_rate_hz: float = Field(default=0.1, ge=0.0, le=48.0, description="frames published [Hz]; 0: none")
    seed: int = Field(default=0, ge=0, description="seed of the sensor noise and the texture")
    noise_std: float = Field(default=1.5, ge=0.0, le=50.0, description="sensor noise [grey levels]")
    near_m: float = Field(default=0.1, gt=0.0, description="nearest rendered depth [m]")
    far_m: float = Field(default=4.0, gt=0.0, description="farthest rendered depth [m]")


class CameraConfig(_Model):
    """``[camera]``: the stereo camera, its geometry and its pose."""

    driver: Literal["none", "zenoh"] = Field(default="none", description="none: no camera; zenoh: the camera node")
    node: str = Field(default="camera", min_length=1, description="the node's key: {prefix}/{node}/...")
    width_px: int = Field(default=648, ge=16, le=4096)
    height_px: int = Field(default=488, ge=16, le=4096)
    hfov_deg: float = Field(default=66.0, gt=1.0, lt=170.0, description="horizontal field of view (3.8 mm lens)")
    baseline_m: float = Field(default=0.12, gt=0.0, le=1.0)
    position_m: Vec3 = DEFAULT_POSITION_M
    look_at_m: Vec3 = DEFAULT_LOOK_AT_M
    T_base_camera: list[list[float]] | None = Field(default=None, description="overrides position_m and look_at_m")
    capture_timeout_s: float = Field(default=5.0, gt=0.0, le=120.0)
    calibration: str = Field(default="", description="stereo calibration file (needed for raw frames)")
    sim: SimCameraSettings = Field(default_factory=SimCameraSettings)

    @field_validator("T_base_camera")
    @classmethod
    def _rigid(cls, v: list[list[float]] | None) -> list[list[float]] | None:
        if v is not None:
            validate_pose(np.asarray(v, dtype=float), "camera.T_base_camera")
        return v

    @model_validator(mode="after")
    def _sim_depths(self) -> CameraConfig:
        if self.sim.far_m <= self.sim.near_m:
            raise ValueError("camera.sim.far_m must exceed camera.sim.near_m")
        return self

    @property
    def fx_px(self) -> float:
        """Focal length [px] from the field of view: f = (W/2) / tan(HFOV/2)."""
        return 0.5 * self.width_px / math.tan(math.radians(0.5 * self.hfov_deg))

    @property
    def cx_px(self) -> float:
        return 0.5 * (self.width_px - 1)

    @property
    def cy_px(self) -> float:
        return 0.5 * (self.height_px - 1)

    def pose(self) -> np.ndarray:
        """``T_base_camera`` (4,4): the left camera's optical frame in the base frame."""
        if self.T_base_camera is not None:
            return np.asarray(self.T_base_camera, dtype=float)
        return look_at(np.asarray(self.position_m), np.asarray(self.look_at_m))


class PerceptionConfig(_Model):
    """``[perception]``: stereo matching, the workspace, segmentation and completion."""

    num_disparities: int = Field(default=128, ge=16, le=512, multiple_of=16, description="SGBM search range [px]")
    block_size: int = Field(default=5, ge=1, le=21, description="SGBM block side [px], odd")
    min_depth_m: float = Field(default=0.3, gt=0.0)
    max_depth_m: float = Field(default=2.5, gt=0.0)
    workspace_min_m: Vec3 = Field(default=(-0.2, -0.6, -0.05), description="base-frame box of points kept [m]")
    workspace_max_m: Vec3 = Field(default=(1.2, 0.6, 0.9))
    voxel_m: float = Field(default=0.004, gt=0.0, le=0.05, description="down-sampling of the cloud [m]")
    plane_distance_m: float = Field(default=0.006, gt=0.0, description="RANSAC inlier distance of the table [m]")
    above_table_m: float = Field(default=0.008, ge=0.0, description="points this close to the table are dropped [m]")
    cluster_eps_m: float = Field(default=0.02, gt=0.0, description="DBSCAN neighbourhood [m]")
    min_cluster_points: int = Field(default=60, ge=5)
    fit_distance_m: float = Field(default=0.01, gt=0.0, description="a point within this of the model is an inlier")
    min_fitness: float = Field(default=0.75, gt=0.0, le=1.0, description="segment points explained by the model")
    min_coverage: float = Field(default=0.35, ge=0.0, le=1.0, description="visible model points that were seen")
    max_rmse_m: float = Field(default=0.006, gt=0.0)
    yaw_starts: int = Field(default=12, ge=1, le=72, description="starts of the multi-start registration")
    model_points: int = Field(default=4000, ge=200, le=50000, description="points sampled on each model")
    seed: int = Field(default=0, ge=0)

    @field_validator("block_size")
    @classmethod
    def _odd(cls, v: int) -> int:
        if v % 2 == 0:
            raise ValueError(f"perception.block_size must be odd, got {v}")
        return v


def _message(exc: ValidationError, section: str) -> str:
    parts = []
    for e in exc.errors():
        loc = ".".join(str(p) for p in e["loc"])
        msg = e["msg"].removeprefix("Value error, ")
        parts.append(f"{section}.{loc}: {msg}" if loc else f"{section}: {msg}")
    return "; ".join(parts)


def camera_config(table: object) -> CameraConfig:
    """A validated :class:`CameraConfig` from a parsed ``[camera]`` table."""
    try:
        return CameraConfig.model_validate(table if table is not None else {})
    except ValidationError as exc:
        raise PerceptionConfigError(_message(exc, "camera")) from exc


def perception_config(table: object) -> PerceptionConfig:
    """A validated :class:`PerceptionConfig` from a parsed ``[perception]`` table."""
    try:
        return PerceptionConfig.model_validate(table if table is not None else {})
    except ValidationError as exc:
        raise PerceptionConfigError(_message(exc, "perception")) from exc
