"""``candy-cane``: a sugar candy cane, a round bar with a hooked top (the crook).

Frame: z is the straight shaft's axis, the origin is the centre of the shaft's bottom end (the
cane's lowest point upright), so the shaft runs from z = 0 to ``shaft_length_m``. At the top
the crook, a semicircle of centreline radius ``crook_radius_m`` centred at
(``crook_radius_m``, 0, ``shaft_length_m``), curls over toward +x and ends in a short straight
tail pointing down (-z) at x = 2 ``crook_radius_m``; the whole cane lies in the x-z plane.
The crook's clear opening (``crook_opening_m``) is the diameter of the largest rod along y that
fits through it, so the cane hangs over horizontal rods thinner than that.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from placebot.geometry.primitives import polyline_rods
from placebot.shapes.base import Grasp, Shape, ShapeFamily, check_int, check_positive
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.grasp_set import GraspFamily, grasp_set
from placebot.shapes.registry import register

MIN_OPENING_M = 0.024  # the crook must clear a 2.4 cm rod (a 6 mm hook rod with margin) [m]
SUGAR_DENSITY_KG_M3 = 1500.0


@dataclass(frozen=True)
class CandyCaneParams:
    """Candy-cane dimensions [m] and tessellation."""

    radius_m: float = 0.006  # radius of the round bar
    shaft_length_m: float = 0.12  # straight shaft, from the bottom end to the crook's start
    crook_radius_m: float = 0.02  # centreline radius of the semicircular crook
    tail_length_m: float = 0.02  # straight tail after the crook, pointing down
    grasp_height_m: float = 0.06  # height of the grasp on the shaft
    grasp_clearance_m: float = 0.01  # gripper opening beyond the bar's diameter
    arc_segments: int = 8  # straight rods approximating the semicircle
    rod_sides: int = 12  # sides of each rod's polygonal cross-section

    def __post_init__(self) -> None:
        check_positive(
            self, "radius_m", "shaft_length_m", "crook_radius_m", "tail_length_m", "grasp_height_m", "grasp_clearance_m"
        )
        check_int(self, "arc_segments", 4)
        check_int(self, "rod_sides", 6)
        if self.crook_opening_m < MIN_OPENING_M:
            raise ShapeParamsError(
                f"CandyCaneParams.crook_radius_m = {self.crook_radius_m} m with radius_m = {self.radius_m} m leaves "
                f"a crook opening of {self.crook_opening_m:.4f} m; it must be at least {MIN_OPENING_M} m"
            )
        if self.tail_length_m >= self.shaft_length_m:
            raise ShapeParamsError(
                f"CandyCaneParams.tail_length_m = {self.tail_length_m} m must be shorter than "
                f"shaft_length_m = {self.shaft_length_m} m"
            )
        if not self.radius_m <= self.grasp_height_m <= self.shaft_length_m - self.tail_length_m - self.radius_m:
            raise ShapeParamsError(
                f"CandyCaneParams.grasp_height_m = {self.grasp_height_m} m must lie on the shaft below the tail, in "
                f"[{self.radius_m}, {self.shaft_length_m - self.tail_length_m - self.radius_m}] m"
            )
        if 2 * self.radius_m + self.grasp_clearance_m > 0.05:
            raise ShapeParamsError(
                f"CandyCaneParams.radius_m = {self.radius_m} m and grasp_clearance_m = {self.grasp_clearance_m} m "
                "need a gripper opening above 0.05 m"
            )

    @property
    def crook_opening_m(self) -> float:
        """Clear diameter [m] inside the crook: the polygonal arc's inner radius, times two."""
        chord_inset = np.cos(np.pi / (2 * self.arc_segments))  # chords run inside the true arc
        return 2.0 * (self.crook_radius_m * chord_inset - self.radius_m)

    @property
    def crook_centre_m(self) -> tuple[float, float, float]:
        """Centre (x, y, z) [m] of the crook's semicircle in the model frame."""
        return (self.crook_radius_m, 0.0, self.shaft_length_m)


def _centreline(p: CandyCaneParams) -> np.ndarray:
    """The cane's centreline polyline (K,3) [m]: shaft, semicircle over the top, tail."""
    a = np.linspace(np.pi, 0.0, p.arc_segments + 1)
    cx, _, cz = p.crook_centre_m
    arc = np.stack([cx + p.crook_radius_m * np.cos(a), np.zeros_like(a), cz + p.crook_radius_m * np.sin(a)], axis=1)
    tail_end = arc[-1] - np.array([0.0, 0.0, p.tail_length_m])
    return np.concatenate([[[0.0, 0.0, 0.0]], arc, [tail_end]])


def _crook_grasp(p: CandyCaneParams) -> np.ndarray:
    """The top of the crook pinched from above (the approach along -z, the fingers closing
    across the bar, along y): the grasp of a cane standing in a pen holder, the crook up."""
    T = np.eye(4)
    T[:3, :3] = np.column_stack([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])  # TCP x, y, z
    T[:3, 3] = (p.crook_radius_m, 0.0, p.shaft_length_m + p.crook_radius_m)
    return T


class CandyCane(ShapeFamily):
    name = "candy-cane"
    kind = "object"
    description = "a candy cane: a straight round bar with a semicircular crook and a short tail"
    Params = CandyCaneParams

    def _build(self, p: CandyCaneParams) -> Shape:
        parts = tuple(polyline_rods(_centreline(p), p.radius_m, segments=p.rod_sides, name="cane"))

        # grasp: the shaft at grasp_height_m, fingers closing along y, approach along -x
        T = np.eye(4)
        T[:3, :3] = np.column_stack([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # TCP x, y, z
        T[:3, 3] = (0.0, 0.0, p.grasp_height_m)
        own = Grasp(T_object_tcp=T, width_m=2 * p.radius_m + p.grasp_clearance_m, name="shaft")
        families = (
            GraspFamily(
                "shaft",
                T,
                (0.0, 90.0, 180.0, 270.0),
                (0.0, 30.0, -30.0),
                "y",
                p.grasp_clearance_m,
                slides_m=(0.0, -0.03, 0.03, 0.05),
            ),
            GraspFamily("crook", _crook_grasp(p), (0.0, 180.0), (0.0, 30.0, -30.0), "x", p.grasp_clearance_m),
        )
        return Shape(
            name=self.name,
            kind="object",
            parts=parts,
            params=asdict(p),
            frame="z along the straight shaft, origin at the centre of its bottom end; the crook curls "
            "toward +x in the x-z plane",
            density_kg_m3=SUGAR_DENSITY_KG_M3,
            grasps=grasp_set(parts, own, families),
            description=self.description,
        )


register(CandyCane())
