"""``martini``: a martini glass (foot, stem and conical bowl).

Frame: z is the glass's axis with the bowl's opening toward +z, the origin is the centre of the
underside of the foot (the glass's lowest point upright), so the glass spans z in
[0, ``height_m``]. The foot is a flat disc, the stem a cylinder standing on it, and the bowl
a thin conical shell of revolution whose apex sits on the stem's top.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from placebot.geometry.primitives import cylinder, revolved_shell
from placebot.shapes.base import Grasp, Shape, ShapeFamily, check_int, check_min_thickness, check_positive
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.grasp_set import EVERY_45_DEG, FINGER_PATCH_Z_M, GraspFamily, grasp_set
from placebot.shapes.registry import register

GLASS_DENSITY_KG_M3 = 2500.0
SECTOR_OVERLAP_RAD = 1e-3  # neighbouring bowl sectors overlap so that their union is one solid


@dataclass(frozen=True)
class MartiniParams:
    """Martini-glass dimensions [m] and tessellation."""

    foot_radius_m: float = 0.035
    foot_thickness_m: float = 0.004
    stem_radius_m: float = 0.004
    stem_length_m: float = 0.084  # from the foot's top to the bowl's apex
    rim_radius_m: float = 0.055  # outer radius of the bowl's rim
    bowl_height_m: float = 0.072  # from the bowl's apex (stem top) to the rim
    bowl_thickness_m: float = 0.0025  # glass thickness of the bowl, normal to its surface
    grasp_clearance_m: float = 0.01  # gripper opening beyond the stem's diameter
    sectors: int = 16  # angular sectors of the bowl (the foot and stem use twice as many sides)

    def __post_init__(self) -> None:
        check_positive(
            self,
            "foot_radius_m",
            "foot_thickness_m",
            "stem_radius_m",
            "stem_length_m",
            "rim_radius_m",
            "bowl_height_m",
            "bowl_thickness_m",
            "grasp_clearance_m",
        )
        check_int(self, "sectors", 8)
        check_min_thickness(self, "foot_thickness_m", "bowl_thickness_m", "stem_radius_m")
        if self.stem_radius_m >= self.foot_radius_m:
            raise ShapeParamsError(
                f"MartiniParams.stem_radius_m = {self.stem_radius_m} m must be smaller than "
                f"foot_radius_m = {self.foot_radius_m} m"
            )
        if self.rim_radius_m <= 2 * self.stem_radius_m:
            raise ShapeParamsError(
                f"MartiniParams.rim_radius_m = {self.rim_radius_m} m must exceed twice stem_radius_m = "
                f"{2 * self.stem_radius_m} m"
            )
        if self.bowl_height_m <= 4 * self.bowl_thickness_m:
            raise ShapeParamsError(
                f"MartiniParams.bowl_height_m = {self.bowl_height_m} m must exceed four times bowl_thickness_m"
            )
        if 2 * self.stem_radius_m + self.grasp_clearance_m > 0.05:
            raise ShapeParamsError(
                f"MartiniParams.stem_radius_m = {self.stem_radius_m} m and grasp_clearance_m = "
                f"{self.grasp_clearance_m} m need a gripper opening above 0.05 m"
            )

    @property
    def height_m(self) -> float:
        """Total height of the glass [m]."""
        return self.foot_thickness_m + self.stem_length_m + self.bowl_height_m


FOOT_TIP_RADIUS_M = 0.01
"""A foot grasp reaches in until the fingertips are this far [m] from the glass's axis (clear of
the stem)."""


def _families(p: MartiniParams, T_stem: np.ndarray) -> tuple[GraspFamily, ...]:
    """The stem turned all round and leaning along it; the foot's edge pinched from outside
    (fingers closing along the axis, the approach toward the axis), turned and tilted over it:
    the grasp for a glass hanging upside down, its foot up."""
    T_foot = np.eye(4)
    T_foot[:3, :3] = np.column_stack([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])  # TCP x, y, z
    T_foot[:3, 3] = (FOOT_TIP_RADIUS_M + FINGER_PATCH_Z_M[1], 0.0, p.foot_thickness_m / 2)
    return (
        GraspFamily("stem", T_stem, EVERY_45_DEG, (0.0, 30.0, -30.0), "y", p.grasp_clearance_m),
        GraspFamily("foot", T_foot, EVERY_45_DEG, (0.0, 30.0, 60.0, -30.0, -60.0), "x", p.grasp_clearance_m),
    )


class Martini(ShapeFamily):
    name = "martini"
    kind = "object"
    description = "a martini glass: a foot disc, a thin stem and a wide conical bowl"
    Params = MartiniParams

    def _build(self, p: MartiniParams) -> Shape:
        z_stem_top = p.foot_thickness_m + p.stem_length_m
        foot = cylinder(p.foot_radius_m, p.foot_thickness_m, 2 * p.sectors, name="foot")

        # bowl: a cone whose mid-surface starts at half the stem's radius at the stem's top (the
        # stem's top face closes the cone's small bottom hole); its end is placed so that the
        # thickened rim's outermost point is at rim_radius_m and its top at height_m
        h = p.bowl_thickness_m / 2
        start = np.array([p.stem_radius_m / 2, z_stem_top])
        angle = np.arctan2(p.bowl_height_m, p.rim_radius_m)
        for _ in range(20):  # fixed point: the end's offset depends on the slope
            end = np.array([p.rim_radius_m - h * np.sin(angle), p.height_m - h * np.cos(angle)])
            angle = float(np.arctan2(end[1] - start[1], end[0] - start[0]))
        bowl = revolved_shell(
            np.stack([start, end]), p.bowl_thickness_m, p.sectors, name="bowl", overlap_rad=SECTOR_OVERLAP_RAD
        )

        # the stem starts inside the foot and ends just below the inner edge of the cone's bottom
        # hole, which its top face closes; it overlaps the cone's bottom end
        z_hole_inner = z_stem_top + h * np.cos(angle)
        stem_T = np.eye(4)
        stem_T[2, 3] = p.foot_thickness_m / 2
        stem_len = z_hole_inner - 2e-5 - p.foot_thickness_m / 2
        stem = cylinder(p.stem_radius_m, stem_len, 2 * p.sectors, T=stem_T, name="stem")

        # grasp: the middle of the stem, fingers closing along y, approach along -x
        T = np.eye(4)
        T[:3, :3] = np.column_stack([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # TCP x, y, z
        T[:3, 3] = (0.0, 0.0, p.foot_thickness_m + p.stem_length_m / 2)
        parts = (foot, stem, *bowl)
        return Shape(
            name=self.name,
            kind="object",
            parts=parts,
            params=asdict(p),
            frame="z is the glass's axis, opening toward +z, origin at the centre of the underside of the foot",
            density_kg_m3=GLASS_DENSITY_KG_M3,
            grasps=grasp_set(
                parts,
                Grasp(T_object_tcp=T, width_m=2 * p.stem_radius_m + p.grasp_clearance_m, name="stem"),
                _families(p, T),
            ),
            description=self.description,
        )


register(Martini())
