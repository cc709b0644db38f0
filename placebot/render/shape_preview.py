"""A preview picture of one shape: its convex parts, each in its own colour, from two views
(three-quarter and from above), with its grasps' tcp points as small red balls."""

from __future__ import annotations

import tempfile
from pathlib import Path

import cv2
import numpy as np

from placebot.physics._pybullet import connect_direct, pb
from placebot.shapes.base import Shape

PALETTE = ((0.35, 0.55, 0.85), (0.9, 0.6, 0.2), (0.3, 0.7, 0.4), (0.75, 0.35, 0.6), (0.55, 0.55, 0.6), (0.8, 0.8, 0.3))
VIEWS = (("three-quarter", 35.0, -30.0), ("above", 0.0, -89.0))


def _part_visual(cid: int, vertices: np.ndarray, faces: np.ndarray, rgba: tuple[float, ...], path: Path) -> int:
    lines = [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")
    return pb.createVisualShape(pb.GEOM_MESH, fileName=str(path), rgbaColor=list(rgba), physicsClientId=cid)


def preview_png(shape: Shape, size_px: int = 480) -> bytes:
    """The PNG bytes of ``shape``'s preview, two views side by side, each ``size_px`` square."""
    cid = connect_direct()
    tiles = []
    try:
        with tempfile.TemporaryDirectory(prefix="placebot-preview-") as td:
            for k, part in enumerate(shape.parts):
                vis = _part_visual(
                    cid, part.vertices, part.faces, PALETTE[k % len(PALETTE)] + (1.0,), Path(td) / f"{k}.obj"
                )
                pb.createMultiBody(0, -1, vis, physicsClientId=cid)
            lo, hi = shape.bounds
            size = float(np.linalg.norm(hi - lo))
            ball = pb.createVisualShape(
                pb.GEOM_SPHERE, radius=max(0.002, 0.015 * size), rgbaColor=[0.9, 0.1, 0.1, 1], physicsClientId=cid
            )
            for g in shape.grasps:
                pb.createMultiBody(0, -1, ball, basePosition=g.T_object_tcp[:3, 3].tolist(), physicsClientId=cid)
            proj = pb.computeProjectionMatrixFOV(fov=40.0, aspect=1.0, nearVal=0.01 * size, farVal=20.0 * size)
            for label, yaw, pitch in VIEWS:
                view = pb.computeViewMatrixFromYawPitchRoll(
                    cameraTargetPosition=((lo + hi) / 2.0).tolist(),
                    distance=1.6 * size,
                    yaw=yaw,
                    pitch=pitch,
                    roll=0.0,
                    upAxisIndex=2,
                )
                _, _, rgba, _, _ = pb.getCameraImage(
                    size_px,
                    size_px,
                    view,
                    proj,
                    renderer=pb.ER_TINY_RENDERER,
                    lightDirection=[0.4, -0.6, 1.0],
                    shadow=0,
                    physicsClientId=cid,
                )
                img = cv2.cvtColor(
                    np.reshape(np.asarray(rgba, np.uint8), (size_px, size_px, 4))[:, :, :3], cv2.COLOR_RGB2BGR
                )
                cv2.putText(img, label, (10, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (20, 20, 20), 1, cv2.LINE_AA)
                tiles.append(img)
    finally:
        pb.disconnect(physicsClientId=cid)
    sheet = np.hstack(tiles)
    caption = f"{shape.kind} {shape.name}: {len(shape.parts)} convex parts, {len(shape.grasps)} grasps"
    cv2.putText(sheet, caption, (10, size_px - 12), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (20, 20, 20), 1, cv2.LINE_AA)
    ok, png = cv2.imencode(".png", sheet)
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return png.tobytes()
