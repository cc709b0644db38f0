"""Any OBJ/STL/PLY mesh as an object or a placing area.

The mesh is read with trimesh, checked (present, readable, non-empty, finite, with volume),
and split into convex parts: a convex mesh is one part; any other is decomposed with CoACD
(deterministic: fixed seed). Units are metres; the mesh frame is the shape's frame. Objects
get a default density (1000 kg/m^3, configurable) and no grasp.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import trimesh

from placebot.geometry.convex import ConvexPart
from placebot.geometry.errors import GeometryError
from placebot.shapes.base import KINDS, Kind, Shape
from placebot.shapes.errors import MeshLoadError, ShapeError

log = logging.getLogger(__name__)

MESH_SUFFIXES = (".obj", ".stl", ".ply")
DEFAULT_DENSITY_KG_M3 = 1000.0
COACD_THRESHOLD = 0.05
COACD_SEED = 0


def read_mesh(path: str | Path) -> trimesh.Trimesh:
    """Read one triangle mesh from ``path``; raise :class:`MeshLoadError` naming the problem."""
    p = Path(path)
    if p.suffix.lower() not in MESH_SUFFIXES:
        raise MeshLoadError(f"{str(p)!r}: unsupported mesh format {p.suffix!r}; accepted: {', '.join(MESH_SUFFIXES)}")
    if not p.is_file():
        raise MeshLoadError(f"mesh file {str(p)!r} does not exist")
    if p.stat().st_size == 0:
        raise MeshLoadError(f"mesh file {str(p)!r} is empty")
    try:
        mesh = trimesh.load(str(p), force="mesh", process=True)
    except Exception as exc:  # trimesh raises many types for corrupt files
        raise MeshLoadError(f"mesh file {str(p)!r} could not be read: {exc}") from exc
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0 or len(mesh.vertices) < 4:
        raise MeshLoadError(f"mesh file {str(p)!r} has no triangles; expected a closed triangle mesh")
    if not np.all(np.isfinite(mesh.vertices)):
        raise MeshLoadError(f"mesh file {str(p)!r} has non-finite vertex coordinates")
    if np.ptp(mesh.vertices, axis=0).min() <= 0:
        raise MeshLoadError(f"mesh file {str(p)!r} is flat (zero extent along an axis); expected a solid")
    return mesh


def convex_parts(mesh: trimesh.Trimesh, name: str) -> list[ConvexPart]:
    """The mesh as convex parts: itself when convex, else a CoACD decomposition."""
    try:
        if mesh.is_convex:
            return [ConvexPart.from_points(mesh.vertices, f"{name}_00")]
        import coacd

        coacd.set_log_level("error")
        parts = coacd.run_coacd(
            coacd.Mesh(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)),
            threshold=COACD_THRESHOLD,
            seed=COACD_SEED,
        )
        out = []
        for k, (v, _f) in enumerate(parts):
            try:
                out.append(ConvexPart.from_points(np.asarray(v), f"{name}_{k:02d}"))
            except GeometryError:
                log.debug("dropping a degenerate CoACD part %d of %s", k, name)
        if not out:
            raise MeshLoadError(f"mesh {name!r}: convex decomposition produced no solid part")
        return out
    except GeometryError as exc:
        raise MeshLoadError(f"mesh {name!r} is not a solid: {exc}") from exc


def load_mesh_shape(path: str | Path, kind: Kind = "object", density_kg_m3: float = DEFAULT_DENSITY_KG_M3) -> Shape:
    """A :class:`Shape` from a mesh file (metres, z up)."""
    if kind not in KINDS:
        raise ShapeError(f"unknown kind {kind!r}; valid: {KINDS}")
    p = Path(path)
    mesh = read_mesh(p)
    name = p.stem
    parts = convex_parts(mesh, name)
    log.info("loaded %s as %s with %d convex parts", p, kind, len(parts))
    return Shape(
        name=name,
        kind=kind,
        parts=tuple(parts),
        params={"file": str(p)},
        frame="the mesh file's own frame (metres, z up)",
        density_kg_m3=density_kg_m3 if kind == "object" else None,
        description=f"mesh loaded from {p.name}",
        source=str(p),
    )
