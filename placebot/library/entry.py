"""Making one library entry from a mesh file: check, decompose once, mass properties, grasps,
surface points, preview; the files' bytes and the manifest, all in memory until written.

Deterministic: the same file and settings give the same files, byte for byte (only the
manifest's ``timings_s`` differ); the entry's ``digest`` covers everything but those timings.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from placebot.features import FeatureConfig, point_clouds
from placebot.io.atomic import npz_bytes
from placebot.library.config import LibraryConfig
from placebot.library.decompose import decompose
from placebot.library.errors import LibraryError, MeshRejectedError
from placebot.library.mesh_check import UP_AXES, check_mesh
from placebot.render.shape_preview import preview_png
from placebot.shapes.antipodal_grasps import AntipodalSettings, antipodal_grasps
from placebot.shapes.base import KINDS, Kind, Shape
from placebot.shapes.errors import ShapeError
from placebot.shapes.library_shape import (
    FORMAT_VERSION,
    GRASPS,
    PARTS,
    POINTS,
    PREVIEW,
    SURFACE,
    check_name,
    pack_parts,
)
from placebot.shapes.registry import families

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class AddRequest:
    """What ``placebot library add`` was asked: a name, a mesh file, the kind, the scale [-]
    (file units to metres), at most one of mass [kg] and density [kg/m^3], the file's up axis."""

    name: str
    mesh: Path
    kind: Kind = "object"
    scale: float = 1.0
    mass_kg: float | None = None
    density_kg_m3: float | None = None
    up_axis: str = "z"

    def __post_init__(self) -> None:
        check_name(self.name)
        if self.name in families():
            raise LibraryError(f"{self.name!r} is a database shape's name; give the library entry another name")
        if self.kind not in KINDS:
            raise LibraryError(f"unknown kind {self.kind!r}; valid: {', '.join(KINDS)}")
        if self.up_axis not in UP_AXES:
            raise LibraryError(f"unknown up axis {self.up_axis!r}; valid: {', '.join(UP_AXES)}")
        if self.mass_kg is not None and self.density_kg_m3 is not None:
            raise LibraryError("give --mass or --density, not both")
        for what, v in (("--mass", self.mass_kg), ("--density", self.density_kg_m3)):
            if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise LibraryError(f"{what} must be a positive finite number, got {v!r}")
        if self.kind == "area" and (self.mass_kg is not None or self.density_kg_m3 is not None):
            raise LibraryError("an area is static: it takes no --mass or --density")


@dataclass
class Entry:
    """An entry ready to be written: file name -> bytes, and the manifest."""

    name: str
    files: dict[str, bytes]
    manifest: dict[str, Any]


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sample_points(shape: Shape, seed: int) -> np.ndarray:
    """The shape's surface points as the study samples them (the features' sampler, so that a
    change of the study's sampling reaches the library through this one call) [m]."""
    obj_pts, area_pts = point_clouds(shape, shape, FeatureConfig(), seed)
    return obj_pts if shape.kind == "object" else area_pts


def _density(req: AddRequest, volume_m3: float, cfg: LibraryConfig) -> tuple[float, str]:
    if req.mass_kg is not None:
        return req.mass_kg / volume_m3, "mass given"
    if req.density_kg_m3 is not None:
        return float(req.density_kg_m3), "density given"
    return cfg.default_density_kg_m3, "default density (library.default_density_kg_m3)"


def _with(shape: Shape, **changes: Any) -> Shape:
    """``shape`` with ``changes``, keeping its computed surface (the union of its parts)."""
    out = dataclasses.replace(shape, **changes)
    out.__dict__["surface"] = shape.surface
    return out


def _grasp_arrays(shape: Shape) -> dict[str, np.ndarray]:
    return {
        "T_object_tcp": np.stack([g.T_object_tcp for g in shape.grasps]).astype(np.float64),
        "width_m": np.array([g.width_m for g in shape.grasps], np.float64),
        "names": np.array([g.name for g in shape.grasps]),
    }


def build_entry(req: AddRequest, cfg: LibraryConfig) -> Entry:
    """The entry for ``req`` (see the module); :class:`MeshRejectedError` for a mesh that
    cannot enter the library, with what is wrong."""
    t = {"start": time.perf_counter()}
    source = Path(req.mesh)
    checked = check_mesh(source, req.kind, req.scale, req.up_axis, cfg)
    t["check"] = time.perf_counter()
    dec = decompose(checked.mesh, req.name, cfg)
    t["decompose"] = time.perf_counter()
    base = Shape(
        name=req.name,
        kind=req.kind,
        parts=tuple(dec.parts),
        params={"library": req.name},
        frame="the mesh file's frame, scaled and turned z up (metres)",
        density_kg_m3=1.0 if req.kind == "object" else None,
    )
    try:
        volume = base.volume_m3
    except (ShapeError, ValueError) as exc:
        raise MeshRejectedError(f"mesh {source.name!r}: the union of its convex parts is not a solid ({exc})") from exc
    files: dict[str, bytes] = {PARTS: npz_bytes(**pack_parts(dec.parts))}
    mass: dict[str, Any] = {}
    shape = base
    grasp_record: dict[str, Any] = {}
    if req.kind == "object":
        density, how = _density(req, volume, cfg)
        shape = _with(base, density_kg_m3=density)
        m = shape.mass_kg
        if not cfg.min_mass_kg <= m <= cfg.max_mass_kg:
            raise MeshRejectedError(
                f"object {req.name!r} would weigh {m:.4g} kg ({volume * 1e6:.1f} cm^3 at {density:.4g} kg/m^3); "
                f"the library takes {cfg.min_mass_kg:g}-{cfg.max_mass_kg:g} kg (the arm's payload): check --scale, "
                "--mass or --density"
            )
        mass = {
            "mass_kg": m,
            "density_kg_m3": density,
            "how": how,
            "volume_m3": volume,
            "com_m": shape.com_m.tolist(),
            "inertia_kg_m2": shape.inertia_kg_m2.tolist(),
        }
        gs = AntipodalSettings()
        try:
            grasps = antipodal_grasps(shape.parts, shape.com_m, gs, cfg.grasp_seed)
        except ShapeError as exc:
            raise MeshRejectedError(f"object {req.name!r} cannot be held by the 5 cm gripper: {exc}") from exc
        shape = _with(shape, grasps=grasps)
        files[GRASPS] = npz_bytes(**_grasp_arrays(shape))
        grasp_record = {"count": len(grasps), "method": "antipodal", "seed": cfg.grasp_seed, "settings": gs.to_json()}
    t["grasps"] = time.perf_counter()
    surf = shape.surface
    files[SURFACE] = npz_bytes(vertices=np.asarray(surf.vertices, np.float64), faces=np.asarray(surf.faces, np.int64))
    pts = sample_points(shape, cfg.points_seed)
    files[POINTS] = npz_bytes(points=pts.astype(np.float32))
    area_cm2 = float(surf.area) * 1e4
    t["points"] = time.perf_counter()
    files[PREVIEW] = preview_png(shape, cfg.preview_px)
    t["preview"] = time.perf_counter()
    content = {
        "format_version": FORMAT_VERSION,
        "name": req.name,
        "kind": req.kind,
        "frame": shape.frame,
        "source": {
            "file": source.name,
            "sha256": _sha256(source.read_bytes()),
            "triangles": checked.source_triangles,
            "scale": float(req.scale),
            "up_axis": req.up_axis,
            "repairs": checked.repairs,
        },
        "bounds_m": shape.bounds.tolist(),
        "surface": {"triangles": len(surf.faces), "area_m2": float(surf.area), "volume_m3": volume},
        "decomposition": {k: v for k, v in dec.record.items() if k != "time_s"},
        "mass": mass,
        "grasps": grasp_record,
        "points": {
            "count": len(pts),
            "per_cm2": len(pts) / area_cm2,
            "seed": cfg.points_seed,
            "sampler": "placebot.features.point_clouds",
        },
        "files": {k: _sha256(v) for k, v in sorted(files.items())},
    }
    digest = _sha256(json.dumps(content, sort_keys=True).encode())[:32]
    names = ("check", "decompose", "grasps", "points", "preview")
    prev = t["start"]
    timings = {}
    for n in names:
        timings[n] = round(t[n] - prev, 3)
        prev = t[n]
    manifest = content | {"digest": digest, "timings_s": timings}
    return Entry(req.name, files, manifest)
