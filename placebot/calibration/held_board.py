"""The calibration board as an object the gripper holds, like a paddle: a plate of
``thickness_m`` [m] whose printed face is the board frame's z = 0 plane (the pattern of
:class:`BoardSpec` and a white ``margin_m`` [m] around it) and which extends below the pattern
(+y of the board frame) by a ``handle_m`` [m] strip the plates clamp.

Its grasp: the tcp midway between the fingertips at ``grip_depth_m`` [m] into the strip, the
approach (tcp z) towards the pattern (board -y), the plates closing along the board's normal
(tcp y = board z). So ``T_tool_board`` (the board in the tcp frame) is known by construction up
to how the technician clamps it: the hand-eye calibration solves it anyway.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from placebot.calibration.board import BoardSpec
from placebot.geometry.primitives import box_between
from placebot.geometry.transforms import invert, make_pose
from placebot.shapes.base import Grasp, Shape

BOARD_OBJECT = "calibration-board"
R_BOARD_TCP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


class BoardMount(BaseModel):
    """How the board is made and held."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    board: BoardSpec = Field(default_factory=BoardSpec)
    margin_m: float = Field(default=0.01, ge=0.0, le=0.1, description="white border around the pattern [m]")
    handle_m: float = Field(
        default=0.05, gt=0.0, le=0.3, description="the strip below the pattern the plates clamp [m]"
    )
    grip_depth_m: float = Field(default=0.015, gt=0.0, description="the tcp this far into the strip [m]")
    thickness_m: float = Field(default=0.006, gt=0.0, le=0.04, description="the plate's thickness [m]")
    density_kg_m3: float = Field(default=500.0, gt=0.0, description="the plate's density (foam board) [kg/m^3]")

    def T_board_tcp(self) -> np.ndarray:
        """The tcp in the board frame (4,4) [m]."""
        w, h = self.board.size_m
        y = h + self.margin_m + self.handle_m - self.grip_depth_m
        return make_pose(R_BOARD_TCP, np.array([w / 2, y, self.thickness_m / 2]))

    def T_tool_board(self) -> np.ndarray:
        """The board in the tcp frame (4,4) [m]: the nominal hand-eye ``T_tool_board``."""
        return invert(self.T_board_tcp())

    def shape(self) -> Shape:
        """The board as a graspable object whose model frame is the board frame."""
        w, h = self.board.size_m
        m = self.margin_m
        part = box_between((-m, -m, 0.0), (w + m, h + m + self.handle_m, self.thickness_m), "board")
        grasp = Grasp(self.T_board_tcp(), self.thickness_m, "handle")
        return Shape(
            name=BOARD_OBJECT,
            kind="object",
            parts=(part,),
            params={"board": self.board.model_dump(), "margin_m": m, "handle_m": self.handle_m},
            frame="the board frame: origin at the pattern's first outer corner, printed face z = 0",
            density_kg_m3=self.density_kg_m3,
            grasps=(grasp,),
            description="the ChArUco calibration board, held by its handle",
            source="calibration",
        )
