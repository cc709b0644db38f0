"""An object's set of grasps: its own (the family's analytic grasp) and the same grasp turned
about the object's axis and tilted about one of the tool's axes, each with the opening the
turned fingers need.

Why: one grasp cannot serve every placement. A plate pinched at its rim from the side suits a
rack's slot, but lying on a table the same grasp brings the gripper's body into the table;
an upside-down bowl in a rack cannot be reached at its rim (the rim is down in the rack) but
can at its foot. The paper pre-computes kinematically feasible grasps; the planner chooses,
per placement, the first of the set it can carry out (:mod:`placebot.motion.planning.grasp_choice`).

A variant of a grasp ``T_object_tcp`` is ``Rz(azimuth) @ Tz(slide) @ T_object_tcp @
R_axis(tilt)``: the grasp slid by ``slide`` along the object's z axis (up or down a spoon's
handle, a fork's or a cane's shaft), the tool turned by ``azimuth`` about the object's z axis (the axis of a revolved object: plate,
bowl, glass, disc) and tilted by ``tilt`` about its own ``x`` (the rim's tangent: the approach
leans over the rim) or ``y`` axis (the closing direction: the approach leans along a stem or a
handle), about the point between the fingertips. Its opening is measured on the object: the
extent of the object's convex parts along the closing direction over the fingers' contact
patch (:data:`FINGER_PATCH_X_M`, :data:`FINGER_PATCH_Z_M`: the finger plates' width, and their
length from the gripper's body to the tips, in the tool's frame), sampled on a grid of lines
(:data:`PATCH_LINES`): the material the tcp is in and all that touches it or lies
where a finger plate would be (:func:`pinched_extent`), plus ``clearance_m``; the point between the fingers moves to the middle
of that extent. A variant that needs more than the gripper's opening, or whose fingers would
miss the object, or that puts the object into the gripper's body or flange
(:func:`hits_gripper_body`), is left out. Names: ``<base>`` for the family's own grasp,
``<base>-az<deg>`` and ``<base>-az<deg>-t<sign><deg>`` for the variants (e.g. ``rim-az090``,
``stem-az045-t+30``), with ``-s<sign><mm>`` after the base for a slide (``handle-s+040-az180``),
in the order slide, azimuth, tilt.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from placebot.geometry.convex import ConvexPart
from placebot.shapes.base import MAX_GRIPPER_OPENING_M, Grasp
from placebot.shapes.errors import ShapeError

FINGER_PATCH_X_M = (-0.01, 0.01)
"""The finger plates' width along the tool's x [m] (``robot/urdf/generate.py`` FINGER_SIZE_M)."""
FINGER_PATCH_Z_M = (-0.05, 0.02)
"""The finger plates' extent along the tool's z (the approach) [m] from the tcp: from the
gripper's body (0.07 m out of the flange, the tcp at 0.12 m) to the fingertips (0.14 m)."""
FINGER_THICKNESS_M = 0.008
"""The finger plates' thickness [m] along the closing direction."""
GRIPPER_BODY_TCP_M: tuple[tuple[tuple[float, float, float], tuple[float, float, float]], ...] = (
    ((-0.025, -0.05, -0.12), (0.025, 0.05, -0.05)),  # the gripper's body
    ((-0.04, -0.04, -0.20), (0.04, 0.04, -0.12)),  # the flange and the last link, boxed
)
"""Boxes (least, greatest corner) [m] in the tool's frame that a grasped object must stay out
of (``robot/urdf/generate.py``: the body 5 x 10 x 7 cm from the flange, the tcp 12 cm out)."""
BODY_MARGIN_M = 0.001
PATCH_LINES = (5, 15)
"""Lines along the closing direction sampled over the patch: across its width, along its length."""
TILT_AXES = ("x", "y")
EVERY_45_DEG: tuple[float, ...] = tuple(45.0 * k for k in range(8))
"""Azimuths [deg] of a grasp on a revolved object: all round, every 45 degrees."""


@dataclass(frozen=True)
class GraspFamily:
    """Variants of the grasp ``base`` (named ``name``): slid by each of ``slides_m`` [m] along
    the object's z axis, at every azimuth in ``azimuths_deg`` [deg] about it, each with every
    tilt in ``tilts_deg`` [deg] about the tool's ``tilt_axis``, then backed off by ``back_off_m`` [m] along the approach (the
    fingertips reach that much less past the grasp point: a plate's rim pinched steeply from
    above without the lower finger's tip going down to the table); openings measured with
    ``clearance_m`` [m] to spare."""

    name: str
    base: np.ndarray
    azimuths_deg: tuple[float, ...] = (0.0,)
    tilts_deg: tuple[float, ...] = (0.0,)
    tilt_axis: str = "x"
    clearance_m: float = 0.01
    back_off_m: float = 0.0
    slides_m: tuple[float, ...] = (0.0,)

    def __post_init__(self) -> None:
        if self.tilt_axis not in TILT_AXES:
            raise ShapeError(f"GraspFamily.tilt_axis {self.tilt_axis!r} is unknown; valid: 'x', 'y'")
        if not (math.isfinite(self.clearance_m) and 0.0 < self.clearance_m < MAX_GRIPPER_OPENING_M):
            raise ShapeError(
                f"GraspFamily.clearance_m must be in (0, {MAX_GRIPPER_OPENING_M}) m, got {self.clearance_m!r}"
            )
        tip = FINGER_PATCH_Z_M[1]
        if not (math.isfinite(self.back_off_m) and 0.0 <= self.back_off_m < tip - FINGER_PATCH_Z_M[0]):
            raise ShapeError(
                f"GraspFamily.back_off_m must be in [0, {tip - FINGER_PATCH_Z_M[0]:.2f}) m (the fingers' "
                f"length), got {self.back_off_m!r}"
            )


def _rot(axis: str, deg: float) -> np.ndarray:
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)
    R = np.eye(4)
    if axis == "x":
        R[1:3, 1:3] = [[c, -s], [s, c]]
    elif axis == "y":
        R[0, 0], R[0, 2], R[2, 0], R[2, 2] = c, s, -s, c
    else:
        R[0:2, 0:2] = [[c, -s], [s, c]]
    return R


def _planes(part: ConvexPart) -> tuple[np.ndarray, np.ndarray]:
    return part.planes


def line_intervals(
    parts: Sequence[ConvexPart], origins: np.ndarray, direction: np.ndarray
) -> list[list[tuple[float, float]]]:
    """Per line ``origins[i] + s * direction`` ((L,3), unit ``direction`` (3,)): the merged
    intervals of ``s`` [m] in which it runs inside ``parts``, in order."""
    per_line: list[list[tuple[float, float]]] = [[] for _ in range(len(origins))]
    for part in parts:
        n, d = _planes(part)
        nu = n @ direction  # (F,)
        rhs = d[None, :] - origins @ n.T  # (L,F): n.(o + s u) <= d  <=>  s * nu <= rhs
        with np.errstate(divide="ignore", invalid="ignore"):
            s = rhs / nu[None, :]
        s_max = np.where(nu[None, :] > 1e-12, s, np.inf).min(axis=1)
        s_min = np.where(nu[None, :] < -1e-12, s, -np.inf).max(axis=1)
        outside = ((np.abs(nu)[None, :] <= 1e-12) & (rhs < 0.0)).any(axis=1)
        for k in np.flatnonzero((s_min < s_max) & ~outside).tolist():
            per_line[k].append((float(s_min[k]), float(s_max[k])))
    out = []
    for ivs in per_line:
        merged: list[tuple[float, float]] = []
        for a, b in sorted(ivs):
            if merged and a <= merged[-1][1] + 1e-9:
                merged[-1] = (merged[-1][0], max(merged[-1][1], b))
            else:
                merged.append((a, b))
        out.append(merged)
    return out


def pinched_extent(
    intervals: list[list[tuple[float, float]]], finger_thickness_m: float, clearance_m: float
) -> tuple[float, float] | None:
    """The material between the fingers: the intervals of the lines that cross the plane
    midway between the fingers (s = 0), grown by every interval of any line that overlaps them
    or lies under a finger plate (within ``clearance_m / 2 + finger_thickness_m`` [m] of their
    ends), until nothing is added. None when no line crosses material at s = 0."""
    core = [iv for ivs in intervals for iv in ivs if iv[0] <= 0.0 <= iv[1]]
    if not core:
        return None
    lo, hi = min(a for a, _ in core), max(b for _, b in core)
    reach = clearance_m / 2.0 + finger_thickness_m
    grown = True
    while grown:
        grown = False
        for ivs in intervals:
            for a, b in ivs:
                if b >= lo - reach and a <= hi + reach and (a < lo or b > hi):
                    lo, hi, grown = min(lo, a), max(hi, b), True
    return lo, hi


def hits_gripper_body(parts: Sequence[ConvexPart], T_object_tcp: np.ndarray) -> bool:
    """Whether a vertex of ``parts`` lies inside a box of :data:`GRIPPER_BODY_TCP_M` (grown by
    :data:`BODY_MARGIN_M`), or a box corner inside a part, at the grasp ``T_object_tcp``."""
    T = np.asarray(T_object_tcp, dtype=float)
    R, t = T[:3, :3], T[:3, 3]
    for lo, hi in GRIPPER_BODY_TCP_M:
        lo_a, hi_a = np.array(lo) - BODY_MARGIN_M, np.array(hi) + BODY_MARGIN_M
        corners = (
            np.array([[x, y, z] for x in (lo_a[0], hi_a[0]) for y in (lo_a[1], hi_a[1]) for z in (lo_a[2], hi_a[2])])
            @ R.T
            + t
        )
        for part in parts:
            v = (part.vertices - t) @ R  # the part's vertices in the tool's frame
            if np.any(np.all((v >= lo_a) & (v <= hi_a), axis=1)):
                return True
            n, d = _planes(part)
            if np.any(np.all(corners @ n.T <= d, axis=1)):
                return True
    return False


def measured_grasp(
    parts: Sequence[ConvexPart], T_object_tcp: np.ndarray, name: str, clearance_m: float
) -> Grasp | None:
    """The grasp at ``T_object_tcp`` (4,4) with the opening its finger patch needs (see the
    module), the tcp centred between the fingers; None when it needs more than the gripper
    opens, or the fingers would close on nothing."""
    T = np.asarray(T_object_tcp, dtype=float)
    xs = np.linspace(*FINGER_PATCH_X_M, PATCH_LINES[0])
    zs = np.linspace(*FINGER_PATCH_Z_M, PATCH_LINES[1])
    local = np.array([(x, 0.0, z) for x in xs for z in zs])
    origins = local @ T[:3, :3].T + T[:3, 3]
    y = T[:3, 1]
    ext = pinched_extent(line_intervals(parts, origins, y), FINGER_THICKNESS_M, clearance_m)
    if ext is None:
        return None
    lo, hi = ext
    width = hi - lo + clearance_m
    if width > MAX_GRIPPER_OPENING_M:
        return None
    out = T.copy()
    out[:3, 3] = T[:3, 3] + y * (lo + hi) / 2.0
    if hits_gripper_body(parts, out):
        return None
    return Grasp(T_object_tcp=out, width_m=float(width), name=name)


def _label(base: str, az: float, tilt: float, slide: float = 0.0) -> str:
    if slide != 0.0:
        base = f"{base}-s{'+' if slide > 0 else '-'}{int(round(abs(slide) * 1000)):03d}"
    name = f"{base}-az{int(round(az % 360.0)):03d}"
    return name if tilt == 0.0 else f"{name}-t{'+' if tilt > 0 else '-'}{int(round(abs(tilt))):02d}"


def grasp_set(parts: Sequence[ConvexPart], own: Grasp, families: Sequence[GraspFamily]) -> tuple[Grasp, ...]:
    """``own`` first, then every variant of ``families`` that fits (see the module), in order.
    The own grasp's opening and centre are measured as the variants' are (with the clearance
    of the first family of its name); a family's analytic width can miss where the fingers'
    length crosses a slanted rim."""
    first = next((f for f in families if f.name == own.name), None)
    if first is not None:
        measured = measured_grasp(parts, own.T_object_tcp, own.name, first.clearance_m)
        if measured is None:
            raise ShapeError(
                f"grasp {own.name!r} does not fit the gripper: the fingers would miss the object, or it "
                f"needs more than {MAX_GRIPPER_OPENING_M} m, or it puts the object into the gripper's body"
            )
        own = measured
    out = [own]
    for fam in families:
        for slide in fam.slides_m:
            for az in fam.azimuths_deg:
                for tilt in fam.tilts_deg:
                    if fam.name == own.name and slide == 0.0 and az % 360.0 == 0.0 and tilt == 0.0:
                        continue  # the own grasp
                    T = _rot("z", az) @ np.asarray(fam.base, dtype=float) @ _rot(fam.tilt_axis, tilt)
                    T[2, 3] += slide
                    T[:3, 3] -= T[:3, 2] * fam.back_off_m
                    g = measured_grasp(parts, T, _label(fam.name, az, tilt, slide), fam.clearance_m)
                    if g is not None:
                        out.append(g)
    return tuple(out)
