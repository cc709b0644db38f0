"""The simulated Bumblebee2: a rectified stereo pair rendered from the cell with PyBullet's
TinyRenderer (headless), at the camera's geometry (``[camera]``: 648x488 or 1032x776, the
focal length from the lens's field of view, a 12 cm baseline) and pose (``T_base_camera``).

Each view is rendered once for its shading, depth and segmentation; then every pixel's 3D
point is put back in its body's frame and given the albedo of the procedural solid texture
(:mod:`sim_backend.solid_texture`), so both views see one texture stuck to the surfaces. Sensor
noise is Gaussian, drawn from a generator seeded by ``(seed, seq)``: the same seed and frame
number give the same bytes. The pair is an ideal pinhole pair: no distortion, the right camera
``baseline_m`` along the left camera's +x, both with the same ``fx, fy, cx, cy``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from placebot.devices.camera import StereoFrame, StereoIntrinsics
from placebot.geometry.transforms import invert
from placebot.perception.config import CameraConfig
from placebot.physics._pybullet import pb
from sim_backend.solid_texture import albedo

LIGHT_DIRECTION = (0.4, -0.6, 1.0)
BACKGROUND = -1


@dataclass(frozen=True, eq=False)
class RenderedView:
    """One camera's render: ``shade`` (H,W) in [0, 1] (Lambertian light on white surfaces),
    ``depth_m`` (H,W) along the optical axis (inf where nothing is), ``uid`` and ``link``
    (H,W) the body and link seen at each pixel (-1: none)."""

    shade: np.ndarray
    depth_m: np.ndarray
    uid: np.ndarray
    link: np.ndarray


@dataclass(frozen=True, eq=False)
class SimStereoCapture:
    """A rendered frame and its ground truth: the left view's depth [m] and body ids."""

    frame: StereoFrame
    depth_m: np.ndarray
    uid: np.ndarray
    render_s: float


def intrinsics(cfg: CameraConfig) -> StereoIntrinsics:
    return StereoIntrinsics(fx=cfg.fx_px, fy=cfg.fx_px, cx=cfg.cx_px, cy=cfg.cy_px, baseline_m=cfg.baseline_m)


def gl_view_matrix(T_base_cam: np.ndarray) -> list[float]:
    """PyBullet's (column-major OpenGL) view matrix of an optical frame (x right, y down, z ahead)."""
    T_gl = T_base_cam.copy()
    T_gl[:3, 1] *= -1.0
    T_gl[:3, 2] *= -1.0
    return invert(T_gl).T.reshape(-1).tolist()


def gl_projection_matrix(k: StereoIntrinsics, width: int, height: int, near_m: float, far_m: float) -> list[float]:
    """The OpenGL projection of the pinhole ``k`` (pixel centres at integer coordinates)."""
    P = np.zeros((4, 4))
    P[0, 0] = 2.0 * k.fx / width
    P[0, 2] = 1.0 - 2.0 * (k.cx + 0.5) / width
    P[1, 1] = 2.0 * k.fy / height
    P[1, 2] = 2.0 * (k.cy + 0.5) / height - 1.0
    P[2, 2] = -(far_m + near_m) / (far_m - near_m)
    P[2, 3] = -2.0 * far_m * near_m / (far_m - near_m)
    P[3, 2] = -1.0
    return P.T.reshape(-1).tolist()


def render_view(cid: int, T_base_cam: np.ndarray, cfg: CameraConfig) -> RenderedView:
    """Render one optical frame of client ``cid`` with the camera geometry of ``cfg``."""
    w, h, near, far = cfg.width_px, cfg.height_px, cfg.sim.near_m, cfg.sim.far_m
    _, _, rgba, zbuf, seg = pb.getCameraImage(
        w,
        h,
        gl_view_matrix(T_base_cam),
        gl_projection_matrix(intrinsics(cfg), w, h, near, far),
        renderer=pb.ER_TINY_RENDERER,
        lightDirection=list(LIGHT_DIRECTION),
        shadow=0,
        flags=pb.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX,
        physicsClientId=cid,
    )
    rgb = np.reshape(np.asarray(rgba, dtype=np.uint8), (h, w, 4))[:, :, 0].astype(np.float32) / 255.0
    z = np.reshape(np.asarray(zbuf, dtype=np.float64), (h, w))
    depth = far * near / (far - (far - near) * z)
    seg = np.reshape(np.asarray(seg, dtype=np.int64), (h, w))
    none = seg < 0
    uid = np.where(none, BACKGROUND, seg & ((1 << 24) - 1)).astype(np.int32)
    link = np.where(none, BACKGROUND, (seg >> 24) - 1).astype(np.int32)
    depth = np.where(none | (z >= 1.0), np.inf, depth).astype(np.float32)
    return RenderedView(shade=rgb, depth_m=depth, uid=uid, link=link)


def pixel_points(depth_m: np.ndarray, k: StereoIntrinsics, mask: np.ndarray) -> np.ndarray:
    """The optical-frame points (N,3) [m] of the pixels in ``mask`` at their depth."""
    v, u = np.nonzero(mask)
    z = depth_m[v, u].astype(np.float64)
    return np.stack([(u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z], axis=1)


def textured_image(
    view: RenderedView,
    T_base_cam: np.ndarray,
    k: StereoIntrinsics,
    body_pose: Callable[[int, int], np.ndarray],
    seed: int,
    textured: bool = True,
    albedo_of: dict[int, Callable[[np.ndarray, np.ndarray], np.ndarray]] | None = None,
) -> np.ndarray:
    """Intensities (H,W) in [0, 255] of ``view``: shading times the albedo of each pixel's
    point in its body's frame (``body_pose(uid, link)`` is ``T_base_body``); a uniform albedo
    of 0.5 without ``textured``. ``albedo_of`` paints some bodies' bases otherwise, given the
    points and the camera's centre in the body's frame (the calibration board:
    sim_backend/calibration_board.py)."""
    out = np.zeros(view.shade.shape, dtype=np.float32)
    seen = np.isfinite(view.depth_m)
    if not seen.any():
        return out
    if not textured:
        out[seen] = 255.0 * (0.15 + 0.85 * view.shade[seen]) * 0.5
        return out
    p_base = pixel_points(view.depth_m, k, seen) @ T_base_cam[:3, :3].T + T_base_cam[:3, 3]
    keys = view.uid[seen].astype(np.int64) * 4096 + (view.link[seen] + 1)
    tex = np.empty(len(p_base), dtype=np.float32)
    for key in np.unique(keys):
        sel = keys == key
        T_body_base = invert(body_pose(int(key // 4096), int(key % 4096) - 1))
        p_body = p_base[sel] @ T_body_base[:3, :3].T + T_body_base[:3, 3]
        paint = (albedo_of or {}).get(int(key // 4096)) if key % 4096 == 0 else None
        if paint is not None:  # given the camera's centre too: it may recast the rays exactly
            tex[sel] = paint(p_body, T_body_base[:3, :3] @ T_base_cam[:3, 3] + T_body_base[:3, 3])
        else:
            tex[sel] = albedo(p_body, seed + int(key // 4096))
    out[seen] = 255.0 * (0.15 + 0.85 * view.shade[seen]) * tex
    return out


def whiten(cid: int) -> None:
    """Every body and link of client ``cid`` white and matte: the texture gives the albedo."""
    for uid in range(pb.getNumBodies(physicsClientId=cid)):
        body = pb.getBodyUniqueId(uid, physicsClientId=cid)
        for link in range(-1, pb.getNumJoints(body, physicsClientId=cid)):
            pb.changeVisualShape(body, link, rgbaColor=[1, 1, 1, 1], specularColor=[0, 0, 0], physicsClientId=cid)


def body_pose_fn(cid: int) -> Callable[[int, int], np.ndarray]:
    """``T_base_body`` of a body's base (link -1) or one of its links in client ``cid``."""
    from placebot.geometry.transforms import make_pose, matrix_from_quat

    def pose(uid: int, link: int) -> np.ndarray:
        if link < 0:
            pos, quat = pb.getBasePositionAndOrientation(uid, physicsClientId=cid)
        else:
            st = pb.getLinkState(uid, link, computeForwardKinematics=True, physicsClientId=cid)
            pos, quat = st[4], st[5]
        return make_pose(matrix_from_quat(np.asarray(quat, dtype=float)), np.asarray(pos, dtype=float))

    return pose


def render_stereo(
    cid: int,
    cfg: CameraConfig,
    stamp_s: float,
    seq: int,
    albedo_of: dict[int, Callable[[np.ndarray, np.ndarray], np.ndarray]] | None = None,
) -> SimStereoCapture:
    """The stereo pair of client ``cid`` seen by the camera of ``cfg``, frame number ``seq``."""
    import time

    t0 = time.perf_counter()
    k = intrinsics(cfg)
    T_left = cfg.pose()
    T_right = T_left.copy()
    T_right[:3, 3] += T_left[:3, 0] * cfg.baseline_m
    pose = body_pose_fn(cid)
    views = [render_view(cid, T, cfg) for T in (T_left, T_right)]
    imgs = [
        textured_image(v, T, k, pose, cfg.sim.seed, cfg.sim.textured, albedo_of)
        for v, T in zip(views, (T_left, T_right))
    ]
    rng = np.random.default_rng([cfg.sim.seed, seq])
    out = []
    for img in imgs:
        if cfg.sim.noise_std > 0:
            img = img + rng.normal(0.0, cfg.sim.noise_std, img.shape).astype(np.float32)
        out.append(np.clip(np.rint(img), 0, 255).astype(np.uint8))
    frame = StereoFrame(stamp_s=stamp_s, left=out[0], right=out[1], seq=seq, rectified=True, intrinsics=k)
    return SimStereoCapture(frame, views[0].depth_m, views[0].uid, time.perf_counter() - t0)
