"""The calibration board: a ChArUco board (chessboard with ArUco markers in its white squares),
or a plain chessboard as a fallback.

The board frame: origin at the outer corner of the first square, x along ``squares_x``,
y along ``squares_y``, z out of the printed face's back (OpenCV's convention: the board's
corners have z = 0 and a camera facing the printed side sees it with z pointing away).
"""

from __future__ import annotations

from functools import cached_property
from typing import Literal

import cv2
import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from placebot.calibration.errors import BoardError
from placebot.errors import choices

DICTIONARIES: dict[str, int] = {
    "DICT_4X4_50": cv2.aruco.DICT_4X4_50,
    "DICT_4X4_100": cv2.aruco.DICT_4X4_100,
    "DICT_5X5_50": cv2.aruco.DICT_5X5_50,
    "DICT_5X5_100": cv2.aruco.DICT_5X5_100,
    "DICT_6X6_50": cv2.aruco.DICT_6X6_50,
    "DICT_6X6_250": cv2.aruco.DICT_6X6_250,
}


class BoardSpec(BaseModel):
    """A board: ``squares_x`` x ``squares_y`` squares of ``square_m`` [m]; for ChArUco, markers of
    ``marker_m`` [m] from ``dictionary``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kind: Literal["charuco", "chessboard"] = "charuco"
    squares_x: int = Field(default=7, ge=3, le=40, description="squares along the board's x axis")
    squares_y: int = Field(default=5, ge=3, le=40, description="squares along the board's y axis")
    square_m: float = Field(default=0.04, gt=0.0, le=1.0, description="side of one square [m]")
    marker_m: float = Field(default=0.03, gt=0.0, le=1.0, description="side of a ChArUco marker [m]")
    dictionary: str = Field(default="DICT_4X4_50", description="ArUco dictionary of the markers")

    @model_validator(mode="after")
    def _check(self) -> BoardSpec:
        if self.dictionary not in DICTIONARIES:
            raise ValueError(f"unknown dictionary {self.dictionary!r}; choose one of {choices(DICTIONARIES)}")
        if self.kind == "charuco":
            if self.marker_m >= self.square_m:
                raise ValueError(f"marker_m ({self.marker_m}) must be smaller than square_m ({self.square_m})")
            markers = (self.squares_x * self.squares_y) // 2
            size = int(self.dictionary.split("_")[-1])
            if markers > size:
                raise ValueError(f"{self.dictionary} has {size} markers; the board needs {markers}")
        return self

    @property
    def size_m(self) -> tuple[float, float]:
        """The board's squares span (x, y) [m]."""
        return self.squares_x * self.square_m, self.squares_y * self.square_m

    @property
    def num_corners(self) -> int:
        """Inner corners of the board (those a detection can find)."""
        return (self.squares_x - 1) * (self.squares_y - 1)

    @cached_property
    def corners_m(self) -> np.ndarray:
        """The inner corners (num_corners, 3) [m] in the board frame, in OpenCV's id order
        (row by row along x, z = 0)."""
        ix, iy = np.meshgrid(np.arange(1, self.squares_x), np.arange(1, self.squares_y))
        pts = np.stack([ix.ravel(), iy.ravel(), np.zeros(ix.size)], axis=1) * self.square_m
        return pts.astype(np.float64)

    def cv_board(self) -> cv2.aruco.CharucoBoard:
        """The OpenCV ChArUco board (also used to draw a chessboard: the markers are ignored)."""
        dictionary = cv2.aruco.getPredefinedDictionary(DICTIONARIES[self.dictionary])
        return cv2.aruco.CharucoBoard((self.squares_x, self.squares_y), self.square_m, self.marker_m, dictionary)

    def image(self, px_per_m: float, margin_px: int = 0) -> np.ndarray:
        """The printable board (uint8 grey), ``px_per_m`` [px/m], with a white margin of
        ``margin_px`` [px] around the squares."""
        w_m, h_m = self.size_m
        size = (round(w_m * px_per_m) + 2 * margin_px, round(h_m * px_per_m) + 2 * margin_px)
        if self.kind == "charuco":
            return self.cv_board().generateImage(size, marginSize=margin_px, borderBits=1)
        img = np.full((size[1], size[0]), 255, np.uint8)
        for j in range(self.squares_y):
            for i in range(self.squares_x):
                if (i + j) % 2 == 0:
                    x0, y0 = (
                        margin_px + round(i * self.square_m * px_per_m),
                        margin_px + round(j * self.square_m * px_per_m),
                    )
                    x1 = margin_px + round((i + 1) * self.square_m * px_per_m)
                    y1 = margin_px + round((j + 1) * self.square_m * px_per_m)
                    img[y0:y1, x0:x1] = 0
        return img


def board_from_dict(table: object, source: str = "[calibration.board]") -> BoardSpec:
    """A :class:`BoardSpec` from a TOML table; :class:`BoardError` naming the bad key."""
    from pydantic import ValidationError

    if not isinstance(table, dict):
        raise BoardError(f"{source} must be a table, got {type(table).__name__}")
    try:
        return BoardSpec(**table)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(x) for x in err["loc"])
        raise BoardError(f"{source}{'.' + where if where else ''}: {err['msg']}") from exc
