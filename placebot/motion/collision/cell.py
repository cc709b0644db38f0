"""The cell's layout: where the table is relative to the robot.

The robot stands on the table: its base frame (``base_link``, z up) lies on the table top, so
the table top is the plane z = 0 of the base frame and the table is a box below it. Placing
areas stand on the same table: an area whose model frame has its bottom at z = 0 (the racks,
the pen holder, the stemware holder) has ``T_base_area`` with z = 0; the ``flat`` area, whose
frame is its top surface 3 cm above its bottom, has z = 0.03. An area that would sink into the
table is an error (:meth:`placebot.motion.collision.scene.CollisionScene.set_area_pose`).

Default table: 1.2 m (x) by 1.6 m (y), 5 cm thick, from 0.25 m behind the base to 0.95 m in
front of it, centred across it: the Viper's reach (0.85 m to the wrist centre) is over it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from placebot.motion.errors import CollisionConfigError
from placebot.validation import check_positive


@dataclass(frozen=True)
class CellLayout:
    """The table as a box [m] in the robot's base frame: top face at z = 0, ``size_x_m`` by
    ``size_y_m``, ``thickness_m`` thick, its centre at (``center_x_m``, ``center_y_m``)."""

    size_x_m: float = 1.2
    size_y_m: float = 1.6
    thickness_m: float = 0.05
    center_x_m: float = 0.35
    center_y_m: float = 0.0

    def __post_init__(self) -> None:
        check_positive(
            self, "size_x_m", "size_y_m", "thickness_m", error=CollisionConfigError, what="a positive number of metres"
        )
        for name in ("center_x_m", "center_y_m"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise CollisionConfigError(f"CellLayout.{name} must be a finite number of metres, got {v!r}")

    @property
    def T_base_table(self) -> np.ndarray:
        """The pose (4,4) of the table box's centre in the base frame."""
        T = np.eye(4)
        T[:3, 3] = (self.center_x_m, self.center_y_m, -self.thickness_m / 2.0)
        return T

    @property
    def half_extents_m(self) -> np.ndarray:
        """Half sizes (3,) [m] of the table box."""
        return np.array([self.size_x_m, self.size_y_m, self.thickness_m]) / 2.0

    def to_json(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}
