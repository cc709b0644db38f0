"""A checked mesh as convex parts, once: itself when convex, else CoACD on the mesh (first
simplified by quadric decimation to ``decompose_max_triangles`` when it has more: the
decomposition's concavity measure does not need a finer surface, and its time grows with the
triangle count). The settings and the library versions are returned to be recorded."""

from __future__ import annotations

import importlib.metadata
import logging
import time
from dataclasses import dataclass, field

import numpy as np
import trimesh

from placebot.geometry.convex import ConvexPart
from placebot.geometry.errors import GeometryError
from placebot.library.config import LibraryConfig
from placebot.library.errors import MeshRejectedError

log = logging.getLogger(__name__)


@dataclass
class Decomposition:
    """Convex parts and how they were made (``record``: JSON-ready)."""

    parts: list[ConvexPart]
    record: dict = field(default_factory=dict)


def _version(pkg: str) -> str:
    try:
        return importlib.metadata.version(pkg)
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def simplify(mesh: trimesh.Trimesh, target: int) -> trimesh.Trimesh:
    """``mesh`` decimated to about ``target`` triangles (Open3D's quadric decimation); the
    mesh itself when it has no more."""
    if len(mesh.faces) <= target:
        return mesh
    import open3d as o3d

    om = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(mesh.vertices), o3d.utility.Vector3iVector(mesh.faces))
    s = om.simplify_quadric_decimation(target_number_of_triangles=int(target))
    out = trimesh.Trimesh(np.asarray(s.vertices), np.asarray(s.triangles), process=True)
    return out if out.is_watertight and out.volume > 0 else mesh


def decompose(mesh: trimesh.Trimesh, name: str, cfg: LibraryConfig) -> Decomposition:
    """The convex parts of a checked mesh (see the module)."""
    t0 = time.perf_counter()
    if mesh.is_convex:
        parts = [ConvexPart.from_points(mesh.vertices, f"{name}_00")]
        return Decomposition(parts, {"method": "convex hull (the mesh is convex)", "time_s": time.perf_counter() - t0})
    import coacd

    small = simplify(mesh, cfg.decompose_max_triangles)
    settings = cfg.coacd_settings()
    coacd.set_log_level("error")
    raw = coacd.run_coacd(
        coacd.Mesh(np.asarray(small.vertices, float), np.asarray(small.faces, np.int64)),
        **settings,
    )
    parts = []
    for k, (v, _f) in enumerate(raw):
        try:
            parts.append(ConvexPart.from_points(np.asarray(v, float), f"{name}_{len(parts):02d}"))
        except GeometryError:
            log.debug("dropping degenerate CoACD part %d of %s", k, name)
    if not parts:
        raise MeshRejectedError(f"mesh {name!r}: the convex decomposition produced no solid part")
    record = {
        "method": "CoACD",
        "coacd_version": _version("coacd"),
        "settings": settings,
        "triangles_decomposed": len(small.faces),
        "simplified_from": len(mesh.faces) if len(small.faces) < len(mesh.faces) else None,
        "parts": len(parts),
        "time_s": time.perf_counter() - t0,
    }
    log.info("%s: %d convex parts in %.1f s", name, len(parts), record["time_s"])
    return Decomposition(parts, record)
