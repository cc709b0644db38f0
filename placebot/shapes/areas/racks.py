"""``rack-1``, ``rack-2``, ``rack-3``: three wire dish racks.

Frame (all three): z up, origin at the centre of the rack's footprint on the surface it stands
on (z = 0 is the bottom of its feet), x along the rack's length, y across it.

Every rack has a rectangular base frame of wires (axis height ``frame_z_m``) with cross bars
along y, and on them a grid of parallel wires along x (pitch ``grid_pitch_m`` in y, the wire at
y = 0 included) whose top is at :func:`grid_top_z`. The half x < 0 is the slot section: two
rows of pegs (or dividers) at y = +-``peg_row_y_m`` hold plates standing on edge, their plane
perpendicular to x (the plate normal along x, tilted about y by the peg lean in rack-2), the
plate's lowest point resting on the grid wires, which cross the plate's plane; slot ``i`` lies
between pegs ``i`` and ``i + 1`` (x positions :func:`peg_base_x`, slot mid-planes
:func:`slot_centres_x`). The half x > 0 is open grid where bowls, mugs and glasses sit upside
down.

- ``rack-1``: a classic rack on four corner legs, a raised outer rim frame, vertical pegs with
  a 5 cm clear slot width (4 slots), a 2.5 cm grid pitch.
- ``rack-2``: on two plastic runners, pegs leaning 8 deg (towards -x) with a 4.7 cm clear slot
  width, a 2 cm grid pitch and a single long side fence along y = +W/2.
- ``rack-3``: a compact rack whose slots are formed by inverted-U wire dividers (in y-z planes)
  and whose open half has three upward prongs (alternately at y = +-``prong_row_y_m``, see
  :func:`prong_positions`) over which mugs and glasses are put upside down.

Regions: ``slots`` (box holding the centres of plates standing or leaning in the slots),
``grid`` (box above the open half holding the centres of upside-down bowls, mugs and glasses),
and for rack-3 ``prong_0``, ``prong_1``, ... (a vertical cylinder of radius 1.5 cm about each prong,
from the grid top to 12 cm above the prong's top: the centre of a mug or glass put over it).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from placebot.geometry.convex import ConvexPart
from placebot.geometry.primitives import box_between, polyline_rods, rod
from placebot.shapes.base import Shape, ShapeFamily, check_int, check_positive
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.regions import BoxRegion, CylinderRegion, Region
from placebot.shapes.registry import register

MIN_WIRE_RADIUS_M = 0.0015
#: Vertical offset of crossing wires' axes as a fraction of the sum of their radii (< 1: they overlap).
CROSSING_OFFSET_FRACTION = 0.8
#: Heights [m] above the grid top between which the centre of a plate in a slot lies (plates of radius ~5-18 cm).
SLOT_REGION_Z_ABOVE_GRID_M = (0.05, 0.18)
#: Half width [m] in y of the ``slots`` region about y = 0.
#: Height [m] of the ``grid`` region above the grid top.
GRID_REGION_HEIGHT_M = 0.20
WIRE_SEGMENTS = 12
MAX_PEG_LEAN_DEG = 30.0
#: rack-3's prongs keep this x distance [m] from the slot half (x = 0) and from the frame's +x end.
PRONG_X_MARGIN_M = 0.045
#: Radius [m] of rack-3's ``prong_<k>`` regions about each prong, and their height above the prong's top.
PRONG_REGION_RADIUS_M = 0.015
PRONG_REGION_ABOVE_M = 0.12


@dataclass(frozen=True)
class RackParams:
    """Dimensions shared by the three racks [m]; the defaults are rack-1's."""

    length_m: float = 0.48  # along x
    width_m: float = 0.30  # along y
    frame_z_m: float = 0.030  # axis height of the base frame and cross bars above z=0
    frame_wire_radius_m: float = 0.003  # frame, cross bars, legs
    grid_wire_radius_m: float = 0.002  # grid wires along x
    grid_pitch_m: float = 0.025  # y spacing of the grid wires
    cross_bar_count: int = 3  # interior cross bars along y (besides the frame's two ends)
    slot_count: int = 4  # slots per peg row
    slot_pitch_m: float = 0.055  # peg centre-to-centre spacing along x: clear slot 5 cm
    peg_radius_m: float = 0.0025
    peg_height_m: float = 0.13  # vertical rise of a peg's top above the grid top
    peg_row_y_m: float = 0.075  # |y| of the two peg rows
    peg_lean_deg: float = 0.0  # pegs lean towards -x by this angle from vertical [deg]
    slot_margin_m: float = 0.015  # x gap from the rack's -x end to the first peg's top

    def __post_init__(self) -> None:
        cls = type(self).__name__
        check_positive(
            self,
            "length_m",
            "width_m",
            "frame_z_m",
            "frame_wire_radius_m",
            "grid_wire_radius_m",
            "grid_pitch_m",
            "slot_pitch_m",
            "peg_radius_m",
            "peg_height_m",
            "peg_row_y_m",
            "slot_margin_m",
        )
        check_int(self, "cross_bar_count", 0)
        check_int(self, "slot_count", 1)
        for n in ("frame_wire_radius_m", "grid_wire_radius_m", "peg_radius_m"):
            if getattr(self, n) < MIN_WIRE_RADIUS_M:
                raise ShapeParamsError(f"{cls}.{n} must be >= {MIN_WIRE_RADIUS_M} m (a wire), got {getattr(self, n)!r}")
        lean = self.peg_lean_deg
        if not (isinstance(lean, (int, float)) and math.isfinite(lean) and 0.0 <= lean <= MAX_PEG_LEAN_DEG):
            raise ShapeParamsError(f"{cls}.peg_lean_deg must be in [0, {MAX_PEG_LEAN_DEG}] deg, got {lean!r}")
        if self.frame_z_m <= self.frame_wire_radius_m:
            raise ShapeParamsError(
                f"{cls}.frame_z_m ({self.frame_z_m}) must exceed frame_wire_radius_m ({self.frame_wire_radius_m})"
            )
        if self.grid_pitch_m <= 2.0 * self.grid_wire_radius_m + 0.002:
            raise ShapeParamsError(
                f"{cls}.grid_pitch_m ({self.grid_pitch_m}) must leave a gap between grid wires of radius "
                f"{self.grid_wire_radius_m} m"
            )
        if self.slot_pitch_m <= 2.0 * self.peg_radius_m + 0.005:
            raise ShapeParamsError(
                f"{cls}.slot_pitch_m ({self.slot_pitch_m}) leaves a clear slot narrower than 5 mm "
                f"between pegs of radius {self.peg_radius_m} m"
            )
        if self.peg_row_y_m + self.peg_radius_m >= self.width_m / 2.0 - self.frame_wire_radius_m:
            raise ShapeParamsError(
                f"{cls}.peg_row_y_m ({self.peg_row_y_m}) puts the pegs outside the frame (width_m = {self.width_m})"
            )
        if self.width_m / 2.0 - self.frame_wire_radius_m < self.grid_wire_radius_m + 0.002:
            raise ShapeParamsError(f"{cls}.width_m ({self.width_m}) is too narrow for its wires")
        last = float(peg_base_x(self)[-1])
        if last + self.peg_radius_m > 0.0:
            raise ShapeParamsError(
                f"{cls}.slot_count ({self.slot_count}) x slot_pitch_m ({self.slot_pitch_m}) does not fit in the "
                f"slot half x < 0 of a rack of length_m = {self.length_m} (last peg at x = {last:.3f} m)"
            )


@dataclass(frozen=True)
class Rack1Params(RackParams):
    """rack-1: four corner legs, a raised rim, vertical pegs [m]."""

    rim_z_m: float = 0.07  # axis height of the raised outer rim frame

    def __post_init__(self) -> None:
        super().__post_init__()
        check_positive(self, "rim_z_m")
        if self.rim_z_m <= grid_top_z(self) + self.frame_wire_radius_m:
            raise ShapeParamsError(
                f"Rack1Params.rim_z_m ({self.rim_z_m}) must be above the grid top ({grid_top_z(self):.4f} m)"
            )


@dataclass(frozen=True)
class Rack2Params(RackParams):
    """rack-2: two runners, leaning pegs, a long side fence [m]."""

    length_m: float = 0.50
    width_m: float = 0.32
    frame_z_m: float = 0.016
    grid_pitch_m: float = 0.020
    cross_bar_count: int = 2
    slot_count: int = 4
    slot_pitch_m: float = 0.053  # clear horizontal slot width 4.7 cm
    peg_radius_m: float = 0.003
    peg_height_m: float = 0.14  # tall pegs: a plate leans on them well below its rim
    peg_row_y_m: float = 0.08
    peg_lean_deg: float = 8.0
    runner_width_m: float = 0.025  # along x; the runners run along y under the frame's ends
    fence_z_m: float = 0.12  # axis height of the side fence's top rail
    fence_post_count: int = 4

    def __post_init__(self) -> None:
        super().__post_init__()
        check_positive(self, "runner_width_m", "fence_z_m")
        check_int(self, "fence_post_count", 2)
        if self.runner_width_m <= 2.0 * self.frame_wire_radius_m or self.runner_width_m >= self.length_m / 4.0:
            raise ShapeParamsError(
                f"Rack2Params.runner_width_m ({self.runner_width_m}) must be between twice the frame wire radius "
                f"and a quarter of length_m"
            )
        if self.fence_z_m <= grid_top_z(self) + 0.02:
            raise ShapeParamsError(
                f"Rack2Params.fence_z_m ({self.fence_z_m}) must be at least 2 cm above the grid top "
                f"({grid_top_z(self):.4f} m)"
            )


@dataclass(frozen=True)
class Rack3Params(RackParams):
    """rack-3: compact, inverted-U dividers (legs at y = +-peg_row_y_m), prongs on the open half [m]."""

    length_m: float = 0.44
    width_m: float = 0.28
    frame_z_m: float = 0.020
    grid_pitch_m: float = 0.030
    cross_bar_count: int = 2
    slot_count: int = 4
    slot_pitch_m: float = 0.050  # clear slot width 4.5 cm
    peg_radius_m: float = 0.0025
    peg_height_m: float = 0.12  # height of the U's top bar axis above the grid top
    peg_row_y_m: float = 0.06  # the U's legs
    prong_count: int = 3
    prong_radius_m: float = 0.003
    prong_height_m: float = 0.06  # above the grid top
    prong_row_y_m: float = 0.09  # |y| of the prongs, on grid wires (else rails are added under them)

    def __post_init__(self) -> None:
        super().__post_init__()
        check_positive(self, "prong_radius_m", "prong_height_m", "prong_row_y_m")
        check_int(self, "prong_count", 1)
        if self.prong_radius_m < MIN_WIRE_RADIUS_M:
            raise ShapeParamsError(
                f"Rack3Params.prong_radius_m must be >= {MIN_WIRE_RADIUS_M} m, got {self.prong_radius_m!r}"
            )
        if self.prong_row_y_m + self.prong_radius_m >= self.width_m / 2.0 - self.frame_wire_radius_m:
            raise ShapeParamsError(
                f"Rack3Params.prong_row_y_m ({self.prong_row_y_m}) puts the prongs outside the frame "
                f"(width_m = {self.width_m})"
            )
        if self.prong_count > 1 and _frame_corners(self)[0] - PRONG_X_MARGIN_M <= PRONG_X_MARGIN_M:
            raise ShapeParamsError(f"Rack3Params.length_m ({self.length_m}) is too short for {self.prong_count} prongs")


# --- read-only helpers (also used by tests and rules) --------------------------------------------


def grid_axis_z(p: RackParams) -> float:
    """Axis height [m] of the grid wires (they lie on the cross bars, overlapping them)."""
    return p.frame_z_m + CROSSING_OFFSET_FRACTION * (p.frame_wire_radius_m + p.grid_wire_radius_m)


def grid_top_z(p: RackParams) -> float:
    """Height [m] of the top of the grid wires: where plates, bowls, mugs and glasses rest."""
    return grid_axis_z(p) + p.grid_wire_radius_m


def grid_wires_y(p: RackParams) -> np.ndarray:
    """y [m] of the grid wires along x (symmetric about y = 0, which is included)."""
    half = p.width_m / 2.0 - p.frame_wire_radius_m - p.grid_wire_radius_m - 0.002
    n = int(math.floor(half / p.grid_pitch_m + 1e-9))
    return p.grid_pitch_m * np.arange(-n, n + 1, dtype=float)


def peg_direction(p: RackParams) -> np.ndarray:
    """Unit axis (3,) of the pegs, from base to top: vertical, leaning towards -x by the peg lean."""
    a = math.radians(p.peg_lean_deg)
    return np.array([-math.sin(a), 0.0, math.cos(a)])


def slot_normal(p: RackParams) -> np.ndarray:
    """Unit normal (3,) of the slots' mid-planes (+x tilted up by the peg lean)."""
    a = math.radians(p.peg_lean_deg)
    return np.array([math.cos(a), 0.0, math.sin(a)])


def _peg_rise(p: RackParams) -> float:
    return grid_top_z(p) + p.peg_height_m - grid_axis_z(p)


def peg_base_x(p: RackParams) -> np.ndarray:
    """x [m] of the pegs' (dividers') bases at the grid axis height, ``slot_count + 1`` of them."""
    offset = _peg_rise(p) * math.tan(math.radians(p.peg_lean_deg))
    first = -p.length_m / 2.0 + p.slot_margin_m + offset
    return first + p.slot_pitch_m * np.arange(p.slot_count + 1, dtype=float)


def slot_centres_x(p: RackParams) -> np.ndarray:
    """x [m] where the slots' mid-planes cross the grid axis height (``slot_count`` of them)."""
    xs = peg_base_x(p)
    return (xs[:-1] + xs[1:]) / 2.0


def slot_clear_width_m(p: RackParams) -> float:
    """Clear width [m] of a slot measured along x (horizontally) between neighbouring pegs."""
    return p.slot_pitch_m - 2.0 * p.peg_radius_m


def slot_plate_centre(p: RackParams, slot: int, plate_radius_m: float, plate_thickness_m: float = 0.0) -> np.ndarray:
    """Centre (3,) [m] of a disc of ``plate_radius_m`` (extent ``plate_thickness_m`` along its
    normal) standing in the mid-plane of slot ``slot`` with its lowest point on the grid top."""
    xm = slot_centres_x(p)[slot]
    d = peg_direction(p)
    a = math.radians(p.peg_lean_deg)
    z_low = grid_top_z(p) + plate_radius_m * math.cos(a) + 0.5 * plate_thickness_m * math.sin(a)
    s = (z_low - grid_axis_z(p)) / math.cos(a)
    return np.array([xm, 0.0, grid_axis_z(p)]) + s * d


def _x_wire(x0: float, x1: float, y: float, z: float, r: float, name: str) -> ConvexPart:
    return rod((x0, y, z), (x1, y, z), r, WIRE_SEGMENTS, name)


def _y_wire(x: float, y0: float, y1: float, z: float, r: float, name: str) -> ConvexPart:
    return rod((x, y0, z), (x, y1, z), r, WIRE_SEGMENTS, name)


def _z_wire(x: float, y: float, z0: float, z1: float, r: float, name: str) -> ConvexPart:
    return rod((x, y, z0), (x, y, z1), r, WIRE_SEGMENTS, name)


def _frame_corners(p: RackParams) -> tuple[float, float]:
    return p.length_m / 2.0 - p.frame_wire_radius_m, p.width_m / 2.0 - p.frame_wire_radius_m


def _rect(p: RackParams, z: float, name: str) -> list[ConvexPart]:
    """A rectangle of frame wire at axis height ``z`` whose outer edge is the footprint."""
    xe, ye = _frame_corners(p)
    r = p.frame_wire_radius_m
    return [
        _x_wire(-xe - r, xe + r, -ye, z, r, f"{name}_y-"),
        _x_wire(-xe - r, xe + r, ye, z, r, f"{name}_y+"),
        _y_wire(-xe, -ye - r, ye + r, z, r, f"{name}_x-"),
        _y_wire(xe, -ye - r, ye + r, z, r, f"{name}_x+"),
    ]


def _legs(p: RackParams, top_z: float) -> list[ConvexPart]:
    """Four vertical corner legs from z=0 to ``top_z``."""
    xe, ye = _frame_corners(p)
    r = p.frame_wire_radius_m
    corners = ((-1, -1), (1, -1), (1, 1), (-1, 1))
    return [_z_wire(sx * xe, sy * ye, 0.0, top_z, r, f"leg_{i}") for i, (sx, sy) in enumerate(corners)]


def _base(p: RackParams) -> list[ConvexPart]:
    """Base frame, interior cross bars, grid wires along x and, where no grid wire is, peg rails."""
    xe, ye = _frame_corners(p)
    rf, rg = p.frame_wire_radius_m, p.grid_wire_radius_m
    parts = _rect(p, p.frame_z_m, "frame")
    for i, x in enumerate(np.linspace(-xe, xe, p.cross_bar_count + 2)[1:-1]):
        parts.append(_y_wire(float(x), -ye, ye, p.frame_z_m, rf, f"cross_{i}"))
    zg = grid_axis_z(p)
    ys = grid_wires_y(p)
    for i, y in enumerate(ys):
        parts.append(_x_wire(-xe, xe, float(y), zg, rg, f"grid_{i:02d}"))
    xs = peg_base_x(p)
    for sy in (-1.0, 1.0):
        y = sy * p.peg_row_y_m
        if not np.any(np.abs(ys - y) < 1e-9):  # the pegs need a wire to stand on
            parts.append(_x_wire(-xe, float(xs[-1]) + 0.01, y, zg, rg, f"peg_rail_{'+' if sy > 0 else '-'}"))
    return parts


def _pegs(p: RackParams) -> list[ConvexPart]:
    """Two rows of (possibly leaning) pegs standing on the wires at y = +-peg_row_y_m."""
    d, length = peg_direction(p), _peg_rise(p) / math.cos(math.radians(p.peg_lean_deg))
    zg = grid_axis_z(p)
    parts = []
    for sy, tag in ((-1.0, "-"), (1.0, "+")):
        for i, x in enumerate(peg_base_x(p)):
            p0 = np.array([x, sy * p.peg_row_y_m, zg])
            parts.append(rod(p0, p0 + length * d, p.peg_radius_m, WIRE_SEGMENTS, f"peg{tag}_{i:02d}"))
    return parts


def _u_dividers(p: RackParams) -> list[ConvexPart]:
    """Inverted-U wire dividers in y-z planes: legs at y = +-peg_row_y_m, top bar at the peg height."""
    d, length = peg_direction(p), _peg_rise(p) / math.cos(math.radians(p.peg_lean_deg))
    zg = grid_axis_z(p)
    parts = []
    for i, x in enumerate(peg_base_x(p)):
        a = np.array([x, -p.peg_row_y_m, zg])
        e = np.array([x, p.peg_row_y_m, zg])
        pts = np.stack([a, a + length * d, e + length * d, e])
        parts += polyline_rods(pts, p.peg_radius_m, WIRE_SEGMENTS, f"divider_{i:02d}")
    return parts


def _regions(p: RackParams) -> dict[str, Region]:
    xe, ye = _frame_corners(p)
    gt, zg = grid_top_z(p), grid_axis_z(p)
    tan = math.tan(math.radians(p.peg_lean_deg))
    z0, z1 = gt + SLOT_REGION_Z_ABOVE_GRID_M[0], gt + SLOT_REGION_Z_ABOVE_GRID_M[1]
    xm = slot_centres_x(p)
    half = p.slot_pitch_m / 2.0
    slots = BoxRegion(
        (float(xm[0] - (z1 - zg) * tan - half), -p.peg_row_y_m, z0),
        (float(xm[-1] - (z0 - zg) * tan + half), p.peg_row_y_m, z1),
    )
    grid = BoxRegion((0.0, -ye, gt - 0.005), (xe, ye, gt + GRID_REGION_HEIGHT_M))
    return {"slots": slots, "grid": grid}


def _key_dimensions(p: RackParams) -> dict[str, Any]:
    return {
        "grid_axis_z_m": grid_axis_z(p),
        "grid_top_z_m": grid_top_z(p),
        "grid_wires_y_m": grid_wires_y(p).tolist(),
        "peg_base_x_m": peg_base_x(p).tolist(),
        "slot_centres_x_m": slot_centres_x(p).tolist(),
        "slot_clear_width_m": slot_clear_width_m(p),
        "slot_normal": slot_normal(p).tolist(),
    }


_RACK_FRAME = (
    "origin at the centre of the footprint on the supporting surface (z=0 is the bottom of the feet), z up, "
    "x along the length, y across; slots at x<0 hold plates on edge with their normal along x (tilted about y "
    "by peg_lean_deg), open grid at x>0 for upside-down bowls, mugs and glasses"
)


class _Rack(ShapeFamily):
    kind = "area"

    def _shape(
        self, p: RackParams, parts: list[ConvexPart], regions: dict[str, Region], extra: dict[str, Any]
    ) -> Shape:
        return Shape(
            name=self.name,
            kind="area",
            parts=tuple(parts),
            params=asdict(p) | _key_dimensions(p) | extra,
            frame=_RACK_FRAME,
            regions=regions,
            description=self.description,
        )


class Rack1(_Rack):
    name = "rack-1"
    description = "a classic wire dish rack on four legs with a raised rim, vertical plate pegs and an open grid"
    Params = Rack1Params

    def _build(self, p: Rack1Params) -> Shape:
        parts = _legs(p, p.rim_z_m + p.frame_wire_radius_m) + _rect(p, p.rim_z_m, "rim") + _base(p) + _pegs(p)
        return self._shape(p, parts, _regions(p), {})


class Rack2(_Rack):
    name = "rack-2"
    description = "a dish rack on two runners with leaning plate pegs, a long side fence and an open grid"
    Params = Rack2Params

    def _build(self, p: Rack2Params) -> Shape:
        rf = p.frame_wire_radius_m
        xe, ye = _frame_corners(p)
        top = p.frame_z_m - 0.5 * rf  # the frame wires sink half a radius into the runners
        L2, W2 = p.length_m / 2.0, p.width_m / 2.0
        parts = [
            box_between((-L2, -W2, 0.0), (-L2 + p.runner_width_m, W2, top), "runner_x-"),
            box_between((L2 - p.runner_width_m, -W2, 0.0), (L2, W2, top), "runner_x+"),
        ]
        parts += _base(p) + _pegs(p)
        for i, x in enumerate(np.linspace(-xe, xe, p.fence_post_count)):
            parts.append(_z_wire(float(x), ye, p.frame_z_m, p.fence_z_m + rf, rf, f"fence_post_{i}"))
        parts.append(_x_wire(-xe - rf, xe + rf, ye, p.fence_z_m, rf, "fence_top"))
        parts.append(_x_wire(-xe, xe, ye, (p.frame_z_m + p.fence_z_m) / 2.0, rf, "fence_mid"))
        return self._shape(p, parts, _regions(p), {})


def prong_positions(p: Rack3Params) -> np.ndarray:
    """(prong_count, 2) x, y [m] of rack-3's prongs on the open half: evenly spaced in x, alternately
    at y = +prong_row_y_m and -prong_row_y_m (so that a mug's handle clears the neighbouring prong)."""
    xe, _ = _frame_corners(p)
    if p.prong_count > 1:
        xs = np.linspace(PRONG_X_MARGIN_M, xe - PRONG_X_MARGIN_M, p.prong_count)
    else:
        xs = np.array([xe / 2.0])
    ys = np.where(np.arange(p.prong_count) % 2 == 0, p.prong_row_y_m, -p.prong_row_y_m)
    return np.stack([xs, ys], axis=1)


class Rack3(_Rack):
    name = "rack-3"
    description = "a compact dish rack with inverted-U wire dividers forming plate slots and upward prongs for cups"
    Params = Rack3Params

    def _build(self, p: Rack3Params) -> Shape:
        xe, _ = _frame_corners(p)
        parts = _legs(p, p.frame_z_m + p.frame_wire_radius_m) + _base(p) + _u_dividers(p)
        zg, gt = grid_axis_z(p), grid_top_z(p)
        pr = prong_positions(p)
        if not np.any(np.abs(grid_wires_y(p) - p.prong_row_y_m) < 1e-9):  # the prongs need wires to stand on
            for sy, tag in ((-1.0, "-"), (1.0, "+")):
                parts.append(_x_wire(0.0, xe, sy * p.prong_row_y_m, zg, p.grid_wire_radius_m, f"prong_rail{tag}"))
        for i, (x, y) in enumerate(pr):
            parts.append(_z_wire(float(x), float(y), zg, gt + p.prong_height_m, p.prong_radius_m, f"prong_{i}"))
        regions = _regions(p)
        top = gt + p.prong_height_m
        for i, (x, y) in enumerate(pr):
            regions[f"prong_{i}"] = CylinderRegion(
                (float(x), float(y)), PRONG_REGION_RADIUS_M, gt, top + PRONG_REGION_ABOVE_M
            )
        extra = {"prong_positions_m": pr.tolist(), "prong_top_z_m": gt + p.prong_height_m}
        return self._shape(p, parts, regions, extra)


register(Rack1())
register(Rack2())
register(Rack3())
