"""A shape kept in the object and area library: read from its entry's cached files.

``placebot library add`` (:mod:`placebot.library`) checks a mesh once, decomposes it into
convex parts once and writes an entry folder ``<library>/<name>/``; this module reads such an
entry back as a :class:`~placebot.shapes.base.Shape` without redoing any of that work (the
parts, the surface their union makes and the grasps come from the cache). It lives in the
shape layer so that the shape registry can resolve library names without importing the
library's heavier writing side.

An entry folder holds:

- ``manifest.json``: name, kind, mass properties, the decomposition's settings, the digest;
- ``parts.npz``: the convex parts (vertices [m] and faces of each, concatenated with offsets);
- ``surface.npz``: the watertight surface of the union of the parts;
- ``points.npz``: surface points sampled at the study's fixed density;
- ``grasps.npz``: for an object, its antipodal grasps (``T_object_tcp``, ``width_m``, names);
- ``preview.png``: a picture of the shape (and its grasps).

The library folder: :func:`library_dir` (``$PLACEBOT_LIBRARY_DIR``, else
``$XDG_DATA_HOME/placebot/library``, else ``~/.local/share/placebot/library``), or the folder
given to :func:`set_library_dir` (the configuration's ``[library] dir``).
"""

from __future__ import annotations

import json
import os
import re
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from placebot.errors import choices
from placebot.geometry.convex import ConvexPart
from placebot.shapes.base import KINDS, Grasp, Kind, Shape
from placebot.shapes.errors import ShapeError, UnknownShapeError

LIBRARY_ENV = "PLACEBOT_LIBRARY_DIR"
"""Environment variable naming the library folder (inherited by worker processes)."""
MANIFEST = "manifest.json"
PARTS = "parts.npz"
SURFACE = "surface.npz"
POINTS = "points.npz"
GRASPS = "grasps.npz"
PREVIEW = "preview.png"
ENTRY_FILES: tuple[str, ...] = (MANIFEST, PARTS, SURFACE, POINTS, PREVIEW)
"""Files every entry has (an object also has :data:`GRASPS`)."""
FORMAT_VERSION = 1
NAME_RE = re.compile(r"^[a-z0-9][a-z0-9_-]{0,63}$")
NAME_RULE = "1-64 characters of lower-case letters, digits, '-' or '_', starting with a letter or digit"


class LibraryEntryError(ShapeError):
    """A library entry is missing, unreadable or of another format."""


def default_library_dir() -> Path:
    """``$PLACEBOT_LIBRARY_DIR``, else ``$XDG_DATA_HOME/placebot/library``, else
    ``~/.local/share/placebot/library``."""
    env = os.environ.get(LIBRARY_ENV)
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(xdg).expanduser() / "placebot" / "library"


def set_library_dir(path: str | Path | None) -> Path:
    """Use ``path`` as the library folder in this process and the processes it starts (it is
    exported as ``$PLACEBOT_LIBRARY_DIR``); None keeps the default. Returns the folder."""
    if path is not None:
        os.environ[LIBRARY_ENV] = str(Path(path).expanduser().resolve())
    read_entry.cache_clear()
    return library_dir()


def library_dir() -> Path:
    """The library folder in use."""
    return default_library_dir()


def check_name(name: str) -> str:
    """``name`` if it is a valid library name; :class:`ShapeError` saying the rule otherwise."""
    if not isinstance(name, str) or not NAME_RE.match(name):
        raise ShapeError(f"library name {name!r} is not valid: use {NAME_RULE}")
    return name


def has_entry(name: str, root: Path | None = None) -> bool:
    """Whether the library holds a complete entry called ``name``."""
    return bool(NAME_RE.match(name)) and ((root or library_dir()) / name / MANIFEST).is_file()


def entry_names(kind: Kind | None = None, root: Path | None = None) -> tuple[str, ...]:
    """Names of the complete entries in the library (of ``kind``, when given), sorted."""
    base = root or library_dir()
    if not base.is_dir():
        return ()
    out = []
    for d in sorted(base.iterdir()):
        if d.name.startswith(".") or not (d / MANIFEST).is_file():
            continue
        if kind is not None:
            try:
                if json.loads((d / MANIFEST).read_text())["kind"] != kind:
                    continue
            except (OSError, ValueError, KeyError):
                continue
        out.append(d.name)
    return tuple(out)


def read_manifest(name: str, root: Path | None = None) -> dict[str, Any]:
    """The manifest of entry ``name``; :class:`UnknownShapeError` listing the entries if absent."""
    base = root or library_dir()
    path = base / name / MANIFEST
    if not NAME_RE.match(name) or not path.is_file():
        raise UnknownShapeError(
            f"no library entry {name!r} in {str(base)!r}; entries: {choices(entry_names(root=base)) or 'none'}"
        )
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise LibraryEntryError(f"library entry {name!r}: {str(path)!r} is unreadable: {exc}") from exc
    if doc.get("format_version") != FORMAT_VERSION:
        raise LibraryEntryError(
            f"library entry {name!r} has format {doc.get('format_version')!r}, this placebot reads "
            f"{FORMAT_VERSION}; add it again ('placebot library remove {name}', then 'library add')"
        )
    return doc


def pack_parts(parts: tuple[ConvexPart, ...] | list[ConvexPart]) -> dict[str, np.ndarray]:
    """Convex parts as flat arrays (vertices, faces and the offset where each part starts)."""
    v_off = np.cumsum([0] + [len(p.vertices) for p in parts]).astype(np.int64)
    f_off = np.cumsum([0] + [len(p.faces) for p in parts]).astype(np.int64)
    return {
        "vertices": np.concatenate([p.vertices for p in parts]).astype(np.float64),
        "faces": np.concatenate([p.faces for p in parts]).astype(np.int64),
        "vertex_offsets": v_off,
        "face_offsets": f_off,
    }


def unpack_parts(z: Any, name: str) -> tuple[ConvexPart, ...]:
    """The inverse of :func:`pack_parts` (faces kept as stored: outward, as written)."""
    v, f, vo, fo = z["vertices"], z["faces"], z["vertex_offsets"], z["face_offsets"]
    return tuple(
        ConvexPart(vertices=v[vo[k] : vo[k + 1]].copy(), faces=f[fo[k] : fo[k + 1]].copy(), name=f"{name}_{k:02d}")
        for k in range(len(vo) - 1)
    )


def _load(path: Path, name: str) -> Any:
    try:
        return np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        raise LibraryEntryError(
            f"library entry {name!r}: {str(path)!r} is missing or corrupt ({exc}); add the entry again"
        ) from exc


@lru_cache(maxsize=256)
def read_entry(name: str, root: str, digest: str) -> Shape:
    """The entry as a shape (cached per digest: a re-added entry is read anew)."""
    base = Path(root)
    doc = read_manifest(name, base)
    kind = doc["kind"]
    d = base / name
    with _load(d / PARTS, name) as z:
        parts = unpack_parts(z, name)
    with _load(d / SURFACE, name) as z:
        surface = trimesh.Trimesh(z["vertices"], z["faces"], process=False)
    grasps: tuple[Grasp, ...] = ()
    if kind == "object":
        with _load(d / GRASPS, name) as z:
            grasps = tuple(
                Grasp(T_object_tcp=T.copy(), width_m=float(w), name=str(n))
                for T, w, n in zip(z["T_object_tcp"], z["width_m"], z["names"])
            )
    shape = Shape(
        name=name,
        kind=kind,
        parts=parts,
        params={"library": name, "digest": doc["digest"]},
        frame=doc.get("frame", "the mesh file's frame, scaled and turned z up (metres)"),
        density_kg_m3=doc["mass"]["density_kg_m3"] if kind == "object" else None,
        grasps=grasps,
        description=f"library {kind} from {doc['source']['file']}",
        source=f"library:{name}",
    )
    shape.__dict__["surface"] = surface  # the cached union: Shape.surface is a cached_property
    return shape


def load_library_shape(name: str, kind: Kind | None = None, root: Path | None = None) -> Shape:
    """Library entry ``name`` as a :class:`Shape`; :class:`UnknownShapeError` if there is none
    (of ``kind``, when given)."""
    if kind is not None and kind not in KINDS:
        raise ShapeError(f"unknown kind {kind!r}; valid: {KINDS}")
    base = root or library_dir()
    doc = read_manifest(name, base)
    if kind is not None and doc["kind"] != kind:
        raise UnknownShapeError(
            f"library entry {name!r} is an {doc['kind']}, not an {kind}; library {kind}s: "
            f"{choices(entry_names(kind, base)) or 'none'}"
        )
    return read_entry(name, str(base), doc["digest"])
