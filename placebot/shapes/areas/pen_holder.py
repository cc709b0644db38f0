"""``pen-holder``: a cylindrical cup that long thin objects stand in, leaning on its rim.

Frame: z up, origin at the centre of the cup's footprint on the surface it stands on (z = 0 is
the bottom of the base), x and y in the plane of the table (the cup is symmetric about z; the
polygonal wall has a vertex at angle 0, i.e. on +x). The wall is ``sectors`` flat convex
sectors (a regular polygon inscribed in the nominal circles); the inner bottom is at
``base_thickness_m`` and the rim top at ``height_m``.

Regions: ``cup`` (cylinder of the wall's inner apothem, from the inner bottom to the rim top)
and ``mouth`` (the same cylinder from the rim top to 2 cm above it).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from placebot.geometry.primitives import annular_sectors, cylinder
from placebot.shapes.base import Shape, ShapeFamily, check_int, check_positive
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.regions import CylinderRegion
from placebot.shapes.registry import register

#: Angular overlap [rad] of neighbouring wall sectors, so they do not merely share faces.
SECTOR_OVERLAP_RAD = 1e-3
MIN_INNER_RADIUS_M = 0.005


@dataclass(frozen=True)
class PenHolderParams:
    """Pen-holder dimensions [m]."""

    outer_radius_m: float = 0.04
    height_m: float = 0.11  # rim top above z=0
    wall_thickness_m: float = 0.003
    base_thickness_m: float = 0.005
    sectors: int = 16  # polygon sides of the wall and base

    def __post_init__(self) -> None:
        check_positive(self, "outer_radius_m", "height_m", "wall_thickness_m", "base_thickness_m")
        check_int(self, "sectors", 8, maximum=64)
        if self.outer_radius_m - self.wall_thickness_m < MIN_INNER_RADIUS_M:
            raise ShapeParamsError(
                f"PenHolderParams.wall_thickness_m ({self.wall_thickness_m}) leaves an inner radius below "
                f"{MIN_INNER_RADIUS_M} m for outer_radius_m = {self.outer_radius_m}"
            )
        if self.base_thickness_m >= self.height_m - 0.005:
            raise ShapeParamsError(
                f"PenHolderParams.base_thickness_m ({self.base_thickness_m}) must be at least 5 mm below "
                f"height_m ({self.height_m})"
            )


def inner_radius_m(p: PenHolderParams) -> float:
    """Nominal inner radius [m] of the wall (the inner polygon's circumradius)."""
    return p.outer_radius_m - p.wall_thickness_m


def inner_apothem_m(p: PenHolderParams) -> float:
    """Smallest inner radius [m] of the polygonal wall (mid-sector): the true clearance."""
    return inner_radius_m(p) * math.cos(math.pi / p.sectors)


class PenHolder(ShapeFamily):
    name = "pen-holder"
    kind = "area"
    description = "a cylindrical pen-holder cup"
    Params = PenHolderParams

    def _build(self, p: PenHolderParams) -> Shape:
        base = cylinder(p.outer_radius_m, p.base_thickness_m, p.sectors, name="base")
        # the wall starts 1 mm inside the base so that the two overlap
        z0 = max(p.base_thickness_m - 0.001, p.base_thickness_m / 2.0)
        wall = annular_sectors(
            inner_radius_m(p), p.outer_radius_m, z0, p.height_m, p.sectors, "wall", overlap_rad=SECTOR_OVERLAP_RAD
        )
        params = asdict(p) | {
            "inner_radius_m": inner_radius_m(p),
            "inner_apothem_m": inner_apothem_m(p),
            "inner_bottom_z_m": p.base_thickness_m,
            "rim_z_m": p.height_m,
        }
        return Shape(
            name=self.name,
            kind="area",
            parts=(base, *wall),
            params=params,
            frame="origin at the centre of the cup's footprint on the supporting surface (z=0 is the bottom), z up "
            "along the cup's axis, x towards a vertex of the polygonal wall",
            regions={
                "cup": CylinderRegion((0.0, 0.0), inner_apothem_m(p), p.base_thickness_m, p.height_m),
                # just above the rim, over the opening: where a disc lying across the mouth has its centre
                "mouth": CylinderRegion((0.0, 0.0), inner_apothem_m(p), p.height_m, p.height_m + 0.02),
            },
            description=self.description,
        )


register(PenHolder())
