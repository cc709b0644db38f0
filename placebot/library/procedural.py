"""Procedurally generated meshes for the larger study: objects the project did not design.

Ten kinds of varied topology, each with its dimensions drawn from a seed: with a handle (a
cup and its ring handle), with holes (a torus, a block with a bored hole, a washer, a square
frame), with thin parts (an L bracket, a thin-walled bowl, a fin on a rod), and solids of
several parts (a dumbbell, a bent hook of capsules). Every mesh is the boolean union or
difference of trimesh primitives (exact, closed: ``manifold``), in metres, z up, small
enough for the 5 cm gripper to hold somewhere. ``mesh_set(count, seed)`` cycles through the
kinds, so any 10 consecutive meshes hold every kind once; the same seed gives the same meshes.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import trimesh
from trimesh.creation import annulus, box, capsule, cylinder, icosphere, torus

Rng = np.random.Generator


def _union(parts: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    return trimesh.boolean.union(parts, engine="manifold")


def _diff(a: trimesh.Trimesh, b: trimesh.Trimesh) -> trimesh.Trimesh:
    return trimesh.boolean.difference([a, b], engine="manifold")


def _moved(m: trimesh.Trimesh, xyz: tuple[float, float, float], axis: str | None = None) -> trimesh.Trimesh:
    m = m.copy()
    if axis == "x":
        m.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    elif axis == "y":
        m.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    m.apply_translation(xyz)
    return m


def cup(r: Rng) -> trimesh.Trimesh:
    """A cup with a ring handle (a handle and a hole through it)."""
    rad, h, wall = r.uniform(0.025, 0.04), r.uniform(0.06, 0.11), r.uniform(0.003, 0.006)
    outer = cylinder(radius=rad, height=h, sections=48)
    inner = _moved(cylinder(radius=rad - wall, height=h, sections=48), (0, 0, wall))
    hr = r.uniform(0.35, 0.45) * h
    handle = _moved(torus(hr, r.uniform(0.004, 0.007), major_sections=32, minor_sections=12), (rad, 0, 0), "y")
    return _union([_diff(outer, inner), handle])


def ring(r: Rng) -> trimesh.Trimesh:
    """A torus lying flat (a hole)."""
    return torus(r.uniform(0.025, 0.06), r.uniform(0.005, 0.012), major_sections=48, minor_sections=16)


def bored_block(r: Rng) -> trimesh.Trimesh:
    """A block with a hole bored through it."""
    e = (r.uniform(0.03, 0.045), r.uniform(0.05, 0.12), r.uniform(0.03, 0.08))
    hole = cylinder(radius=r.uniform(0.25, 0.4) * min(e[1], e[2]), height=0.3, sections=32)
    return _diff(box(extents=e), _moved(hole, (0, 0, 0), "x"))


def washer(r: Rng) -> trimesh.Trimesh:
    """A flat washer (a thin part with a hole)."""
    ro = r.uniform(0.03, 0.07)
    return annulus(r_min=ro * r.uniform(0.3, 0.6), r_max=ro, height=r.uniform(0.004, 0.01), sections=48)


def frame(r: Rng) -> trimesh.Trimesh:
    """A square picture frame standing up (a large hole)."""
    w, t, d = r.uniform(0.08, 0.16), r.uniform(0.008, 0.018), r.uniform(0.01, 0.03)
    outer = box(extents=(w, d, w))
    return _diff(outer, box(extents=(w - 2 * t, 0.2, w - 2 * t)))


def bracket(r: Rng) -> trimesh.Trimesh:
    """An L bracket of two thin plates."""
    a, b, t, w = r.uniform(0.05, 0.12), r.uniform(0.04, 0.1), r.uniform(0.003, 0.008), r.uniform(0.02, 0.045)
    return _union(
        [_moved(box(extents=(a, w, t)), (a / 2, 0, t / 2)), _moved(box(extents=(t, w, b)), (t / 2, 0, b / 2))]
    )


def bowl(r: Rng) -> trimesh.Trimesh:
    """A thin-walled hemispherical bowl on a foot ring."""
    rad, wall = r.uniform(0.035, 0.07), r.uniform(0.003, 0.006)
    shell = _diff(icosphere(subdivisions=3, radius=rad), icosphere(subdivisions=3, radius=rad - wall))
    cut = _diff(shell, _moved(box(extents=(3 * rad, 3 * rad, 2 * rad)), (0, 0, rad)))
    foot = _moved(annulus(r_min=0.35 * rad, r_max=0.5 * rad, height=0.006, sections=32), (0, 0, -rad + 0.002))
    return _union([cut, foot])


def finned_rod(r: Rng) -> trimesh.Trimesh:
    """A rod with a thin fin along part of it."""
    L, rr = r.uniform(0.1, 0.2), r.uniform(0.006, 0.012)
    rod = _moved(cylinder(radius=rr, height=L, sections=24), (0, 0, 0), "x")
    fin = _moved(box(extents=(0.5 * L, 0.003, r.uniform(0.02, 0.045))), (r.uniform(-0.2, 0.2) * L, 0, rr))
    return _union([rod, fin])


def dumbbell(r: Rng) -> trimesh.Trimesh:
    """Two balls on a bar."""
    L, rb, rr = r.uniform(0.08, 0.16), r.uniform(0.015, 0.03), r.uniform(0.005, 0.01)
    bar = _moved(cylinder(radius=rr, height=L, sections=24), (0, 0, 0), "x")
    balls = [_moved(icosphere(subdivisions=2, radius=rb), (s * L / 2, 0, 0)) for s in (-1, 1)]
    return _union([bar, *balls])


def hook(r: Rng) -> trimesh.Trimesh:
    """A bent hook of three capsules (a crook)."""
    L, w, rr = r.uniform(0.08, 0.15), r.uniform(0.03, 0.05), r.uniform(0.005, 0.009)
    shaft = capsule(height=L, radius=rr, count=[16, 16])
    top = _moved(capsule(height=w, radius=rr, count=[16, 16]), (w / 2, 0, L / 2), "x")
    tip = _moved(capsule(height=0.4 * L, radius=rr, count=[16, 16]), (w, 0, L / 2 - 0.2 * L))
    return _union([shaft, top, tip])


KINDS: tuple[tuple[str, Callable[[Rng], trimesh.Trimesh]], ...] = (
    ("cup", cup),
    ("ring", ring),
    ("bored-block", bored_block),
    ("washer", washer),
    ("frame", frame),
    ("bracket", bracket),
    ("bowl", bowl),
    ("finned-rod", finned_rod),
    ("dumbbell", dumbbell),
    ("hook", hook),
)


def mesh_set(count: int, seed: int = 0) -> list[tuple[str, trimesh.Trimesh]]:
    """``count`` meshes named ``gen-<kind>-<k>``, kinds in turn (see the module)."""
    out = []
    for i in range(count):
        kind, make = KINDS[i % len(KINDS)]
        rng = np.random.default_rng([seed, i])
        m = make(rng)
        m.apply_translation(-m.bounds.mean(axis=0))
        out.append((f"gen-{kind}-{i // len(KINDS):02d}", m))
    return out
