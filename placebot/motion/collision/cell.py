"""The cell's layout: where the table is relative to the robot.

The robot stands on the table: its base frame (``base_link``, z up) lies on the table top, so
the table top is the plane z = 0 of the base frame and the table is a box below it. Placing
areas stand on the same table: an area whose model frame has its bottom at z = 0 (the racks,
the pen holder, the stemware holder) has ``T_base_area`` with z = 0; the ``flat`` area, whose
frame is its top surface 3 cm above its bottom, has z = 0.03. An area that would sink into the
table is an error (:meth:`placebot.motion.collision.scene.CollisionScene.set_area_pose`).

The cell's geometry is the ``[cell]`` section, defined once here and shared by the planner
(its collision table), the simulated cell (its table and floor) and every module that needs
the ready pose. Default table: 1.2 m (x) by 1.0 m (y), 5 cm thick (for collision checks), its
top 0.75 m above the floor, from 0.3 m behind the base to 0.9 m in front of it, centred across
it: the Viper's reach (0.85 m to the wrist centre) is over it.
"""

from __future__ import annotations

from typing import Annotated

import numpy as np

from placebot.motion.errors import CollisionConfigError
from placebot.motion.limits import READY_JOINTS_DEG
from placebot.validation.config_model import ConfigModel, Field, Float

Length = Annotated[Float, Field(gt=0)]


class CellLayout(ConfigModel):
    """The cell (``[cell]``): the table the robot stands on as a box [m] in the robot's base
    frame, top face at z = 0, ``table_size_m`` (x, y) [m], ``table_thickness_m`` thick, its
    centre at ``table_center_m`` (x, y) [m], its top ``table_height_m`` [m] above the floor;
    and the arm's ready pose ``ready_joints_deg`` (6,) [deg]."""

    config_error = CollisionConfigError

    table_size_m: tuple[Length, ...] = Field((1.2, 1.0), min_length=2, max_length=2)
    table_center_m: tuple[Float, ...] = Field((0.3, 0.0), min_length=2, max_length=2)
    table_height_m: Float = Field(0.75, gt=0)
    table_thickness_m: Float = Field(0.05, gt=0)
    ready_joints_deg: tuple[Float, ...] = Field(READY_JOINTS_DEG, min_length=6, max_length=6)

    @property
    def size_x_m(self) -> float:
        return self.table_size_m[0]

    @property
    def size_y_m(self) -> float:
        return self.table_size_m[1]

    @property
    def center_x_m(self) -> float:
        return self.table_center_m[0]

    @property
    def center_y_m(self) -> float:
        return self.table_center_m[1]

    @property
    def thickness_m(self) -> float:
        return self.table_thickness_m

    @property
    def ready_q_rad(self) -> np.ndarray:
        """The ready pose (6,) [rad]."""
        return np.radians(self.ready_joints_deg)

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
