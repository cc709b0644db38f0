"""``tuning-fork``: a steel tuning fork.

Frame: z is the fork's long axis, the origin is the centre of the handle's bottom end (the
fork's lowest point stood on its handle), so the fork spans z in [0, ~``total_length_m``]. The
round handle (stem) runs from z = 0 to ``handle_length_m``; above it a U-shaped yoke (a half
ring in the x-z plane, open toward +z) joins two parallel rectangular tines that run up to
the top. The tines lie side by side along x, separated by ``tine_gap_m``; their thin side
(``tine_thickness_m``) is along y. Material: steel, 7850 kg/m^3.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from placebot.geometry.primitives import annular_sectors, box_between, cylinder
from placebot.geometry.transforms import make_pose, rot_x
from placebot.shapes.base import Grasp, Shape, ShapeFamily, check_int, check_min_thickness, check_positive
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.grasp_set import EVERY_45_DEG, GraspFamily, grasp_set
from placebot.shapes.registry import register

STEEL_DENSITY_KG_M3 = 7850.0
SECTOR_OVERLAP_RAD = 1e-3  # neighbouring yoke sectors overlap so that their union is one solid
JOINT_OVERLAP_M = 0.001  # how far neighbouring parts (stem, yoke, tines) reach into each other [m]


@dataclass(frozen=True)
class TuningForkParams:
    """Tuning-fork dimensions [m] and tessellation."""

    handle_radius_m: float = 0.004
    handle_length_m: float = 0.07  # the round stem, from z = 0
    tine_width_m: float = 0.005  # tine cross-section along x
    tine_thickness_m: float = 0.004  # tine cross-section along y (also the yoke's thickness)
    tine_gap_m: float = 0.009  # clear gap between the tines (x)
    tine_length_m: float = 0.11  # straight part of the tines, above the yoke's centre
    yoke_sectors: int = 4  # sectors of the U-shaped half ring
    handle_sides: int = 16  # sides of the handle's polygonal cross-section
    grasp_height_m: float = 0.035  # height of the grasp on the handle
    grasp_clearance_m: float = 0.01  # gripper opening beyond the handle's diameter

    def __post_init__(self) -> None:
        check_positive(
            self,
            "handle_radius_m",
            "handle_length_m",
            "tine_width_m",
            "tine_thickness_m",
            "tine_gap_m",
            "tine_length_m",
            "grasp_height_m",
            "grasp_clearance_m",
        )
        check_int(self, "yoke_sectors", 2)
        check_int(self, "handle_sides", 6)
        check_min_thickness(self, "tine_width_m", "tine_thickness_m", "tine_gap_m")
        if self.handle_radius_m > self.yoke_outer_radius_m:
            raise ShapeParamsError(
                f"TuningForkParams.handle_radius_m = {self.handle_radius_m} m must not exceed the yoke's outer "
                f"radius tine_gap_m / 2 + tine_width_m = {self.yoke_outer_radius_m} m"
            )
        if not self.handle_radius_m <= self.grasp_height_m <= self.handle_length_m - self.handle_radius_m:
            raise ShapeParamsError(
                f"TuningForkParams.grasp_height_m = {self.grasp_height_m} m must lie on the handle, in "
                f"[{self.handle_radius_m}, {self.handle_length_m - self.handle_radius_m}] m"
            )
        if 2 * self.handle_radius_m + self.grasp_clearance_m > 0.05:
            raise ShapeParamsError(
                f"TuningForkParams.handle_radius_m = {self.handle_radius_m} m and grasp_clearance_m = "
                f"{self.grasp_clearance_m} m need a gripper opening above 0.05 m"
            )

    @property
    def yoke_outer_radius_m(self) -> float:
        """Outer radius [m] of the U-shaped yoke."""
        return self.tine_gap_m / 2 + self.tine_width_m

    @property
    def yoke_centre_z_m(self) -> float:
        """Height [m] of the yoke's centre: its bottom sinks ``JOINT_OVERLAP_M`` into the handle."""
        return self.handle_length_m - JOINT_OVERLAP_M + self.yoke_outer_radius_m

    @property
    def total_length_m(self) -> float:
        """Length [m] from the handle's end to the tines' tips."""
        return self.yoke_centre_z_m + self.tine_length_m


class TuningFork(ShapeFamily):
    name = "tuning-fork"
    kind = "object"
    description = "a steel tuning fork: a round handle, a U-shaped yoke and two parallel tines"
    Params = TuningForkParams

    def _build(self, p: TuningForkParams) -> Shape:
        handle = cylinder(p.handle_radius_m, p.handle_length_m, p.handle_sides, name="handle")
        r_in, r_out = p.tine_gap_m / 2, p.yoke_outer_radius_m
        t = p.tine_thickness_m / 2
        zc = p.yoke_centre_z_m
        # the yoke: the lower half (angles pi..2pi) of a ring built in the x-y plane, turned so that
        # its y becomes the model's z and centred at height zc
        ring = annular_sectors(
            r_in, r_out, -t, t, 2 * p.yoke_sectors, name="yoke", phase_rad=np.pi, overlap_rad=SECTOR_OVERLAP_RAD
        )
        T_yoke = make_pose(rot_x(np.pi / 2), np.array([0.0, 0.0, zc]))
        yoke = [s.transformed(T_yoke) for s in ring[: p.yoke_sectors]]
        # a block where the handle meets the yoke, filling the notch under the U's bottom; it stays
        # below the U's inner bottom so that it does not touch the gap between the tines
        w = min(p.handle_radius_m, r_out)
        neck_top = zc - r_in - JOINT_OVERLAP_M / 2
        neck = box_between((-w, -t, p.handle_length_m - JOINT_OVERLAP_M), (w, t, neck_top), "neck")
        z_tip = zc + p.tine_length_m
        tines = [
            box_between((r_in, -t, zc - JOINT_OVERLAP_M), (r_out, t, z_tip), "tine_pos_x"),
            box_between((-r_out, -t, zc - JOINT_OVERLAP_M), (-r_in, t, z_tip), "tine_neg_x"),
        ]

        # grasp: the handle, fingers closing along y, approach along -x
        T = np.eye(4)
        T[:3, :3] = np.column_stack([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # TCP x, y, z
        T[:3, 3] = (0.0, 0.0, p.grasp_height_m)
        parts = (handle, neck, *yoke, *tines)
        own = Grasp(T_object_tcp=T, width_m=2 * p.handle_radius_m + p.grasp_clearance_m, name="handle")
        families = (
            GraspFamily(
                "handle", T, EVERY_45_DEG, (0.0, 30.0, -30.0), "y", p.grasp_clearance_m, slides_m=(0.0, 0.03, 0.06)
            ),
        )
        return Shape(
            name=self.name,
            kind="object",
            parts=parts,
            params=asdict(p),
            frame="z along the fork from the handle's end (z=0) to the tines' tips, the tines side by side along x",
            density_kg_m3=STEEL_DENSITY_KG_M3,
            grasps=grasp_set(parts, own, families),
            description=self.description,
        )


register(TuningFork())
