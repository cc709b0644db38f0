"""Convex parts: the unit of geometry shared by point sampling, collision checks and simulation."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from placebot.geometry.errors import GeometryError
from placebot.geometry.transforms import transform_points

MIN_PART_VOLUME_M3 = 1e-12


@dataclass(frozen=True, eq=False)
class ConvexPart:
    """A convex polytope given by its hull vertices [m] and outward-oriented triangles."""

    vertices: np.ndarray  # (V, 3) float64, every vertex on the hull
    faces: np.ndarray  # (F, 3) int64, counter-clockwise seen from outside
    name: str = ""

    @staticmethod
    def from_points(points: np.ndarray, name: str = "") -> ConvexPart:
        """The convex hull of ``points`` (N,3) [m]; raises :class:`GeometryError` if degenerate."""
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 4:
            raise GeometryError(f"convex part {name!r} needs at least 4 points (N,3), got {pts.shape}")
        if not np.all(np.isfinite(pts)):
            raise GeometryError(f"convex part {name!r} has non-finite points")
        try:
            hull = ConvexHull(pts)
        except QhullError as exc:
            raise GeometryError(f"convex part {name!r} is degenerate (flat or collinear points)") from exc
        if hull.volume < MIN_PART_VOLUME_M3:
            raise GeometryError(f"convex part {name!r} has volume {hull.volume:.3g} m^3; it is degenerate")
        used = np.unique(hull.simplices)
        remap = -np.ones(len(pts), dtype=np.int64)
        remap[used] = np.arange(len(used))
        verts = pts[used]
        faces = remap[hull.simplices]
        # orient every triangle outward: its normal points away from the centroid
        centroid = verts.mean(axis=0)
        a, b, c = verts[faces[:, 0]], verts[faces[:, 1]], verts[faces[:, 2]]
        normal = np.cross(b - a, c - a)
        flip = np.einsum("ij,ij->i", normal, a - centroid) < 0.0
        faces[flip] = faces[flip][:, [0, 2, 1]]
        return ConvexPart(vertices=verts, faces=faces, name=name)

    def transformed(self, T: np.ndarray) -> ConvexPart:
        """The same part with its vertices mapped by the pose ``T`` (4,4)."""
        return ConvexPart(transform_points(T, self.vertices), self.faces.copy(), self.name)

    @property
    def volume_m3(self) -> float:
        """Volume [m^3] by the divergence theorem."""
        v = self.vertices
        a, b, c = v[self.faces[:, 0]], v[self.faces[:, 1]], v[self.faces[:, 2]]
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)

    @cached_property
    def planes(self) -> tuple[np.ndarray, np.ndarray]:
        """The faces' planes: unit outward normals (F,3) and offsets (F,) [m], ``n . x <= d`` inside."""
        v, f = self.vertices, self.faces
        n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        return n, np.einsum("ij,ij->i", n, v[f[:, 0]])

    @property
    def bounds(self) -> np.ndarray:
        """Axis-aligned bounds (2,3) [m]: ``[min, max]``."""
        return np.stack([self.vertices.min(axis=0), self.vertices.max(axis=0)])
