"""``plate``: a ceramic dinner plate.

Frame: z is the plate normal (face up), the origin is the centre of the underside of the flat
base (the plate's lowest point upright), so the plate spans z in [0, ``rim_height_m``]. The
base is a flat disc; the rim is a conical shell of revolution that rises from the base's edge
to the outer edge at radius ``radius_m``. One rim sector's outer vertex lies on +x, where the
grasp pinches the rim.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from placebot.geometry.primitives import cylinder, revolved_shell
from placebot.shapes.base import Grasp, Shape, ShapeFamily, check_int, check_min_thickness, check_positive
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.grasp_set import EVERY_45_DEG, GraspFamily, grasp_set
from placebot.shapes.registry import register

CERAMIC_DENSITY_KG_M3 = 2400.0
SECTOR_OVERLAP_RAD = 1e-3  # neighbouring rim sectors overlap so that their union is one solid


@dataclass(frozen=True)
class PlateParams:
    """Dinner-plate dimensions [m] and tessellation."""

    radius_m: float = 0.125  # outer radius of the rim
    base_radius_m: float = 0.075  # radius of the flat base disc
    base_thickness_m: float = 0.004  # thickness of the base disc
    rim_height_m: float = 0.022  # height of the rim's outer top edge above the underside
    rim_thickness_m: float = 0.0035  # wall thickness of the rim, normal to its surface
    rim_overlap_m: float = 0.005  # radial overlap of the rim's inner end with the base
    grasp_depth_m: float = 0.012  # how far inward from the outer edge the fingers pinch the rim
    grasp_clearance_m: float = 0.01  # gripper opening beyond the pinched thickness
    sectors: int = 16  # angular sectors of the base and the rim

    def __post_init__(self) -> None:
        check_positive(
            self,
            "radius_m",
            "base_radius_m",
            "base_thickness_m",
            "rim_height_m",
            "rim_thickness_m",
            "rim_overlap_m",
            "grasp_depth_m",
            "grasp_clearance_m",
        )
        check_int(self, "sectors", 8)
        check_min_thickness(self, "base_thickness_m", "rim_thickness_m")
        if self.base_radius_m + 0.01 > self.radius_m:
            raise ShapeParamsError(
                f"PlateParams.base_radius_m = {self.base_radius_m} m must be at least 1 cm smaller than "
                f"radius_m = {self.radius_m} m so that the plate has a rim"
            )
        if self.rim_overlap_m >= self.base_radius_m:
            raise ShapeParamsError(
                f"PlateParams.rim_overlap_m = {self.rim_overlap_m} m must be smaller than "
                f"base_radius_m = {self.base_radius_m} m"
            )
        if self.rim_height_m < self.base_thickness_m + self.rim_thickness_m:
            raise ShapeParamsError(
                f"PlateParams.rim_height_m = {self.rim_height_m} m must be at least base_thickness_m + "
                f"rim_thickness_m = {self.base_thickness_m + self.rim_thickness_m} m"
            )
        if self.grasp_depth_m >= self.radius_m - self.base_radius_m:
            raise ShapeParamsError(
                f"PlateParams.grasp_depth_m = {self.grasp_depth_m} m must be smaller than the rim's radial "
                f"width radius_m - base_radius_m = {self.radius_m - self.base_radius_m} m"
            )
        start, _, angle = _rim_midline(self)
        if start[1] - self.rim_thickness_m / 2.0 * np.cos(angle) < 0.0:
            raise ShapeParamsError(
                f"PlateParams.rim_thickness_m = {self.rim_thickness_m} m is too thick for base_thickness_m = "
                f"{self.base_thickness_m} m: the rim's inner end would reach below the base"
            )


def _rim_midline(p: PlateParams) -> tuple[np.ndarray, np.ndarray, float]:
    """Start and end (r, z) [m] of the rim's mid-surface profile and its slope angle [rad].

    The start sits on the base's mid-plane, ``rim_overlap_m`` inside the base's edge; the end is
    chosen so that the thickened rim's outermost point is at ``radius_m`` and its top at
    ``rim_height_m``.
    """
    h = p.rim_thickness_m / 2.0
    start = np.array([p.base_radius_m - p.rim_overlap_m, p.base_thickness_m / 2.0])
    angle = np.arctan2(p.rim_height_m - start[1], p.radius_m - start[0])
    for _ in range(20):  # fixed point: the end's offset depends on the slope
        end = np.array([p.radius_m - h * np.sin(angle), p.rim_height_m - h * np.cos(angle)])
        angle = float(np.arctan2(end[1] - start[1], end[0] - start[0]))
    return start, end, angle


STEEP_BACK_OFF_M = 0.015
"""A rim pinched steeply from above (45 degrees and more) has the tool backed off by this much
[m]: the fingertips reach 5 mm past the grasp point, not 2 cm, and the lower one stays clear
of the surface the plate lies on."""


def _families(p: PlateParams, T_rim: np.ndarray) -> tuple[GraspFamily, ...]:
    """The rim turned all round, level or tilted 30 degrees; and steeply from above or below
    (45 to 75 degrees), backed off (:data:`STEEP_BACK_OFF_M`): the grasps of a plate lying on a
    table or standing in a slot."""
    return (
        GraspFamily("rim", T_rim, EVERY_45_DEG, (0.0, 30.0, -30.0), "x", p.grasp_clearance_m),
        GraspFamily("rim", T_rim, EVERY_45_DEG, (45.0, 60.0, 75.0, -45.0), "x", p.grasp_clearance_m, STEEP_BACK_OFF_M),
    )


class Plate(ShapeFamily):
    name = "plate"
    kind = "object"
    description = "a ceramic dinner plate: a flat base disc and a slanted rim"
    Params = PlateParams

    def _build(self, p: PlateParams) -> Shape:
        start, end, angle = _rim_midline(p)
        base = cylinder(p.base_radius_m, p.base_thickness_m, p.sectors, name="base")
        rim = revolved_shell(
            np.stack([start, end]), p.rim_thickness_m, p.sectors, name="rim", overlap_rad=SECTOR_OVERLAP_RAD
        )

        # grasp: pinch the rim at +x, fingers closing along the plate normal, approach toward the centre
        r_g = p.radius_m - p.grasp_depth_m
        z_g = start[1] + (r_g - start[0]) * np.tan(angle)
        R = np.column_stack([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])  # TCP x, y, z in object frame
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = (r_g, 0.0, z_g)
        width = p.rim_thickness_m / np.cos(angle) + p.grasp_clearance_m
        parts = (base, *rim)
        return Shape(
            name=self.name,
            kind="object",
            parts=parts,
            params=asdict(p),
            frame="z is the plate normal (face up), origin at the centre of the underside of the base; "
            "the plate spans z in [0, rim_height_m]",
            density_kg_m3=CERAMIC_DENSITY_KG_M3,
            grasps=grasp_set(parts, Grasp(T_object_tcp=T, width_m=float(width), name="rim"), _families(p, T)),
            description=self.description,
        )


register(Plate())
