"""A picture of the cell: PyBullet's TinyRenderer (headless, no display), saved as a PNG.

The camera looks at the middle between the robot's base and the placing area from the front
left and above; the arm and gripper show their URDF colours, the table, the area and the
object get colours of their own.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from placebot.io.atomic import write_bytes_atomic
from placebot.physics._pybullet import pb
from sim_backend.cell import SimCell
from sim_backend.errors import SimError

TABLE_RGBA = (0.72, 0.58, 0.42, 1.0)
AREA_RGBA = (0.62, 0.64, 0.68, 1.0)
OBJECT_RGBA = (0.15, 0.55, 0.85, 1.0)
MAX_SIDE_PX = 4096


def render_cell(
    cell: SimCell,
    width_px: int = 800,
    height_px: int = 600,
    yaw_deg: float = 50.0,
    pitch_deg: float = -28.0,
    distance_m: float = 1.7,
) -> np.ndarray:
    """The scene as an RGB image (height_px, width_px, 3) of uint8, seen from ``yaw_deg`` and
    ``pitch_deg`` [deg] at ``distance_m`` [m] from the middle of the base and the area."""
    for name, v in (("width_px", width_px), ("height_px", height_px)):
        if isinstance(v, bool) or not isinstance(v, int) or not 16 <= v <= MAX_SIDE_PX:
            raise SimError(f"{name} must be an integer in [16, {MAX_SIDE_PX}], got {v!r}")
    cid = cell.client_id
    colours = ((cell.table.uid, TABLE_RGBA), (cell.area_body.uid, AREA_RGBA), (cell.object_body.uid, OBJECT_RGBA))
    for uid, rgba in colours:
        pb.changeVisualShape(uid, -1, rgbaColor=list(rgba), physicsClientId=cid)
    target = 0.5 * cell.T_base_area[:3, 3] + np.array([0.0, 0.0, 0.25])
    view = pb.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=target.tolist(), distance=distance_m, yaw=yaw_deg, pitch=pitch_deg, roll=0.0, upAxisIndex=2
    )
    proj = pb.computeProjectionMatrixFOV(fov=50.0, aspect=width_px / height_px, nearVal=0.02, farVal=20.0)
    _, _, rgba, _, _ = pb.getCameraImage(
        width_px,
        height_px,
        view,
        proj,
        renderer=pb.ER_TINY_RENDERER,
        lightDirection=[0.4, -0.6, 1.0],
        shadow=1,
        physicsClientId=cid,
    )
    return np.reshape(np.asarray(rgba, dtype=np.uint8), (height_px, width_px, 4))[:, :, :3].copy()


def save_picture(cell: SimCell, path: str | Path, width_px: int = 800, height_px: int = 600) -> Path:
    """Render the scene and write it to ``path`` (PNG) atomically."""
    p = Path(path)
    if p.suffix.lower() != ".png":
        raise SimError(f"a picture of the cell is a PNG file; got {str(p)!r}")
    if not p.parent.is_dir():
        raise SimError(f"cannot write {str(p)!r}: the folder {str(p.parent)!r} does not exist")
    img = render_cell(cell, width_px, height_px)
    ok, png = cv2.imencode(".png", cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
    if not ok:  # pragma: no cover - OpenCV always encodes a uint8 RGB image
        raise SimError("OpenCV could not encode the picture as PNG")
    return write_bytes_atomic(p, png.tobytes())
