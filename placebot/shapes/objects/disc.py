"""``disc``: a compact disc (CD), a thin polycarbonate annulus.

Frame: z is the disc's normal, the origin is the centre of the hole on the disc's underside (its
lowest face lying flat), so the disc spans z in [0, ``thickness_m``]. The annulus is a ring of
flat convex sectors between the hole's radius and the outer radius; one sector's outer vertex
lies on +x, where the grasp pinches the edge.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from placebot.geometry.primitives import annular_sectors
from placebot.shapes.base import Grasp, Shape, ShapeFamily, check_int, check_min_thickness, check_positive
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.grasp_set import EVERY_45_DEG, GraspFamily, grasp_set
from placebot.shapes.registry import register

POLYCARBONATE_DENSITY_KG_M3 = 1200.0
SECTOR_OVERLAP_RAD = 1e-3  # neighbouring sectors overlap so that their union is one solid


@dataclass(frozen=True)
class DiscParams:
    """Disc dimensions [m] and tessellation; the defaults are a standard 12 cm CD."""

    outer_radius_m: float = 0.06
    hole_radius_m: float = 0.0075  # the central hole is 1.5 cm across
    thickness_m: float = 0.0012
    grasp_depth_m: float = 0.01  # how far inward from the outer edge the fingers pinch the disc
    grasp_clearance_m: float = 0.01  # gripper opening beyond the thickness
    sectors: int = 24  # angular sectors of the annulus

    def __post_init__(self) -> None:
        check_positive(self, "outer_radius_m", "hole_radius_m", "thickness_m", "grasp_depth_m", "grasp_clearance_m")
        check_int(self, "sectors", 8)
        # the default thickness is the minimum itself: let rounding noise below it pass
        check_min_thickness(self, "thickness_m", tolerance_m=1e-12)
        if self.hole_radius_m + 0.005 > self.outer_radius_m:
            raise ShapeParamsError(
                f"DiscParams.hole_radius_m = {self.hole_radius_m} m must be at least 5 mm smaller than "
                f"outer_radius_m = {self.outer_radius_m} m"
            )
        if self.grasp_depth_m >= self.outer_radius_m - self.hole_radius_m:
            raise ShapeParamsError(
                f"DiscParams.grasp_depth_m = {self.grasp_depth_m} m must be smaller than the ring's width "
                f"{self.outer_radius_m - self.hole_radius_m} m"
            )


class Disc(ShapeFamily):
    name = "disc"
    kind = "object"
    description = "a compact disc: a thin flat annulus with a central hole"
    Params = DiscParams

    def _build(self, p: DiscParams) -> Shape:
        ring = annular_sectors(
            p.hole_radius_m,
            p.outer_radius_m,
            0.0,
            p.thickness_m,
            p.sectors,
            name="ring",
            overlap_rad=SECTOR_OVERLAP_RAD,
        )
        # grasp: pinch the outer edge at +x, fingers closing along the normal, approach toward the centre
        T = np.eye(4)
        T[:3, :3] = np.column_stack([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])  # TCP x, y, z
        T[:3, 3] = (p.outer_radius_m - p.grasp_depth_m, 0.0, p.thickness_m / 2)
        parts = tuple(ring)
        own = Grasp(T_object_tcp=T, width_m=p.thickness_m + p.grasp_clearance_m, name="edge")
        families = (GraspFamily("edge", T, EVERY_45_DEG, (0.0, 30.0, 60.0, -30.0, -60.0), "x", p.grasp_clearance_m),)
        return Shape(
            name=self.name,
            kind="object",
            parts=parts,
            params=asdict(p),
            frame="z is the disc's normal, origin at the centre of the hole on the underside; "
            "the disc spans z in [0, thickness_m]",
            density_kg_m3=POLYCARBONATE_DENSITY_KG_M3,
            grasps=grasp_set(parts, own, families),
            description=self.description,
        )


register(Disc())
