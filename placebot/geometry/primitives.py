"""Builders of convex parts from real-world dimensions [m].

Every builder returns :class:`ConvexPart` objects in the caller's frame; ``T`` places the
primitive's own frame. Curved solids are polygonal with ``segments`` sides, inscribed in the
true circle (``circumscribe=True`` makes the polygon's inner radius equal the true radius).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from placebot.geometry.convex import ConvexPart
from placebot.geometry.transforms import transform_points


def _place(points: np.ndarray, T: np.ndarray | None) -> np.ndarray:
    return points if T is None else transform_points(T, points)


def box(extents_m: tuple[float, float, float], T: np.ndarray | None = None, name: str = "box") -> ConvexPart:
    """A box of full ``extents_m`` (x, y, z) [m], centred on its frame's origin."""
    e = np.asarray(extents_m, dtype=float) / 2.0
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * e
    return ConvexPart.from_points(_place(corners, T), name)


def box_between(lo: tuple[float, float, float], hi: tuple[float, float, float], name: str = "box") -> ConvexPart:
    """An axis-aligned box from corner ``lo`` to corner ``hi`` [m]."""
    lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
    c = (lo_a + hi_a) / 2.0
    T = np.eye(4)
    T[:3, 3] = c
    return box(tuple(hi_a - lo_a), T, name)


def _ring(radius: float, z: float, segments: int, circumscribe: bool, phase: float = 0.0) -> np.ndarray:
    r = radius / np.cos(np.pi / segments) if circumscribe else radius
    a = phase + np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    return np.stack([r * np.cos(a), r * np.sin(a), np.full(segments, z)], axis=1)


def frustum(
    r_bottom_m: float,
    r_top_m: float,
    height_m: float,
    segments: int = 24,
    T: np.ndarray | None = None,
    name: str = "frustum",
    circumscribe: bool = False,
) -> ConvexPart:
    """A truncated cone along +z from z=0 (radius ``r_bottom_m``) to z=``height_m``."""
    pts = []
    for r, z in ((r_bottom_m, 0.0), (r_top_m, height_m)):
        pts.append(_ring(r, z, segments, circumscribe) if r > 0 else np.array([[0.0, 0.0, z]]))
    return ConvexPart.from_points(_place(np.concatenate(pts), T), name)


def cylinder(
    radius_m: float,
    height_m: float,
    segments: int = 24,
    T: np.ndarray | None = None,
    name: str = "cylinder",
    circumscribe: bool = False,
) -> ConvexPart:
    """A cylinder along +z from z=0 to z=``height_m``."""
    return frustum(radius_m, radius_m, height_m, segments, T, name, circumscribe)


def rod(
    p0: ArrayLike,
    p1: ArrayLike,
    radius_m: float,
    segments: int = 12,
    name: str = "rod",
    circumscribe: bool = False,
) -> ConvexPart:
    """A cylinder of ``radius_m`` whose axis runs from point ``p0`` to ``p1`` [m]."""
    a, b = np.asarray(p0, float), np.asarray(p1, float)
    axis = b - a
    length = float(np.linalg.norm(axis))
    z = axis / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, y, z], axis=1)
    T[:3, 3] = a
    return cylinder(radius_m, length, segments, T, name, circumscribe)


def polyline_rods(
    points: np.ndarray, radius_m: float, segments: int = 12, name: str = "wire", joint_overlap_m: float | None = None
) -> list[ConvexPart]:
    """A bent wire: one rod per segment of the polyline ``points`` (K,3) [m].

    Each rod is extended by ``joint_overlap_m`` (default: the radius) past inner joints so that
    consecutive rods overlap and the bend has no gap.
    """
    pts = np.asarray(points, float)
    ext = radius_m if joint_overlap_m is None else joint_overlap_m
    parts = []
    for i in range(len(pts) - 1):
        a, b = pts[i].copy(), pts[i + 1].copy()
        d = (b - a) / np.linalg.norm(b - a)
        if i > 0:
            a = a - d * ext
        if i < len(pts) - 2:
            b = b + d * ext
        parts.append(rod(a, b, radius_m, segments, f"{name}_{i:02d}"))
    return parts


def annular_sectors(
    r_in_m: float,
    r_out_m: float,
    z0_m: float,
    z1_m: float,
    sectors: int,
    name: str = "ring",
    phase_rad: float = 0.0,
    overlap_rad: float = 0.0,
) -> list[ConvexPart]:
    """A flat ring between radii ``r_in_m`` and ``r_out_m``, from z0 to z1, as convex sectors.

    ``overlap_rad`` [rad] widens every sector by that angle at both ends so that neighbouring
    sectors overlap instead of sharing a face: two parts that share a planar face may split it
    along different diagonals, which leaves zero-volume slivers (extra bodies) in the boolean
    union of the parts. 1e-3 rad is plenty.
    """
    parts = []
    step = 2.0 * np.pi / sectors
    for k in range(sectors):
        a0, a1 = phase_rad + k * step - overlap_rad, phase_rad + (k + 1) * step + overlap_rad
        pts = []
        for a in (a0, a1):
            for r in (r_in_m, r_out_m):
                for z in (z0_m, z1_m):
                    pts.append([r * np.cos(a), r * np.sin(a), z])
        parts.append(ConvexPart.from_points(np.array(pts), f"{name}_{k:02d}"))
    return parts


def revolved_shell(
    profile_rz: np.ndarray,
    thickness_m: float,
    sectors: int,
    name: str = "shell",
    phase_rad: float = 0.0,
    overlap_rad: float = 0.0,
) -> list[ConvexPart]:
    """A thin shell of revolution about z, as convex pieces.

    ``profile_rz`` (K,2) is the shell's mid-surface profile (radius, height) [m] from one end to
    the other; each profile segment times each of ``sectors`` angular sectors is one convex
    piece, thickened by ``thickness_m`` along the profile normal. ``overlap_rad`` [rad] widens
    every sector at both ends so that neighbours overlap (see :func:`annular_sectors`).
    """
    prof = np.asarray(profile_rz, float)
    parts = []
    step = 2.0 * np.pi / sectors
    h = thickness_m / 2.0
    for i in range(len(prof) - 1):
        (r0, z0), (r1, z1) = prof[i], prof[i + 1]
        t = np.array([r1 - r0, z1 - z0])
        t /= np.linalg.norm(t)
        n = np.array([t[1], -t[0]])  # normal in the (r, z) plane
        quad = [(r0 + s * h * n[0], z0 + s * h * n[1]) for s in (-1, 1)]
        quad += [(r1 + s * h * n[0], z1 + s * h * n[1]) for s in (-1, 1)]
        for k in range(sectors):
            pts = []
            for a in (phase_rad + k * step - overlap_rad, phase_rad + (k + 1) * step + overlap_rad):
                for r, z in quad:
                    r = max(r, 0.0)
                    pts.append([r * np.cos(a), r * np.sin(a), z])
            parts.append(
                ConvexPart.from_points(np.unique(np.round(np.array(pts), 12), axis=0), f"{name}_{i:02d}_{k:02d}")
            )
    return parts
