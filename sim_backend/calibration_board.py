"""The calibration board in the simulated cell: the cell's held object is the board
(``[sim] object = "calibration-board"``), held by its handle
(:class:`placebot.calibration.held_board.BoardMount`), and the simulated camera paints its
printed face with the ChArUco pattern instead of the solid texture.

The pattern is looked up where each pixel's ray meets the face's plane (cast again from the
camera's centre: TinyRenderer's depth is interpolated across a triangle without perspective
correction, millimetres off on a plate of two triangles), bilinear, from a texture blurred
by a Gaussian of ``blur_m`` [m] (about half a pixel's footprint at the working distance: the
lens's blur, and no aliasing of the squares' edges). The plate's sides and back are grey.
"""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np

from placebot.calibration.held_board import BOARD_OBJECT, BoardMount
from placebot.shapes.base import Shape
from placebot.shapes.registry import get_shape

PX_PER_M = 2000.0
BLUR_M = 0.0007
FACE_TOL_M = 0.002
SIDE_ALBEDO = 0.5
BLACK, WHITE = 0.06, 0.9
ROW = 1024

__all__ = ["BOARD_OBJECT", "board_albedo", "held_shape", "is_board"]


def is_board(name: str) -> bool:
    return name == BOARD_OBJECT


def held_shape(name: str) -> Shape:
    """The shape of the cell's held object ``name``: the board, or a database or library object."""
    return BoardMount().shape() if is_board(name) else get_shape(name, "object")


def _lookup(tex: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Bilinear samples of ``tex`` at texel coordinates ``u``, ``v`` (N,) (remap wants rows under 32767)."""
    n = len(u)
    pad = -n % ROW
    maps = [np.concatenate([a.astype(np.float32), np.zeros(pad, np.float32)]).reshape(-1, ROW) for a in (u, v)]
    return cv2.remap(tex, maps[0], maps[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE).ravel()[:n]


def board_albedo(mount: BoardMount, T_model_body: np.ndarray) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """The albedo (N,) of points (N,3) [m] given in the body's frame, seen from the camera's
    centre (3,) [m] in that frame; ``T_model_body`` is the body frame (PyBullet's inertial
    frame of the board) in the board (model) frame."""
    board = mount.board
    margin_px = round((mount.margin_m + 0.01) * PX_PER_M)
    img = board.image(PX_PER_M, margin_px).astype(np.float32) / 255.0
    tex = (BLACK + (WHITE - BLACK) * cv2.GaussianBlur(img, (0, 0), BLUR_M * PX_PER_M)).astype(np.float32)
    w_m, h_m = board.size_m
    R, t = T_model_body[:3, :3], T_model_body[:3, 3]

    def albedo(points_body: np.ndarray, centre_body: np.ndarray) -> np.ndarray:
        p = points_body @ R.T + t
        c = R @ centre_body + t
        out = np.full(len(p), SIDE_ALBEDO, np.float32)
        face = (np.abs(p[:, 2]) < FACE_TOL_M) & (c[2] < 0)  # the printed side, seen from its front
        d = p[face] - c
        s = -c[2] / d[:, 2]
        q = c + s[:, None] * d  # where the ray meets the printed face's plane
        albedo_face = np.full(len(q), WHITE, np.float32)
        inside = (q[:, 0] > -0.01) & (q[:, 0] < w_m + 0.01) & (q[:, 1] > -0.01) & (q[:, 1] < h_m + 0.01)
        if inside.any():
            albedo_face[inside] = _lookup(
                tex, q[inside, 0] * PX_PER_M + margin_px - 0.5, q[inside, 1] * PX_PER_M + margin_px - 0.5
            )
        out[face] = albedo_face
        return out

    return albedo
