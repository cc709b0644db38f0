"""The checks a mesh passes before it enters the library, and the repairs it may get.

In order: the file (a known format, present, not empty, not larger than ``max_file_mb``), its
contents (readable, triangles, at most ``max_triangles``, finite coordinates), the scale and
up axis applied, then the topology: no edge shared by more than two triangles (non-manifold),
closed (watertight) or closed by the repairs below, a positive volume, and a sane size (largest
extent in ``[min_extent_m, max_object_extent_m or max_area_extent_m]``, thinnest extent at
least ``min_thickness_m``). Repairs, each recorded: duplicate vertices merged, degenerate and
duplicate triangles dropped, holes filled, windings made consistent and outward.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from placebot.library.config import LibraryConfig
from placebot.library.errors import MeshRejectedError
from placebot.shapes.base import Kind
from placebot.shapes.mesh_shape import MESH_SUFFIXES

log = logging.getLogger(__name__)

UP_AXES: tuple[str, ...] = ("z", "y", "x", "-z", "-y", "-x")
"""Which axis of the mesh file points up; it becomes the shape's +z."""


@dataclass
class CheckedMesh:
    """A mesh that passed: in metres, z up, closed, outward; with what was done to it."""

    mesh: trimesh.Trimesh
    source_triangles: int
    repairs: list[str] = field(default_factory=list)


def up_rotation(up_axis: str) -> np.ndarray:
    """The rotation (3,3) taking the mesh's ``up_axis`` to +z (right-handed, a quarter or half turn)."""
    R = {
        "z": np.eye(3),
        "y": np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]),  # +y -> +z
        "x": np.array([[0.0, 0, -1], [0, 1, 0], [1, 0, 0]]),  # +x -> +z
        "-z": np.array([[1.0, 0, 0], [0, -1, 0], [0, 0, -1]]),
        "-y": np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]]),
        "-x": np.array([[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]]),
    }
    if up_axis not in R:
        raise MeshRejectedError(f"unknown up axis {up_axis!r}; valid: {', '.join(UP_AXES)}")
    return R[up_axis]


def _check_file(p: Path, cfg: LibraryConfig) -> None:
    if p.suffix.lower() not in MESH_SUFFIXES:
        raise MeshRejectedError(
            f"{str(p)!r}: unsupported mesh format {p.suffix!r}; accepted: {', '.join(MESH_SUFFIXES)}"
        )
    if not p.is_file():
        raise MeshRejectedError(f"mesh file {str(p)!r} does not exist")
    size = p.stat().st_size
    if size == 0:
        raise MeshRejectedError(f"mesh file {str(p)!r} is empty (0 bytes)")
    if size > cfg.max_file_mb * 1e6:
        raise MeshRejectedError(
            f"mesh file {str(p)!r} is too large: {size / 1e6:.1f} MB, the library takes at most "
            f"{cfg.max_file_mb:g} MB (library.max_file_mb); simplify the mesh first"
        )


def _read(p: Path, cfg: LibraryConfig) -> trimesh.Trimesh:
    try:
        mesh = trimesh.load(str(p), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for corrupt files
        raise MeshRejectedError(f"mesh file {str(p)!r} is corrupt: it could not be read ({exc})") from exc
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshRejectedError(
            f"mesh file {str(p)!r} is corrupt or empty: it holds no triangles; expected a closed triangle mesh"
        )
    if len(mesh.faces) > cfg.max_triangles:
        raise MeshRejectedError(
            f"mesh file {str(p)!r} is too large: {len(mesh.faces)} triangles, the library takes at most "
            f"{cfg.max_triangles} (library.max_triangles); simplify the mesh first"
        )
    if not np.all(np.isfinite(mesh.vertices)):
        raise MeshRejectedError(f"mesh file {str(p)!r} has non-finite vertex coordinates (NaN or inf)")
    return mesh


def fill_holes(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """``mesh`` with each boundary loop closed by a fan of triangles about the loop's centroid
    (wound like its neighbours); the mesh itself when a boundary is not a simple loop."""
    f = np.asarray(mesh.faces)
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    key = np.sort(directed, axis=1)
    _, inv, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    boundary = directed[counts[inv.ravel()] == 1]
    nxt: dict[int, int] = {}
    for a, b in boundary.tolist():
        if b in nxt:  # two boundary edges leave one vertex: not a simple loop
            return mesh
        nxt[b] = a  # the fill runs against the boundary's direction
    verts = [np.asarray(mesh.vertices)]
    faces = [f]
    n = len(mesh.vertices)
    while nxt:
        start, cur = nxt.popitem()
        loop = [start]
        while cur != start:
            loop.append(cur)
            if cur not in nxt:  # an open chain, not a loop
                return mesh
            cur = nxt.pop(cur)
        if len(loop) < 3:
            return mesh
        verts.append(np.asarray(mesh.vertices)[loop].mean(axis=0, keepdims=True))
        ring = np.array(loop + loop[:1])
        faces.append(np.column_stack([ring[:-1], ring[1:], np.full(len(loop), n)]))
        n += 1
    return trimesh.Trimesh(np.vstack(verts), np.vstack(faces), process=False)


def _topology(mesh: trimesh.Trimesh, name: str, repairs: list[str]) -> trimesh.Trimesh:
    n0 = len(mesh.vertices)
    mesh.merge_vertices()
    if len(mesh.vertices) < n0:
        repairs.append(f"merged {n0 - len(mesh.vertices)} duplicate vertices")
    f0 = len(mesh.faces)
    mesh.update_faces(mesh.nondegenerate_faces())
    mesh.update_faces(mesh.unique_faces())
    mesh.remove_unreferenced_vertices()
    if len(mesh.faces) < f0:
        repairs.append(f"dropped {f0 - len(mesh.faces)} degenerate or duplicate triangles")
    if len(mesh.faces) < 4:
        raise MeshRejectedError(f"mesh {name!r} is empty: fewer than 4 triangles remain after cleaning")
    _, counts = np.unique(mesh.edges_sorted, axis=0, return_counts=True)
    shared = int((counts > 2).sum())
    if shared:
        raise MeshRejectedError(
            f"mesh {name!r} is non-manifold: {shared} edges are shared by more than two triangles; "
            "expected a closed surface where every edge joins exactly two triangles"
        )
    if not mesh.is_watertight:
        open_edges = int((counts == 1).sum())
        mesh = fill_holes(mesh)
        if not mesh.is_watertight:
            raise MeshRejectedError(
                f"mesh {name!r} is not closed: {open_edges} open edges, and filling its holes did not close it; "
                "expected a watertight solid"
            )
        repairs.append(f"filled holes ({open_edges} open edges)")
    if not mesh.is_winding_consistent:
        trimesh.repair.fix_winding(mesh)
        repairs.append("made the triangles' winding consistent")
    if mesh.volume < 0:
        mesh.invert()
        repairs.append("turned the triangles outward")
    if not mesh.is_volume or mesh.volume <= 0:
        raise MeshRejectedError(f"mesh {name!r} does not enclose a volume; expected a closed solid")
    return mesh


def _size(mesh: trimesh.Trimesh, name: str, kind: Kind, scale: float, cfg: LibraryConfig) -> None:
    ext = np.ptp(mesh.vertices, axis=0)
    hi = cfg.max_object_extent_m if kind == "object" else cfg.max_area_extent_m
    largest, thinnest = float(ext.max()), float(ext.min())
    if largest > hi:
        hint = " (millimetres? try --scale 0.001)" if largest * 0.001 >= cfg.min_extent_m else ""
        raise MeshRejectedError(
            f"mesh {name!r} is too large: {largest:.3g} m across at scale {scale:g}; an {kind} may be at "
            f"most {hi:g} m across{hint}"
        )
    if largest < cfg.min_extent_m:
        hint = " (metres given in another unit? try --scale)" if largest > 0 else ""
        raise MeshRejectedError(
            f"mesh {name!r} is too small: {largest:.3g} m across at scale {scale:g}; at least "
            f"{cfg.min_extent_m:g} m{hint}"
        )
    if thinnest < cfg.min_thickness_m:
        raise MeshRejectedError(
            f"mesh {name!r} is too thin: {thinnest * 1000:.2f} mm along its thinnest axis; at least "
            f"{cfg.min_thickness_m * 1000:.1f} mm (thinner solids tunnel in the simulation)"
        )


def check_mesh(path: str | Path, kind: Kind, scale: float, up_axis: str, cfg: LibraryConfig) -> CheckedMesh:
    """Read, check and repair the mesh at ``path`` (see the module); :class:`MeshRejectedError`
    naming what is wrong and what is accepted otherwise."""
    p = Path(path)
    if not (isinstance(scale, (int, float)) and np.isfinite(scale) and scale > 0):
        raise MeshRejectedError(f"--scale must be a positive finite number, got {scale!r}")
    R = up_rotation(up_axis)
    _check_file(p, cfg)
    mesh = _read(p, cfg)
    source_triangles = len(mesh.faces)
    mesh = trimesh.Trimesh(np.asarray(mesh.vertices, float) * float(scale) @ R.T, np.asarray(mesh.faces), process=False)
    repairs: list[str] = []
    mesh = _topology(mesh, p.name, repairs)
    _size(mesh, p.name, kind, float(scale), cfg)
    for r in repairs:
        log.info("%s: %s", p.name, r)
    return CheckedMesh(mesh=mesh, source_triangles=source_triangles, repairs=repairs)
