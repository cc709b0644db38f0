"""Synthetic views of a board: what an ideal camera with intrinsics ``K`` and distortion ``D``
sees of the board at ``T_camera_board``, by ray casting every pixel onto the board's plane.

Used where the truth must be known exactly: the solvers' tests and ``bench/calibration.py``.
Each output pixel is the mean of ``supersample``^2 rays (anti-aliasing); pixel noise (a
seeded normal, ``noise_std`` grey levels) and a Gaussian blur can be added.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from placebot.calibration.board import BoardSpec

BACKGROUND = 110
MARGIN_M = 0.01


@dataclass(frozen=True)
class PinholeCamera:
    """Intrinsics ``K`` (3,3) [px], distortion ``D`` (5,) (OpenCV's k1 k2 p1 p2 k3), and the
    image size (width, height) [px]."""

    K: np.ndarray
    D: np.ndarray
    size: tuple[int, int]


class BoardRenderer:
    """Renders a board's views; the board texture is made once (``px_per_m`` [px/m])."""

    def __init__(self, board: BoardSpec, px_per_m: float = 4000.0) -> None:
        self.board = board
        self.px_per_m = px_per_m
        self.margin_px = round(MARGIN_M * px_per_m)
        self.texture = board.image(px_per_m, self.margin_px).astype(np.float32)
        self._ray_cache: dict[tuple, np.ndarray] = {}

    def _rays(self, camera: PinholeCamera, supersample: int) -> np.ndarray:
        key = (camera.K.tobytes(), np.asarray(camera.D).tobytes(), camera.size, supersample)
        if key not in self._ray_cache:
            self._ray_cache = {key: self._cast(camera, supersample)}  # one camera at a time
        return self._ray_cache[key]

    @staticmethod
    def _cast(camera: PinholeCamera, supersample: int) -> np.ndarray:
        w, h = camera.size
        s = supersample
        u = (np.arange(w * s) + 0.5) / s - 0.5
        v = (np.arange(h * s) + 0.5) / s - 0.5
        uu, vv = np.meshgrid(u, v)
        pix = np.stack([uu.ravel(), vv.ravel()], axis=1).reshape(-1, 1, 2)
        if not np.any(camera.D) and camera.K[0, 1] == 0:
            pix = pix.reshape(h * s, w * s, 2)
            return ((pix - camera.K[:2, 2]) / np.diag(camera.K)[:2]).astype(np.float32)
        crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 20, 1e-10)
        norm = cv2.undistortPoints(pix, camera.K, camera.D, None, None, None, crit).reshape(h * s, w * s, 2)
        return norm.astype(np.float32)

    def render(
        self,
        camera: PinholeCamera,
        T_camera_board: np.ndarray,
        supersample: int = 3,
        noise_std: float = 0.0,
        blur_sigma_px: float = 0.0,
        seed: int = 0,
    ) -> np.ndarray:
        """The grey uint8 image (height, width) of the board at ``T_camera_board`` [m]."""
        w, h = camera.size
        rays = self._rays(camera, supersample)
        R, t = T_camera_board[:3, :3], T_camera_board[:3, 3]
        H = np.column_stack([R[:, 0], R[:, 1], t])  # board (x, y, 1) -> camera ray
        Hi = (np.linalg.inv(H) * np.sign(np.linalg.det(H))).astype(np.float32)
        x, y = rays[..., 0], rays[..., 1]
        qx, qy, qz = (Hi[i, 0] * x + Hi[i, 1] * y + Hi[i, 2] for i in range(3))
        scale = np.float32(self.px_per_m) / qz
        offset = np.float32(self.margin_px - 0.5)
        map_x, map_y = qx * scale + offset, qy * scale + offset
        map_x[qz <= 0] = -1e6  # behind the camera
        img = cv2.remap(
            self.texture,
            map_x,
            map_y,
            cv2.INTER_LINEAR,
            borderMode=cv2.BORDER_CONSTANT,
            borderValue=BACKGROUND,
        )
        if supersample > 1:
            img = cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA)
        if blur_sigma_px > 0:
            img = cv2.GaussianBlur(img, (0, 0), blur_sigma_px)
        if noise_std > 0:
            img = img + np.random.default_rng(seed).normal(0.0, noise_std, img.shape)
        return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def board_in_view(camera: PinholeCamera, board: BoardSpec, T_camera_board: np.ndarray, margin_px: float) -> bool:
    """Whether all of the board's squares are in front of the camera and ``margin_px`` [px]
    inside its image."""
    w_m, h_m = board.size_m
    outline = np.array([[0, 0, 0], [w_m, 0, 0], [w_m, h_m, 0], [0, h_m, 0]], float)
    p = outline @ T_camera_board[:3, :3].T + T_camera_board[:3, 3]
    if np.any(p[:, 2] <= 0.05):
        return False
    uv, _ = cv2.projectPoints(p, np.zeros(3), np.zeros(3), camera.K, camera.D)
    uv = uv.reshape(-1, 2)
    w, h = camera.size
    return bool(np.all((uv >= margin_px) & (uv <= np.array([w, h]) - margin_px)))


def random_board_poses(
    camera: PinholeCamera,
    board: BoardSpec,
    count: int,
    seed: int,
    distance_m: tuple[float, float] = (0.45, 0.9),
    max_tilt_deg: float = 40.0,
    margin_px: float = 10.0,
) -> list[np.ndarray]:
    """``count`` poses ``T_camera_board`` of the whole board in view, facing the camera within
    ``max_tilt_deg`` [deg], at ``distance_m`` [m], spread over the image (seeded)."""
    rng = np.random.default_rng(seed)
    w_m, h_m = board.size_m
    center = np.array([w_m / 2, h_m / 2, 0.0])
    fx, fy, cx, cy = camera.K[0, 0], camera.K[1, 1], camera.K[0, 2], camera.K[1, 2]
    w, h = camera.size
    poses: list[np.ndarray] = []
    while len(poses) < count:
        z = rng.uniform(*distance_m)
        u, v = rng.uniform(0.15 * w, 0.85 * w), rng.uniform(0.15 * h, 0.85 * h)
        c = np.array([(u - cx) / fx * z, (v - cy) / fy * z, z])
        axis = rng.normal(size=3)
        axis[2] *= 0.3
        tilt = np.deg2rad(rng.uniform(0, max_tilt_deg))
        R_tilt = cv2.Rodrigues(axis / np.linalg.norm(axis) * tilt)[0]
        R_spin = cv2.Rodrigues(np.array([0.0, 0.0, rng.uniform(-0.5, 0.5)]))[0]
        R = R_tilt @ R_spin
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = c - R @ center
        if board_in_view(camera, board, T, margin_px):
            poses.append(T)
    return poses
