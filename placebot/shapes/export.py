"""Export a shape: the whole surface, each convex part, and its description."""

from __future__ import annotations

from pathlib import Path

import trimesh

from placebot.io.atomic import check_writable_dir, write_json_atomic, write_text_atomic
from placebot.shapes.base import Shape


def _obj_text(mesh: trimesh.Trimesh, header: str) -> str:
    lines = [f"# {header}"]
    lines += [f"v {x:.9f} {y:.9f} {z:.9f}" for x, y, z in mesh.vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in mesh.faces]
    return "\n".join(lines) + "\n"


def export_shape(shape: Shape, out: str | Path) -> list[Path]:
    """Write ``NAME.obj`` (outer surface), ``NAME_part_KK.obj`` (convex parts, same frame) and
    ``NAME.json`` (parameters, mass, frame, grasp) into ``out``; returns the paths written."""
    d = check_writable_dir(out)
    written = [write_text_atomic(d / f"{shape.name}.obj", _obj_text(shape.surface, f"{shape.name}: outer surface [m]"))]
    for k, part in enumerate(shape.parts):
        mesh = trimesh.Trimesh(part.vertices, part.faces, process=False)
        written.append(
            write_text_atomic(
                d / f"{shape.name}_part_{k:02d}.obj", _obj_text(mesh, f"{shape.name}: convex part {k} {part.name}")
            )
        )
    doc = shape.to_json()
    doc["files"] = {"surface": f"{shape.name}.obj", "parts": [p.name for p in written[1:]]}
    written.append(write_json_atomic(d / f"{shape.name}.json", doc))
    return written
