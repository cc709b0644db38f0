"""A Bumblebee2 stereo frame into two images: pure numpy and OpenCV on arrays.

In Format7 mode 3 the camera sends one 16-bit image whose every pixel carries one byte of
each camera: byte 0 of pixel k (even bytes of the buffer) is one camera's pixel k, byte 1 (odd
bytes) the other's. Which camera comes first is the camera's IMAGE_DATA_FORMAT setting
(:mod:`drivers.bumblebee2.registers`); after de-interleaving, a colour pair is two Bayer
mosaics, debayered with the OpenCV conversion of the tile the camera reports.
"""

from __future__ import annotations

import cv2
import numpy as np

BAYER_TILES: dict[str, int] = {
    "RGGB": cv2.COLOR_BayerRGGB2RGB,
    "GRBG": cv2.COLOR_BayerGRBG2RGB,
    "GBRG": cv2.COLOR_BayerGBRG2RGB,
    "BGGR": cv2.COLOR_BayerBGGR2RGB,
}
"""OpenCV's conversion per tile, named by the 2x2 tile's top-left, top-right, bottom-left and
bottom-right colours (the camera's BAYER_TILE_MAPPING register spells it the same way)."""
FIRST_IMAGES: tuple[str, ...] = ("right", "left")


def deinterleave(raw: np.ndarray, width: int, height: int, first: str = "right") -> tuple[np.ndarray, np.ndarray]:
    """``(left, right)`` (height, width) uint8 images from the interleaved buffer ``raw``
    (2 x width x height bytes, as uint8 or the frame's uint16 view); ``first`` names the camera
    of the even bytes."""
    if first not in FIRST_IMAGES:
        raise ValueError(f"first must be one of {', '.join(FIRST_IMAGES)}, got {first!r}")
    b = np.frombuffer(np.ascontiguousarray(raw).data, dtype=np.uint8)
    if b.size != 2 * width * height:
        raise ValueError(f"an interleaved {width}x{height} pair has {2 * width * height} bytes, got {b.size}")
    pix = b.reshape(height, width, 2)
    even, odd = np.ascontiguousarray(pix[:, :, 0]), np.ascontiguousarray(pix[:, :, 1])
    return (odd, even) if first == "right" else (even, odd)


def interleave(left: np.ndarray, right: np.ndarray, first: str = "right") -> np.ndarray:
    """The inverse of :func:`deinterleave`: the (height, 2 x width) uint8 buffer a camera sends."""
    a, b = (right, left) if first == "right" else (left, right)
    h, w = left.shape
    out = np.empty((h, w, 2), dtype=np.uint8)
    out[:, :, 0], out[:, :, 1] = a, b
    return out.reshape(h, 2 * w)


def debayer(mosaic: np.ndarray, tile: str) -> np.ndarray:
    """The (H, W, 3) RGB image of a Bayer ``mosaic`` (H, W) uint8 with the 2x2 ``tile``."""
    if tile not in BAYER_TILES:
        raise ValueError(f"unknown Bayer tile {tile!r}; valid: {', '.join(BAYER_TILES)}")
    return cv2.cvtColor(mosaic, BAYER_TILES[tile])


def pair_images(
    raw: np.ndarray, width: int, height: int, tile: str | None, first: str = "right"
) -> tuple[np.ndarray, np.ndarray]:
    """``(left, right)`` of one frame: RGB (H, W, 3) with a Bayer ``tile``, mono (H, W) without."""
    left, right = deinterleave(raw, width, height, first)
    if tile is None:
        return left, right
    return debayer(left, tile), debayer(right, tile)
