"""Collision shapes for coal: convex parts of the shape database as ``coal.Convex``, convex
hulls of point sets, the vertices of the arm's primitives, and local bounding boxes.

The arm's collision shapes come from the URDF as coal primitives (``Box``, ``Cylinder``);
objects and areas are unions of convex polytopes (:class:`placebot.geometry.convex.ConvexPart`).
A swept volume (:mod:`placebot.motion.collision.swept`) needs every shape as points:
:func:`shape_vertices` gives a box's corners and, for a cylinder, the corners of the regular
prism of ``sides`` sides circumscribed about it (it contains the cylinder, so a check on it is
conservative by at most ``r (1 / cos(pi / sides) - 1)``, 0.8 mm for the 4 cm flange at 16 sides).
"""

from __future__ import annotations

import math

import coal
import numpy as np

from placebot.geometry.convex import ConvexPart
from placebot.motion.errors import CollisionConfigError


def _vec3s(points: np.ndarray) -> coal.StdVec_Vec3s:
    v = coal.StdVec_Vec3s()
    v.extend(list(np.asarray(points, dtype=float)))
    return v


def convex_from_part(part: ConvexPart) -> coal.Convex:
    """The convex part (vertices [m] and outward triangles) as a ``coal.Convex``."""
    tris = coal.StdVec_Triangle()
    tris.extend([coal.Triangle(int(a), int(b), int(c)) for a, b, c in part.faces])
    return coal.Convex(_vec3s(part.vertices), tris)


def convex_hull(points: np.ndarray) -> coal.ConvexBase:
    """The convex hull of ``points`` (N,3) [m], N >= 4 and not all in one plane (coal's Qhull)."""
    P = np.asarray(points, dtype=float)
    if P.ndim != 2 or P.shape[1] != 3 or len(P) < 4:
        raise CollisionConfigError(f"a convex hull needs at least 4 points (N, 3), got shape {P.shape}")
    return coal.Convex.convexHull(_vec3s(P), False, None)


def shape_vertices(geometry: coal.CollisionGeometry, sides: int = 16) -> np.ndarray:
    """Points (V,3) [m] in the shape's frame whose convex hull contains ``geometry``: a
    convex's vertices, a box's 8 corners, or a cylinder's circumscribed ``sides``-gon prism."""
    if isinstance(geometry, coal.ConvexBase):
        return np.array(geometry.points(), dtype=float)
    if isinstance(geometry, coal.Box):
        h = np.asarray(geometry.halfSide, dtype=float)
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
        return corners * h
    if isinstance(geometry, coal.Cylinder):
        r = geometry.radius / math.cos(math.pi / sides)
        a = 2.0 * math.pi * np.arange(sides) / sides
        ring = np.column_stack([r * np.cos(a), r * np.sin(a)])
        hz = geometry.halfLength
        return np.concatenate([np.column_stack([ring, np.full(sides, z)]) for z in (-hz, hz)])
    raise CollisionConfigError(f"cannot turn a {type(geometry).__name__} into points; supported: Convex, Box, Cylinder")


def local_aabb(geometry: coal.CollisionGeometry) -> np.ndarray:
    """The shape's axis-aligned bounds (2,3) [m] in its own frame: ``[min, max]``."""
    geometry.computeLocalAABB()
    box = geometry.aabb_local
    return np.stack([np.asarray(box.min_, dtype=float), np.asarray(box.max_, dtype=float)])
