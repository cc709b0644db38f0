"""``flat``: a table top.

Frame: origin at the centre of the top surface, z up; the slab lies below z = 0.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from placebot.geometry.primitives import box_between
from placebot.shapes.base import Shape, ShapeFamily, check_positive
from placebot.shapes.regions import BoxRegion
from placebot.shapes.registry import register


@dataclass(frozen=True)
class FlatParams:
    """Table-top dimensions [m]."""

    length_m: float = 0.60  # along x
    width_m: float = 0.60  # along y
    thickness_m: float = 0.03

    def __post_init__(self) -> None:
        check_positive(self, "length_m", "width_m", "thickness_m")


class Flat(ShapeFamily):
    name = "flat"
    kind = "area"
    description = "a flat table top"
    Params = FlatParams

    def _build(self, p: FlatParams) -> Shape:
        lx, ly = p.length_m / 2, p.width_m / 2
        top = box_between((-lx, -ly, -p.thickness_m), (lx, ly, 0.0), "top")
        return Shape(
            name=self.name,
            kind="area",
            parts=(top,),
            params=asdict(p),
            frame="origin at the centre of the top surface, z up, x along the length; the slab is below z=0",
            regions={"surface": BoxRegion((-lx, -ly, -0.005), (lx, ly, 0.5))},
            description=self.description,
        )


register(Flat())
