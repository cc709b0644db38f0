"""``spoon``: a stainless-steel table spoon.

Frame: z is the spoon's long axis, from the handle's end (z = 0, the spoon's lowest point when
stood on its handle) to the bowl's tip (z ~ ``handle_length_m + bowl_length_m``); x is the
width direction and the bowl's concave (open) side faces +y. The handle is a flat strip in the
x-z plane, centred on y = 0, tapering in steps from ``handle_width_m`` at its end to
``neck_width_m`` where it meets the bowl. The bowl is a thin shell: a paraboloid of revolution
(opening toward +y) scaled along z into an oval, with its rim at y ~ 0 and its bottom at
y ~ -``bowl_depth_m``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from placebot.geometry.convex import ConvexPart
from placebot.geometry.primitives import box_between, cylinder, revolved_shell
from placebot.geometry.transforms import make_pose, rot_z
from placebot.shapes.base import Grasp, Shape, ShapeFamily, check_int, check_min_thickness, check_positive
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.grasp_set import GraspFamily, grasp_set
from placebot.shapes.registry import register

STAINLESS_DENSITY_KG_M3 = 7900.0
SECTOR_OVERLAP_RAD = 1e-3  # neighbouring bowl sectors overlap so that their union is one solid
NECK_OVERLAP_M = 0.001  # the handle's last step reaches this far into the bowl [m]
BOWL_PROFILE_R = (0.25, 0.55, 0.8, 1.0)  # profile vertices of the bowl shell, as fractions of its radius
CAP_RADIUS_FRACTION = 0.3  # the flat cap closing the bowl's centre, as a fraction of its radius


@dataclass(frozen=True)
class SpoonParams:
    """Spoon dimensions [m] and tessellation."""

    handle_length_m: float = 0.12  # from the handle's end to the bowl's near end
    handle_width_m: float = 0.013  # width (x) at the handle's end
    neck_width_m: float = 0.008  # width (x) where the handle meets the bowl
    handle_thickness_m: float = 0.003  # thickness (y) of the handle
    handle_steps: int = 3  # boxes approximating the tapering handle
    bowl_length_m: float = 0.06  # along z
    bowl_width_m: float = 0.04  # along x
    bowl_depth_m: float = 0.008  # from the rim's mid-surface to the bottom's mid-surface (y)
    bowl_thickness_m: float = 0.0015  # sheet thickness of the bowl
    grasp_height_m: float = 0.02  # height of the grasp on the handle, from its end
    grasp_clearance_m: float = 0.01  # gripper opening beyond the handle's thickness
    sectors: int = 12  # angular sectors of the bowl shell

    def __post_init__(self) -> None:
        check_positive(
            self,
            "handle_length_m",
            "handle_width_m",
            "neck_width_m",
            "handle_thickness_m",
            "bowl_length_m",
            "bowl_width_m",
            "bowl_depth_m",
            "bowl_thickness_m",
            "grasp_height_m",
            "grasp_clearance_m",
        )
        check_int(self, "handle_steps", 1)
        check_int(self, "sectors", 8)
        check_min_thickness(self, "handle_thickness_m", "bowl_thickness_m", "neck_width_m")
        for n in ("handle_width_m", "neck_width_m"):
            if getattr(self, n) >= self.bowl_width_m:
                raise ShapeParamsError(
                    f"SpoonParams.{n} = {getattr(self, n)} m must be narrower than bowl_width_m = {self.bowl_width_m} m"
                )
        if self.handle_thickness_m < self.bowl_thickness_m:
            raise ShapeParamsError(
                f"SpoonParams.handle_thickness_m = {self.handle_thickness_m} m must be at least bowl_thickness_m = "
                f"{self.bowl_thickness_m} m, so the handle overlaps the bowl's rim"
            )
        if not 2 * self.bowl_thickness_m <= self.bowl_depth_m <= self.bowl_width_m / 2:
            raise ShapeParamsError(
                f"SpoonParams.bowl_depth_m = {self.bowl_depth_m} m must lie in [2 bowl_thickness_m, bowl_width_m / 2] "
                f"= [{2 * self.bowl_thickness_m}, {self.bowl_width_m / 2}] m"
            )
        if self.bowl_length_m < self.bowl_width_m / 2:
            raise ShapeParamsError(
                f"SpoonParams.bowl_length_m = {self.bowl_length_m} m must be at least half of bowl_width_m"
            )
        if self.grasp_height_m >= self.handle_length_m / 2:
            raise ShapeParamsError(
                f"SpoonParams.grasp_height_m = {self.grasp_height_m} m must lie on the handle's first half "
                f"(< {self.handle_length_m / 2} m)"
            )
        if self.handle_thickness_m + self.grasp_clearance_m > 0.05:
            raise ShapeParamsError(
                f"SpoonParams.handle_thickness_m + grasp_clearance_m = "
                f"{self.handle_thickness_m + self.grasp_clearance_m} m exceeds the gripper's 0.05 m"
            )


TIP_DEPTH_M = 0.012
"""A tip grasp pinches the bowl this far [m] in from its far end."""


def _tip_grasp(p: SpoonParams) -> np.ndarray:
    """The bowl's far end pinched from beyond it (the approach along -z, the fingers closing
    across the bowl's depth, along y): the grasp of a spoon standing on its handle in a pen
    holder, the bowl up."""
    T = np.eye(4)
    T[:3, :3] = np.column_stack([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])  # TCP x, y, z
    T[:3, 3] = (0.0, -p.bowl_depth_m / 2, p.handle_length_m + p.bowl_length_m - TIP_DEPTH_M)
    return T


def _bowl(p: SpoonParams) -> list[ConvexPart]:
    """The bowl's convex pieces in the model frame.

    Built as a round paraboloid shell opening toward +z in its own frame (a flat cap closing
    its centre plus :func:`revolved_shell` sectors), then mapped linearly to the model frame:
    shell z -> model y (rim at y = 0), shell x -> model x, shell y -> model -z scaled by
    length / width, so the round shell becomes the oval bowl. The map has determinant > 0 and
    keeps every piece convex.
    """
    h = p.bowl_thickness_m / 2
    radius = p.bowl_width_m / 2 - h * 0.5  # mid-surface radius; the rim's thickness reaches out to ~width/2
    depth = p.bowl_depth_m
    r = radius * np.asarray(BOWL_PROFILE_R)
    profile = np.stack([r, depth * (r / radius) ** 2], axis=1)
    # phase pi/2 puts a sector edge on shell +y, which becomes the bowl's near end where the
    # handle joins, so the rim there reaches its full length whatever the number of sectors
    pieces = revolved_shell(
        profile, p.bowl_thickness_m, p.sectors, name="bowl", phase_rad=np.pi / 2, overlap_rad=SECTOR_OVERLAP_RAD
    )
    r_cap = CAP_RADIUS_FRACTION * radius
    cap_T = make_pose(rot_z(np.pi / 2))
    cap_T[2, 3] = depth * (r_cap / 2 / radius) ** 2 - h  # centred on the mid-surface at half the cap's radius
    pieces.append(cylinder(r_cap, p.bowl_thickness_m, p.sectors, T=cap_T, name="bowl_cap"))

    z_centre = p.handle_length_m + p.bowl_length_m / 2
    scale = p.bowl_length_m / p.bowl_width_m
    M = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -scale, 0.0]])  # det = +scale
    offset = np.array([0.0, -depth, z_centre])
    return [ConvexPart.from_points(q.vertices @ M.T + offset, q.name) for q in pieces]


def _handle(p: SpoonParams) -> list[ConvexPart]:
    """The handle: ``handle_steps`` flat boxes of decreasing width, each overlapping the next."""
    n = p.handle_steps
    z_end = p.handle_length_m + NECK_OVERLAP_M
    edges = np.linspace(0.0, z_end, n + 1)
    widths = np.linspace(p.handle_width_m, p.neck_width_m, n)
    overlap = min(0.002, z_end / (4 * n))
    t = p.handle_thickness_m / 2
    boxes = []
    for i in range(n):
        z0, z1 = edges[i], min(edges[i + 1] + (overlap if i < n - 1 else 0.0), z_end)
        w = widths[i] / 2
        boxes.append(box_between((-w, -t, z0), (w, t, z1), f"handle_{i:02d}"))
    return boxes


class Spoon(ShapeFamily):
    name = "spoon"
    kind = "object"
    description = "a table spoon: a flat tapering handle and a shallow oval bowl"
    Params = SpoonParams

    def _build(self, p: SpoonParams) -> Shape:
        parts = (*_handle(p), *_bowl(p))
        # grasp: the handle near its end, fingers closing across its thickness (y), approach along -x
        T = np.eye(4)
        T[:3, :3] = np.column_stack([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # TCP x, y, z
        T[:3, 3] = (0.0, 0.0, p.grasp_height_m)
        own = Grasp(T_object_tcp=T, width_m=p.handle_thickness_m + p.grasp_clearance_m, name="handle")
        families = (
            GraspFamily(
                "handle", T, (0.0, 180.0), (0.0, 30.0, -30.0), "y", p.grasp_clearance_m, slides_m=(0.0, 0.04, 0.08)
            ),
            GraspFamily("tip", _tip_grasp(p), (0.0, 180.0), (0.0, 30.0, -30.0), "x", p.grasp_clearance_m),
        )
        return Shape(
            name=self.name,
            kind="object",
            parts=parts,
            params=asdict(p),
            frame="z along the spoon from the handle's end (z=0) to the bowl's tip, x across its width, "
            "the bowl's concave side toward +y",
            density_kg_m3=STAINLESS_DENSITY_KG_M3,
            grasps=grasp_set(parts, own, families),
            description=self.description,
        )


register(Spoon())
