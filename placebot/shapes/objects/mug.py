"""``mug``: a ceramic coffee mug with a C-shaped handle.

Frame: z is the mug's axis with the opening toward +z, the origin is the centre of the
underside of the bottom (the mug's lowest point upright), so the body spans z in
[0, ``height_m``]. The handle lies in the x-z plane on the +x side; the grasp pinches the wall
at the rim on the opposite (-x) side.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from placebot.geometry.primitives import annular_sectors, cylinder, polyline_rods
from placebot.shapes.base import Grasp, Shape, ShapeFamily, check_int, check_min_thickness, check_positive
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.grasp_set import GraspFamily, grasp_set
from placebot.shapes.registry import register

MIN_HANDLE_THICKNESS_M = 0.008  # a handle thinner than this is not a ceramic mug's [m]
CERAMIC_DENSITY_KG_M3 = 2400.0
SECTOR_OVERLAP_RAD = 1e-3  # neighbouring wall sectors overlap so that their union is one solid


@dataclass(frozen=True)
class MugParams:
    """Mug dimensions [m] and tessellation."""

    outer_radius_m: float = 0.04  # outer radius of the wall
    height_m: float = 0.10  # from the underside to the rim
    wall_thickness_m: float = 0.004
    bottom_thickness_m: float = 0.006
    handle_thickness_m: float = 0.009  # diameter of the handle's rods
    handle_reach_m: float = 0.028  # how far the handle's outer side stands off the wall (x)
    handle_top_z_m: float = 0.083  # height of the handle's upper attachment (centreline)
    handle_bottom_z_m: float = 0.020  # height of the handle's lower attachment (centreline)
    grasp_depth_m: float = 0.012  # how far below the rim the fingertips pinch the wall
    grasp_clearance_m: float = 0.01  # gripper opening beyond the wall thickness
    sectors: int = 16  # angular sectors of the wall

    def __post_init__(self) -> None:
        check_positive(
            self,
            "outer_radius_m",
            "height_m",
            "wall_thickness_m",
            "bottom_thickness_m",
            "handle_thickness_m",
            "handle_reach_m",
            "handle_top_z_m",
            "handle_bottom_z_m",
            "grasp_depth_m",
            "grasp_clearance_m",
        )
        check_int(self, "sectors", 8)
        check_min_thickness(self, "wall_thickness_m", "bottom_thickness_m")
        if self.handle_thickness_m < MIN_HANDLE_THICKNESS_M:
            raise ShapeParamsError(
                f"MugParams.handle_thickness_m = {self.handle_thickness_m} m must be at least "
                f"{MIN_HANDLE_THICKNESS_M} m"
            )
        if self.wall_thickness_m >= self.outer_radius_m / 2:
            raise ShapeParamsError(
                f"MugParams.wall_thickness_m = {self.wall_thickness_m} m must be less than half of "
                f"outer_radius_m = {self.outer_radius_m} m"
            )
        if self.bottom_thickness_m >= self.height_m / 2:
            raise ShapeParamsError(
                f"MugParams.bottom_thickness_m = {self.bottom_thickness_m} m must be less than half of "
                f"height_m = {self.height_m} m"
            )
        r = self.handle_thickness_m / 2
        zb, zt = self.handle_bottom_z_m, self.handle_top_z_m
        if not (r <= zb and zb + 4 * r < zt <= self.height_m - r):
            raise ShapeParamsError(
                f"MugParams.handle_bottom_z_m = {zb} m and handle_top_z_m = {zt} m "
                f"must satisfy {r} <= handle_bottom_z_m, handle_bottom_z_m + {4 * r} < handle_top_z_m "
                f"<= height_m - {r} = {self.height_m - r} m"
            )
        if self.handle_reach_m <= self.handle_thickness_m:
            raise ShapeParamsError(
                f"MugParams.handle_reach_m = {self.handle_reach_m} m must exceed handle_thickness_m = "
                f"{self.handle_thickness_m} m, or the handle has no hole"
            )
        if self.grasp_depth_m >= self.height_m - self.bottom_thickness_m:
            raise ShapeParamsError(
                f"MugParams.grasp_depth_m = {self.grasp_depth_m} m must be less than the inner depth "
                f"{self.height_m - self.bottom_thickness_m} m"
            )


def _handle_centreline(p: MugParams) -> np.ndarray:
    """Polyline (6,3) [m] of the handle's centreline in the x-z plane: a C with rounded corners.

    Its two ends are embedded in the wall (between the inner and outer wall radii) so that the
    handle's rods overlap the wall.
    """
    r = p.handle_thickness_m / 2
    x_in = p.outer_radius_m - p.wall_thickness_m / 2  # ends buried mid-wall
    x_out = p.outer_radius_m + p.handle_reach_m - r  # centreline of the handle's outer side
    zt, zb = p.handle_top_z_m, p.handle_bottom_z_m
    corner = min(0.3 * (zt - zb), 0.4 * (x_out - x_in))  # size of the chamfered corners
    return np.array(
        [
            [x_in, 0.0, zt],
            [x_out - corner, 0.0, zt],
            [x_out, 0.0, zt - corner],
            [x_out, 0.0, zb + corner],
            [x_out - corner, 0.0, zb],
            [x_in, 0.0, zb],
        ]
    )


class Mug(ShapeFamily):
    name = "mug"
    kind = "object"
    description = "a ceramic mug: a cylindrical cup, open at the top, with a C-shaped handle"
    Params = MugParams

    def _build(self, p: MugParams) -> Shape:
        r_in = p.outer_radius_m - p.wall_thickness_m
        wall = annular_sectors(
            r_in, p.outer_radius_m, 0.0, p.height_m, p.sectors, name="wall", overlap_rad=SECTOR_OVERLAP_RAD
        )
        # the bottom disc reaches into the middle of the wall, so the two overlap
        bottom = cylinder(r_in + p.wall_thickness_m / 2, p.bottom_thickness_m, p.sectors, name="bottom")
        handle = polyline_rods(_handle_centreline(p), p.handle_thickness_m / 2, segments=12, name="handle")

        # grasp: pinch the wall at the rim on -x, fingers closing radially (along x), approach from above
        T = np.eye(4)
        T[:3, :3] = np.column_stack([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # TCP x, y, z
        T[:3, 3] = (-(p.outer_radius_m - p.wall_thickness_m / 2), 0.0, p.height_m - p.grasp_depth_m)
        parts = (bottom, *wall, *handle)
        own = Grasp(T_object_tcp=T, width_m=p.wall_thickness_m + p.grasp_clearance_m, name="rim")
        families = (
            GraspFamily("rim", T, (0.0, 45.0, 90.0, 270.0, 315.0), (0.0, 30.0, 60.0, -30.0), "x", p.grasp_clearance_m),
        )
        return Shape(
            name=self.name,
            kind="object",
            parts=parts,
            params=asdict(p),
            frame="z is the mug's axis, opening toward +z, origin at the centre of the underside; "
            "the handle is on +x in the x-z plane",
            density_kg_m3=CERAMIC_DENSITY_KG_M3,
            grasps=grasp_set(parts, own, families),
            description=self.description,
        )


register(Mug())
