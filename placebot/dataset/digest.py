"""Digests that say whether two builds of the dataset are the same, and if not, where they part.

- :func:`content_digest`: of every array of every pair file (names sorted, bytes as stored), so
  two builds with the same digest hold the same candidates, labels, features and clouds.
- :func:`surface_digest`: of a shape's outer surface (its triangles, vertices rounded to 1 nm).
  The surface is the boolean union of the convex parts computed by manifold3d, and its
  triangulation (not its geometry: the area is the same) differs between manifold3d versions
  (4.0.0 and 3.5.5 give rack-1 3596 and 3628 triangles). Seeded surface sampling picks
  triangles by their cumulative area, so another triangulation gives other points from the same
  seed: other surface locations of the candidates, other clouds, other features and labels. That
  is why a build on another machine can differ (docs/dataset.md, "Reproducing a build"); the
  shapes' surface digests tell at once whether it will.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from placebot.dataset.build import Job
from placebot.dataset.errors import DatasetError
from placebot.dataset.pairs import STUDY_PAIRS, Pair
from placebot.shapes.base import Shape


def file_digest(path: str | Path) -> str:
    """sha256 (32 hex) of one pair file's arrays, by name."""
    h = hashlib.sha256()
    try:
        with np.load(path, allow_pickle=False) as z:
            for k in sorted(z.files):
                a = np.ascontiguousarray(z[k])
                h.update(f"{k}|{a.dtype.str}|{a.shape}|".encode())
                h.update(a.tobytes())
    except (OSError, ValueError, EOFError) as exc:
        raise DatasetError(f"{str(path)!r} is not a readable pair file: {exc}") from exc
    return h.hexdigest()[:32]


def content_digest(
    data: str | Path, pairs: Sequence[Pair] = STUDY_PAIRS, splits: Sequence[str] = ("train", "test")
) -> tuple[str, dict[str, str]]:
    """The dataset's digest and each file's, over ``pairs`` x ``splits`` in that order."""
    d = Path(data)
    files: dict[str, str] = {}
    h = hashlib.sha256()
    for p in pairs:
        for s in splits:
            f = d / Job(p, s).filename
            if not f.is_file():
                raise DatasetError(f"no pair file {str(f)!r}; build it with 'placebot dataset build --out {d}'")
            files[f.name] = file_digest(f)
            h.update(f"{f.name}:{files[f.name]}\n".encode())
    return h.hexdigest()[:32], files


def surface_digest(shape: Shape) -> str:
    """sha256 (16 hex) of the shape's outer surface: triangles and vertices (rounded to 1 nm)."""
    m = shape.surface
    h = hashlib.sha256(np.ascontiguousarray(m.faces, dtype=np.int64).tobytes())
    h.update(np.ascontiguousarray(np.round(m.vertices, 9), dtype=np.float64).tobytes())
    return h.hexdigest()[:16]
