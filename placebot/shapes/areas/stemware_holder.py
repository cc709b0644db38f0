"""``stemware-holder``: a free-standing frame with two parallel rails that glasses hang from
upside down, the stem between the rails and the foot resting on both.

Frame: z up, origin at the centre of the base plate's bottom face (z = 0 on the supporting
surface), x along the rails (the holder's length), y across. The rails run the full length
x in +-``length_m``/2 at y in +-[``rail_gap_m``/2, ``rail_gap_m``/2 + ``rail_width_m``], z in
[``rail_top_z_m`` - ``rail_thickness_m``, ``rail_top_z_m``]. At each x end two square posts at
y = +-``post_y_m`` (outside the sweep of a hanging glass's bowl) carry the rails through short
arms at rail level; the slot between the rails is open at both ends and nothing but the posts
stands between the base plate and the rails.

Regions: ``gap`` (the slot between the rails along their whole length, from the rail bottom to
1 cm above the rail top: where a hanging glass's stem is) and ``hanging`` (below the rails,
between the posts, down to the base plate top: where the hanging glass's bowl is).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from placebot.geometry.primitives import box_between
from placebot.shapes.base import Shape, ShapeFamily, check_positive
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.regions import BoxRegion
from placebot.shapes.registry import register

#: Overlap [m] of touching boxes (so the union is one solid without shared faces).
OVERLAP_M = 0.001
#: Height [m] of the ``gap`` region above the rail top.
GAP_REGION_ABOVE_M = 0.01


@dataclass(frozen=True)
class StemwareHolderParams:
    """Stemware-holder dimensions [m]."""

    length_m: float = 0.30  # along x (the rails)
    base_width_m: float = 0.18  # along y
    base_thickness_m: float = 0.01
    rail_top_z_m: float = 0.24  # a ~16 cm glass hangs clear of the base
    rail_thickness_m: float = 0.01  # along z
    rail_width_m: float = 0.012  # along y, each rail
    rail_gap_m: float = 0.014  # clear gap between the rails (an 8 mm stem slides in it)
    post_size_m: float = 0.015  # square posts, side
    post_y_m: float = 0.08  # |y| of the posts' centres

    def __post_init__(self) -> None:
        check_positive(
            self,
            "length_m",
            "base_width_m",
            "base_thickness_m",
            "rail_top_z_m",
            "rail_thickness_m",
            "rail_width_m",
            "rail_gap_m",
            "post_size_m",
            "post_y_m",
        )
        rail_outer = self.rail_gap_m / 2.0 + self.rail_width_m
        if self.post_y_m - self.post_size_m / 2.0 <= rail_outer + OVERLAP_M:
            raise ShapeParamsError(
                f"StemwareHolderParams.post_y_m ({self.post_y_m}) must put the posts outside the rails "
                f"(outer edge at |y| = {rail_outer:.4f} m)"
            )
        if self.post_y_m + self.post_size_m / 2.0 > self.base_width_m / 2.0:
            raise ShapeParamsError(
                f"StemwareHolderParams.base_width_m ({self.base_width_m}) must hold the posts at "
                f"post_y_m = {self.post_y_m}"
            )
        if self.rail_top_z_m - self.rail_thickness_m <= self.base_thickness_m + 0.01:
            raise ShapeParamsError(
                f"StemwareHolderParams.rail_top_z_m ({self.rail_top_z_m}) must put the rails at least 1 cm above "
                f"the base plate (base_thickness_m = {self.base_thickness_m}, "
                f"rail_thickness_m = {self.rail_thickness_m})"
            )
        if 2.0 * self.post_size_m >= self.length_m - 0.02:
            raise ShapeParamsError(
                f"StemwareHolderParams.post_size_m ({self.post_size_m}) is too large for length_m ({self.length_m})"
            )
        if self.rail_thickness_m <= 2.0 * OVERLAP_M:
            raise ShapeParamsError(f"StemwareHolderParams.rail_thickness_m must exceed {2 * OVERLAP_M} m")


def rail_bottom_z(p: StemwareHolderParams) -> float:
    """Height [m] of the rails' bottom faces."""
    return p.rail_top_z_m - p.rail_thickness_m


class StemwareHolder(ShapeFamily):
    name = "stemware-holder"
    kind = "area"
    description = "a free-standing stemware holder: two parallel rails on end posts, glasses hang upside down"
    Params = StemwareHolderParams

    def _build(self, p: StemwareHolderParams) -> Shape:
        L2, B2 = p.length_m / 2.0, p.base_width_m / 2.0
        g2, rw, ps = p.rail_gap_m / 2.0, p.rail_width_m, p.post_size_m
        zb, zt = rail_bottom_z(p), p.rail_top_z_m
        parts = [box_between((-L2, -B2, 0.0), (L2, B2, p.base_thickness_m), "base")]
        for sy, tag in ((-1.0, "-"), (1.0, "+")):
            y_in, y_out = g2, g2 + rw
            lo_y, hi_y = (-y_out, -y_in) if sy < 0 else (y_in, y_out)
            parts.append(box_between((-L2, lo_y, zb), (L2, hi_y, zt), f"rail{tag}"))
            p_in, p_out = p.post_y_m - ps / 2.0, p.post_y_m + ps / 2.0
            for sx, xtag in ((-1.0, "-"), (1.0, "+")):
                # posts and arms are set in by OVERLAP_M from the ends and faces they join,
                # so that no two parts share a face
                x_lo, x_hi = (-L2 + OVERLAP_M, -L2 + ps) if sx < 0 else (L2 - ps, L2 - OVERLAP_M)
                post_y = (-p_out, -p_in) if sy < 0 else (p_in, p_out)
                parts.append(
                    box_between(
                        (x_lo, post_y[0], p.base_thickness_m - OVERLAP_M),
                        (x_hi, post_y[1], zt - 2.0 * OVERLAP_M),
                        f"post{xtag}{tag}",
                    )
                )
                # the arm joins the rail's outer edge to the post at rail level
                arm_y = (-(p_in + OVERLAP_M), -(y_out - OVERLAP_M)) if sy < 0 else (y_out - OVERLAP_M, p_in + OVERLAP_M)
                parts.append(
                    box_between(
                        (x_lo + OVERLAP_M, arm_y[0], zb + OVERLAP_M),
                        (x_hi - OVERLAP_M, arm_y[1], zt - OVERLAP_M),
                        f"arm{xtag}{tag}",
                    )
                )
        p_in = p.post_y_m - ps / 2.0
        params = asdict(p) | {
            "rail_bottom_z_m": zb,
            "rail_inner_y_m": g2,
            "rail_outer_y_m": g2 + rw,
            "hanging_x_m": [-L2 + ps, L2 - ps],
        }
        return Shape(
            name=self.name,
            kind="area",
            parts=tuple(parts),
            params=params,
            frame="origin at the centre of the base plate's bottom face (z=0 on the supporting surface), z up, "
            "x along the two rails, y across; the rail gap is centred on y=0",
            regions={
                "gap": BoxRegion((-L2, -g2, zb), (L2, g2, zt + GAP_REGION_ABOVE_M)),
                "hanging": BoxRegion((-L2 + ps, -p_in, p.base_thickness_m), (L2 - ps, p_in, zb)),
            },
            description=self.description,
        )


register(StemwareHolder())
