"""The shape database: a registry of families, looked up by name, plus meshes from files."""

from __future__ import annotations

import importlib
import logging
from functools import lru_cache
from pathlib import Path

from placebot.errors import choices
from placebot.shapes.base import Kind, Shape, ShapeFamily
from placebot.shapes.errors import UnknownShapeError
from placebot.shapes.library_shape import entry_names, has_entry, load_library_shape

log = logging.getLogger(__name__)

# The study's names, exactly as in the spec, in its order.
OBJECT_NAMES: tuple[str, ...] = ("plate", "mug", "martini", "bowl", "candy-cane", "disc", "spoon", "tuning-fork")
AREA_NAMES: tuple[str, ...] = ("rack-1", "rack-2", "rack-3", "flat", "pen-holder", "hook", "stemware-holder")
MESH_SUFFIXES: tuple[str, ...] = (".obj", ".stl", ".ply")

_FAMILY_MODULES = (
    "placebot.shapes.objects.plate",
    "placebot.shapes.objects.mug",
    "placebot.shapes.objects.martini",
    "placebot.shapes.objects.bowl",
    "placebot.shapes.objects.candy_cane",
    "placebot.shapes.objects.disc",
    "placebot.shapes.objects.spoon",
    "placebot.shapes.objects.tuning_fork",
    "placebot.shapes.areas.racks",
    "placebot.shapes.areas.flat",
    "placebot.shapes.areas.pen_holder",
    "placebot.shapes.areas.hook",
    "placebot.shapes.areas.stemware_holder",
)

_FAMILIES: dict[str, ShapeFamily] = {}


def register(family: ShapeFamily) -> ShapeFamily:
    """Add a family instance to the database (called by each family module)."""
    _FAMILIES[family.name] = family
    return family


def _load_all() -> None:
    if len(_FAMILIES) >= len(OBJECT_NAMES) + len(AREA_NAMES):
        return
    for mod in _FAMILY_MODULES:
        importlib.import_module(mod)


def families() -> dict[str, ShapeFamily]:
    """All families, objects first, in the spec's order."""
    _load_all()
    order = OBJECT_NAMES + AREA_NAMES
    return {n: _FAMILIES[n] for n in order if n in _FAMILIES} | {n: f for n, f in _FAMILIES.items() if n not in order}


def names(kind: Kind | None = None) -> tuple[str, ...]:
    """Registered names, optionally of one kind."""
    return tuple(n for n, f in families().items() if kind is None or f.kind == kind)


def get_family(name: str, kind: Kind | None = None) -> ShapeFamily:
    """The family called ``name``; raises :class:`UnknownShapeError` listing the valid names."""
    fams = families()
    fam = fams.get(name)
    if fam is None or (kind is not None and fam.kind != kind):
        valid = names(kind)
        what = f"{kind} " if kind else "shape "
        raise UnknownShapeError(
            f"unknown {what}name {name!r}; valid names: {choices(valid)}, or a mesh file ({', '.join(MESH_SUFFIXES)})"
        )
    return fam


@lru_cache(maxsize=64)
def _default_shape(name: str) -> Shape:
    return _FAMILIES[name].build()


def all_names(kind: Kind | None = None) -> tuple[str, ...]:
    """Database names, then the library's entries (``placebot library list``), of ``kind``."""
    own = names(kind)
    return own + tuple(n for n in entry_names(kind) if n not in own)


def get_shape(name_or_path: str, kind: Kind | None = None) -> Shape:
    """A shape by database name (built with default parameters), by library name (read from
    the library's cache) or from a mesh file path."""
    if Path(name_or_path).suffix.lower() in MESH_SUFFIXES:
        from placebot.shapes.mesh_shape import load_mesh_shape

        return load_mesh_shape(name_or_path, kind or "object")
    fam = families().get(name_or_path)
    if fam is None and has_entry(name_or_path):
        return load_library_shape(name_or_path, kind)
    try:
        fam = get_family(name_or_path, kind)
    except UnknownShapeError as exc:
        lib = entry_names(kind)
        if lib:
            raise UnknownShapeError(f"{exc}; library {kind or 'shape'}s: {choices(lib)}") from None
        raise
    return _default_shape(fam.name)
