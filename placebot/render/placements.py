"""A contact sheet of placements: one tile per placement, the area in grey and the object
coloured by its label (green valid, amber stable but not preferred, red unstable)."""

from __future__ import annotations

import tempfile
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from placebot.geometry.transforms import quat_from_matrix
from placebot.io.atomic import write_bytes_atomic
from placebot.physics._pybullet import connect_direct, pb
from placebot.shapes.base import Shape

COLORS_RGBA = {
    "valid": (0.15, 0.75, 0.25, 1.0),
    "stable": (0.95, 0.65, 0.1, 1.0),
    "unstable": (0.85, 0.15, 0.15, 1.0),
}
AREA_RGBA = (0.62, 0.64, 0.68, 1.0)


def _visual(cid: int, shape: Shape, rgba: tuple[float, ...], tmp: Path) -> int:
    path = tmp / f"{shape.name}_{id(shape)}.obj"
    m = shape.surface
    lines = [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in m.vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in m.faces]
    path.write_text("\n".join(lines) + "\n")
    return pb.createVisualShape(pb.GEOM_MESH, fileName=str(path), rgbaColor=list(rgba), physicsClientId=cid)


def render_placements(
    obj: Shape,
    area: Shape,
    poses: np.ndarray,
    labels: Sequence[str],
    captions: Sequence[str],
    path: str | Path,
    tile_px: int = 360,
    columns: int = 4,
) -> Path:
    """Render each ``T_area_object`` in ``poses`` (N,4,4) to one PNG at ``path``."""
    n = len(poses)
    if n == 0:
        raise ValueError("nothing to render: no placements given")
    cid = connect_direct()
    tiles = []
    try:
        with tempfile.TemporaryDirectory(prefix="placebot-render-") as td:
            tmp = Path(td)
            pb.createMultiBody(0, -1, _visual(cid, area, AREA_RGBA, tmp), physicsClientId=cid)
            bodies = {
                lab: pb.createMultiBody(
                    0, -1, _visual(cid, obj, COLORS_RGBA[lab], tmp), basePosition=[0, 0, -50], physicsClientId=cid
                )
                for lab in COLORS_RGBA
            }
            lo, hi = area.bounds
            centre = (lo + hi) / 2.0
            size = float(np.linalg.norm(hi - lo))
            size = max(size, float(np.linalg.norm(obj.bounds[1] - obj.bounds[0])) * 1.5)
            view = pb.computeViewMatrixFromYawPitchRoll(
                cameraTargetPosition=centre.tolist(),
                distance=1.3 * size,
                yaw=35.0,
                pitch=-30.0,
                roll=0.0,
                upAxisIndex=2,
            )
            proj = pb.computeProjectionMatrixFOV(fov=45.0, aspect=1.0, nearVal=0.01, farVal=20.0)
            for T, lab, cap in zip(poses, labels, captions):
                for b in bodies.values():
                    pb.resetBasePositionAndOrientation(b, [0, 0, -50], [0, 0, 0, 1], physicsClientId=cid)
                pb.resetBasePositionAndOrientation(
                    bodies[lab], T[:3, 3].tolist(), quat_from_matrix(T[:3, :3]).tolist(), physicsClientId=cid
                )
                _, _, rgba, _, _ = pb.getCameraImage(
                    tile_px,
                    tile_px,
                    view,
                    proj,
                    renderer=pb.ER_TINY_RENDERER,
                    lightDirection=[0.4, -0.6, 1.0],
                    shadow=0,
                    physicsClientId=cid,
                )
                rgb = np.reshape(np.asarray(rgba, dtype=np.uint8), (tile_px, tile_px, 4))[:, :, :3]
                img = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)
                color = tuple(int(255 * c) for c in COLORS_RGBA[lab][:3][::-1])
                cv2.rectangle(img, (0, 0), (tile_px - 1, tile_px - 1), color, 6)
                cv2.putText(img, cap, (10, tile_px - 12), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (20, 20, 20), 1, cv2.LINE_AA)
                tiles.append(img)
    finally:
        pb.disconnect(physicsClientId=cid)
    cols = min(columns, n)
    rows = (n + cols - 1) // cols
    blank = np.full_like(tiles[0], 255)
    tiles += [blank] * (rows * cols - n)
    sheet = np.vstack([np.hstack(tiles[r * cols : (r + 1) * cols]) for r in range(rows)])
    ok, png = cv2.imencode(".png", sheet)
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return write_bytes_atomic(path, png.tobytes())
