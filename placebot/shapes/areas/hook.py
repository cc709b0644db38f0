"""``hook``: a wall hook, a round rod sticking out of a wall plate, tilted up.

Frame: origin at the centre of the wall plate's BACK face (on the wall), x pointing out of the
wall, z up, y along the wall (horizontal). The plate spans x in [0, ``plate_thickness_m``],
y in +-``plate_width_m``/2, z in +-``plate_height_m``/2 (so z < 0 below the origin; this area
does not stand on z = 0). The rod leaves the plate's front face at
``(plate_thickness_m, 0, rod_base_z_m)`` and rises along ``(cos t, 0, sin t)``, t =
``rod_tilt_deg``, for ``rod_length_m`` (to its tip, the knob included), so hung objects slide
towards the wall, not off the tip; a knob of ``knob_radius_m`` occupies the last
``knob_length_m``.

Regions: ``rod`` (capsule along the rod axis from the front face to the tip, radius the rod
radius + 8 mm): the centre of a disc whose hole is on the rod and the inner top of a hanging
crook lie in it; ``below_rod`` (box under the rod, from the plate's front face to the tip in x,
+-3 cm in y, from 15 cm below the rod's base height up to the rod's underside there): the centre
of mass of an object hanging from the rod (a candy cane by its crook) lies in it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from placebot.geometry.primitives import box_between, rod
from placebot.shapes.base import Shape, ShapeFamily, check_positive
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.regions import BoxRegion, CapsuleRegion
from placebot.shapes.registry import register

MIN_WIRE_RADIUS_M = 0.0015
MAX_KNOB_RADIUS_M = 0.005
#: The rod region's radius exceeds the rod radius by this [m].
ROD_REGION_MARGIN_M = 0.008
ROD_SEGMENTS = 16
#: The ``below_rod`` region: half width in y [m] and depth below the rod's base height [m].
BELOW_ROD_HALF_WIDTH_M = 0.03
BELOW_ROD_DEPTH_M = 0.15


@dataclass(frozen=True)
class HookParams:
    """Wall-hook dimensions [m] and tilt [deg]."""

    plate_thickness_m: float = 0.01  # along x
    plate_width_m: float = 0.06  # along y
    plate_height_m: float = 0.10  # along z, centred on z=0
    rod_radius_m: float = 0.003
    rod_length_m: float = 0.09  # from the plate's front face to the tip, along the rod
    rod_tilt_deg: float = 10.0  # upwards from horizontal
    rod_base_z_m: float = 0.0  # height of the rod axis where it leaves the plate
    knob_radius_m: float = 0.005
    knob_length_m: float = 0.006

    def __post_init__(self) -> None:
        check_positive(
            self,
            "plate_thickness_m",
            "plate_width_m",
            "plate_height_m",
            "rod_radius_m",
            "rod_length_m",
            "knob_radius_m",
            "knob_length_m",
        )
        if self.rod_radius_m < MIN_WIRE_RADIUS_M:
            raise ShapeParamsError(
                f"HookParams.rod_radius_m must be >= {MIN_WIRE_RADIUS_M} m, got {self.rod_radius_m!r}"
            )
        t = self.rod_tilt_deg
        if not (isinstance(t, (int, float)) and math.isfinite(t) and 0.0 <= t <= 45.0):
            raise ShapeParamsError(f"HookParams.rod_tilt_deg must be in [0, 45] deg, got {t!r}")
        z = self.rod_base_z_m
        if not (isinstance(z, (int, float)) and math.isfinite(z)):
            raise ShapeParamsError(f"HookParams.rod_base_z_m must be a finite number of metres, got {z!r}")
        if abs(z) + self.rod_radius_m > self.plate_height_m / 2.0:
            raise ShapeParamsError(
                f"HookParams.rod_base_z_m ({z}) puts the rod off the plate of plate_height_m = {self.plate_height_m}"
            )
        if self.rod_radius_m >= min(self.plate_width_m, self.plate_height_m) / 2.0:
            raise ShapeParamsError(f"HookParams.rod_radius_m ({self.rod_radius_m}) is wider than the plate")
        if not self.rod_radius_m <= self.knob_radius_m <= MAX_KNOB_RADIUS_M:
            raise ShapeParamsError(
                f"HookParams.knob_radius_m ({self.knob_radius_m}) must be between rod_radius_m ({self.rod_radius_m}) "
                f"and {MAX_KNOB_RADIUS_M} m"
            )
        if self.knob_length_m >= self.rod_length_m / 2.0:
            raise ShapeParamsError(
                f"HookParams.knob_length_m ({self.knob_length_m}) must be under half of "
                f"rod_length_m ({self.rod_length_m})"
            )
        if self.plate_thickness_m < 0.004:
            raise ShapeParamsError(f"HookParams.plate_thickness_m must be >= 0.004 m, got {self.plate_thickness_m!r}")


def rod_axis(p: HookParams) -> np.ndarray:
    """Unit direction (3,) of the rod, from the wall to the tip."""
    t = math.radians(p.rod_tilt_deg)
    return np.array([math.cos(t), 0.0, math.sin(t)])


def rod_start(p: HookParams) -> np.ndarray:
    """Point (3,) [m] where the rod axis leaves the plate's front face."""
    return np.array([p.plate_thickness_m, 0.0, p.rod_base_z_m])


def rod_tip(p: HookParams) -> np.ndarray:
    """Point (3,) [m] at the end of the rod (the knob's outer face)."""
    return rod_start(p) + p.rod_length_m * rod_axis(p)


class Hook(ShapeFamily):
    name = "hook"
    kind = "area"
    description = "a wall hook: a round rod tilted up out of a wall plate, with an end knob"
    Params = HookParams

    def _build(self, p: HookParams) -> Shape:
        u, s, tip = rod_axis(p), rod_start(p), rod_tip(p)
        hw, hh = p.plate_width_m / 2.0, p.plate_height_m / 2.0
        plate = box_between((0.0, -hw, -hh), (p.plate_thickness_m, hw, hh), "plate")
        embed = min(0.004, p.plate_thickness_m / 2.0)  # the rod starts inside the plate
        knob0 = tip - p.knob_length_m * u
        shaft = rod(s - embed * u, knob0 + 0.5 * p.knob_length_m * u, p.rod_radius_m, ROD_SEGMENTS, "rod")
        knob = rod(knob0, tip, p.knob_radius_m, ROD_SEGMENTS, "knob")
        params = asdict(p) | {
            "rod_start_m": s.tolist(),
            "rod_tip_m": tip.tolist(),
            "rod_axis": u.tolist(),
            "rod_region_radius_m": p.rod_radius_m + ROD_REGION_MARGIN_M,
        }
        return Shape(
            name=self.name,
            kind="area",
            parts=(plate, shaft, knob),
            params=params,
            frame="origin at the centre of the wall plate's back face (the wall), x out of the wall, z up, "
            "y along the wall; the rod leaves the front face at rod_start_m and rises towards +x by rod_tilt_deg",
            regions={
                "rod": CapsuleRegion(tuple(s.tolist()), tuple(tip.tolist()), p.rod_radius_m + ROD_REGION_MARGIN_M),
                "below_rod": BoxRegion(
                    (p.plate_thickness_m, -BELOW_ROD_HALF_WIDTH_M, p.rod_base_z_m - BELOW_ROD_DEPTH_M),
                    (float(tip[0]), BELOW_ROD_HALF_WIDTH_M, p.rod_base_z_m - p.rod_radius_m),
                ),
            },
            description=self.description,
        )


register(Hook())
