"""``bowl``: a ceramic bowl on a small foot ring.

Frame: z is the bowl's axis with the opening toward +z, the origin is the centre of the foot
ring's underside (the bowl's lowest point upright), so the bowl spans z in [0, ``height_m``].
The bowl is a flat bottom disc standing on the foot ring and a curved shell of revolution whose
mid-surface follows a quarter ellipse from the bottom (horizontal tangent) to the rim (vertical
tangent). One shell sector's outer vertex lies on +x, where the grasp pinches the rim.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from placebot.geometry.primitives import annular_sectors, cylinder, revolved_shell
from placebot.shapes.base import Grasp, Shape, ShapeFamily, check_int, check_min_thickness, check_positive
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.grasp_set import EVERY_45_DEG, FINGER_PATCH_Z_M, GraspFamily, grasp_set
from placebot.shapes.registry import register

CERAMIC_DENSITY_KG_M3 = 2400.0
SECTOR_OVERLAP_RAD = 1e-3  # neighbouring sectors overlap so that their union is one solid
FOOT_OVERLAP_M = 0.001  # the bottom disc sinks this far into the foot ring [m]


@dataclass(frozen=True)
class BowlParams:
    """Bowl dimensions [m] and tessellation."""

    rim_radius_m: float = 0.08  # outer radius at the rim
    height_m: float = 0.06  # from the foot's underside to the rim
    shell_thickness_m: float = 0.004  # wall thickness of the shell and the bottom disc
    foot_radius_m: float = 0.035  # outer radius of the foot ring
    foot_width_m: float = 0.005  # radial width of the foot ring
    foot_height_m: float = 0.006
    bottom_radius_m: float = 0.038  # radius of the flat bottom disc inside the shell
    grasp_depth_m: float = 0.01  # how far below the rim the fingertips pinch the wall
    grasp_clearance_m: float = 0.01  # gripper opening beyond the wall's horizontal thickness
    profile_segments: int = 3  # straight segments approximating the shell's curved profile
    sectors: int = 16  # angular sectors of the shell and the bottom disc
    foot_sectors: int = 10  # angular sectors of the foot ring

    def __post_init__(self) -> None:
        check_positive(
            self,
            "rim_radius_m",
            "height_m",
            "shell_thickness_m",
            "foot_radius_m",
            "foot_width_m",
            "foot_height_m",
            "bottom_radius_m",
            "grasp_depth_m",
            "grasp_clearance_m",
        )
        check_int(self, "profile_segments", 2)
        check_int(self, "sectors", 8)
        check_int(self, "foot_sectors", 6)
        check_min_thickness(self, "shell_thickness_m", "foot_width_m", "foot_height_m")
        if self.foot_width_m >= self.foot_radius_m:
            raise ShapeParamsError(
                f"BowlParams.foot_width_m = {self.foot_width_m} m must be smaller than "
                f"foot_radius_m = {self.foot_radius_m} m"
            )
        if not self.foot_radius_m <= self.bottom_radius_m <= self.rim_radius_m - 0.02:
            raise ShapeParamsError(
                f"BowlParams.bottom_radius_m = {self.bottom_radius_m} m must lie in "
                f"[foot_radius_m, rim_radius_m - 0.02] = [{self.foot_radius_m}, {self.rim_radius_m - 0.02}] m"
            )
        if self.height_m < self.foot_height_m + 4 * self.shell_thickness_m + 0.01:
            raise ShapeParamsError(
                f"BowlParams.height_m = {self.height_m} m is too low for foot_height_m = {self.foot_height_m} m "
                f"and shell_thickness_m = {self.shell_thickness_m} m"
            )
        if self.grasp_depth_m >= (self.height_m - self.foot_height_m) / 2:
            raise ShapeParamsError(
                f"BowlParams.grasp_depth_m = {self.grasp_depth_m} m must be less than half the bowl's depth "
                f"{(self.height_m - self.foot_height_m) / 2} m"
            )


def _profile(p: BowlParams) -> np.ndarray:
    """The shell's mid-surface profile (K,2) of (r, z) [m]: a polygon on a quarter ellipse.

    It starts inside the bottom disc, on its mid-plane, and ends so that the thickened rim's
    outermost point is at ``rim_radius_m`` and its top at ``height_m``.
    """
    h = p.shell_thickness_m / 2
    r_a = p.bottom_radius_m - 0.003
    z_a = p.foot_height_m - FOOT_OVERLAP_M + h
    theta = np.linspace(0.0, np.pi / 2, p.profile_segments + 1)
    r_end, z_end = p.rim_radius_m - h, p.height_m - h
    for _ in range(20):  # fixed point: the end's offset depends on the last segment's slope
        prof = np.stack([r_a + (r_end - r_a) * np.sin(theta), z_a + (z_end - z_a) * (1 - np.cos(theta))], axis=1)
        d = prof[-1] - prof[-2]
        angle = np.arctan2(d[1], d[0])
        r_end, z_end = p.rim_radius_m - h * np.sin(angle), p.height_m - h * np.cos(angle)
    return prof


FOOT_TIP_DEPTH_M = 0.004
"""A foot grasp reaches this far [m] up the foot ring (its fingertips stop short of the bottom)."""


def _families(p: BowlParams, T_rim: np.ndarray) -> tuple[GraspFamily, ...]:
    """The rim turned all round and tilted over it; the foot ring pinched from below (the
    approach along the bowl's axis, fingers closing across the ring): the grasp for a bowl
    upside down, its foot up."""
    T_foot = np.eye(4)
    T_foot[:3, :3] = np.column_stack([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # TCP x, y, z
    T_foot[:3, 3] = (p.foot_radius_m - p.foot_width_m / 2, 0.0, FOOT_TIP_DEPTH_M - FINGER_PATCH_Z_M[1])
    return (
        GraspFamily("rim", T_rim, EVERY_45_DEG, (0.0, 30.0, 60.0, -30.0), "x", p.grasp_clearance_m),
        GraspFamily("foot", T_foot, EVERY_45_DEG, (0.0, 30.0, -30.0), "x", p.grasp_clearance_m),
    )


class Bowl(ShapeFamily):
    name = "bowl"
    kind = "object"
    description = "a ceramic bowl: a curved shell of revolution on a small foot ring"
    Params = BowlParams

    def _build(self, p: BowlParams) -> Shape:
        foot = annular_sectors(
            p.foot_radius_m - p.foot_width_m,
            p.foot_radius_m,
            0.0,
            p.foot_height_m,
            p.foot_sectors,
            name="foot",
            overlap_rad=SECTOR_OVERLAP_RAD,
        )
        bottom_T = np.eye(4)
        bottom_T[2, 3] = p.foot_height_m - FOOT_OVERLAP_M
        bottom = cylinder(p.bottom_radius_m, p.shell_thickness_m, p.sectors, T=bottom_T, name="bottom")
        prof = _profile(p)
        shell = revolved_shell(prof, p.shell_thickness_m, p.sectors, name="shell", overlap_rad=SECTOR_OVERLAP_RAD)

        # grasp: pinch the rim's wall on +x from above, fingers closing radially (along x)
        (r0, z0), (r1, z1) = prof[-2], prof[-1]
        z_g = p.height_m - p.grasp_depth_m
        r_g = r0 + (r1 - r0) * (z_g - z0) / (z1 - z0)
        angle = np.arctan2(z1 - z0, r1 - r0)
        T = np.eye(4)
        T[:3, :3] = np.column_stack([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # TCP x, y, z
        T[:3, 3] = (r_g, 0.0, z_g)
        width = p.shell_thickness_m / np.sin(angle) + p.grasp_clearance_m
        parts = (*foot, bottom, *shell)
        return Shape(
            name=self.name,
            kind="object",
            parts=parts,
            params=asdict(p),
            frame="z is the bowl's axis, opening toward +z, origin at the centre of the foot ring's underside",
            density_kg_m3=CERAMIC_DENSITY_KG_M3,
            grasps=grasp_set(parts, Grasp(T_object_tcp=T, width_m=float(width), name="rim"), _families(p, T)),
            description=self.description,
        )


register(Bowl())
