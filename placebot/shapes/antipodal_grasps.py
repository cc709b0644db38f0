"""Antipodal parallel-jaw grasps for any object made of convex parts (a mesh from the library).

A database object's grasps are designed with its family (:mod:`placebot.shapes.grasp_set`);
a mesh has no designer, so its grasps are sampled:

1. Points on the convex parts' faces, uniform by area (seeded). At a point ``p`` with outward
   normal ``n`` the closing line runs through the part along ``-n`` to where it leaves the
   part, at ``q`` with outward normal ``m``. The pair is antipodal when ``-m`` is within
   ``friction_deg`` of ``n`` (both contacts inside a friction cone about the closing line) and
   ``|p - q|`` plus the clearance fits the gripper's opening (5 cm).
2. For each antipodal pair, ``approaches`` approach directions all round the closing line.
3. Each candidate (closing ``y = n``, approach ``z``, tcp midway between ``p`` and ``q``) is then
   checked exactly as the database's grasps are (:func:`~placebot.shapes.grasp_set.measured_grasp`):
   the opening measured on the whole object over the fingers' patch (so neither finger plate
   closes inside another part), the tcp centred between the fingers, and the object kept out
   of the gripper's body and flange.
4. Candidates are tried best first (most nearly antipodal, approach from above, near the
   centre of mass) and kept when they differ from every kept grasp (tcp more than
   ``min_separation_m`` apart or approach more than ``min_turn_deg`` turned), up to ``count``.

Names: ``ap00``, ``ap01``, ... in that order; the first is the object's own grasp.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from placebot import validation
from placebot.geometry.convex import ConvexPart
from placebot.shapes.base import MAX_GRIPPER_OPENING_M, Grasp
from placebot.shapes.errors import ShapeError, ShapeParamsError
from placebot.shapes.grasp_set import measured_grasp


@dataclass(frozen=True)
class AntipodalSettings:
    """How grasps are sampled (see the module): ``samples`` contact points, ``approaches`` per
    pair, friction cone half-angle ``friction_deg`` [deg], ``clearance_m`` [m] added to the
    opening, at most ``count`` grasps kept, distinct by ``min_separation_m`` [m] or
    ``min_turn_deg`` [deg]; ``max_tries`` candidates measured at most."""

    samples: int = 600
    approaches: int = 8
    friction_deg: float = 15.0
    clearance_m: float = 0.01
    count: int = 24
    min_separation_m: float = 0.01
    min_turn_deg: float = 30.0
    max_tries: int = 400

    def __post_init__(self) -> None:
        for name in ("samples", "approaches", "count", "max_tries"):
            validation.check_int(self, name, 1, ShapeParamsError)
        validation.check_positive(
            self, "friction_deg", "min_separation_m", "min_turn_deg", error=ShapeParamsError, what="a positive number"
        )
        if not (math.isfinite(self.clearance_m) and 0.0 < self.clearance_m < MAX_GRIPPER_OPENING_M):
            raise ShapeParamsError(
                f"AntipodalSettings.clearance_m must be in (0, {MAX_GRIPPER_OPENING_M}) m, got {self.clearance_m!r}"
            )

    def to_json(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def _face_planes(part: ConvexPart) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    v, f = part.vertices, part.faces
    cr = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    area2 = np.linalg.norm(cr, axis=1)
    n = cr / np.maximum(area2, 1e-300)[:, None]
    return n, np.einsum("ij,ij->i", n, v[f[:, 0]]), area2 / 2.0


def antipodal_pairs(
    parts: Sequence[ConvexPart], settings: AntipodalSettings, seed: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Antipodal contact pairs on the parts: centres (K,3) [m], closing directions (K,3) (the
    first contact's outward normal), widths (K,) [m] and ``cos`` of the worse contact angle (K,)."""
    rng = np.random.default_rng(seed)
    planes = [_face_planes(p) for p in parts]
    areas = np.array([a.sum() for _, _, a in planes])
    which = rng.choice(len(parts), size=settings.samples, p=areas / areas.sum())
    cos_cone = math.cos(math.radians(settings.friction_deg))
    limit = MAX_GRIPPER_OPENING_M - settings.clearance_m
    out_c, out_y, out_w, out_q = [], [], [], []
    for k, part in enumerate(parts):
        m = int((which == k).sum())
        if m == 0:
            continue
        n, d, a = planes[k]
        face = rng.choice(len(a), size=m, p=a / a.sum())
        r1, r2 = rng.random(m), rng.random(m)
        s = np.sqrt(r1)
        tri = part.vertices[part.faces[face]]
        p = (1 - s)[:, None] * tri[:, 0] + (s * (1 - r2))[:, None] * tri[:, 1] + (s * r2)[:, None] * tri[:, 2]
        nn = n[face]
        u = -nn  # into the part
        nu = u @ n.T  # (m,F)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (d[None, :] - p @ n.T) / nu
        t = np.where(nu > 1e-9, t, np.inf)
        exit_face = np.argmin(t, axis=1)
        width = t[np.arange(m), exit_face]
        cos_exit = (-n[exit_face] * nn).sum(axis=1)
        ok = np.isfinite(width) & (width > 1e-4) & (width <= limit) & (cos_exit >= cos_cone)
        out_c.append(p[ok] - nn[ok] * width[ok, None] / 2.0)
        out_y.append(nn[ok])
        out_w.append(width[ok])
        out_q.append(cos_exit[ok])
    if not out_c:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros(0)
    return np.concatenate(out_c), np.concatenate(out_y), np.concatenate(out_w), np.concatenate(out_q)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _frames(centre: np.ndarray, y: np.ndarray, approaches: int) -> list[np.ndarray]:
    """Tool frames with closing axis ``y`` and ``approaches`` approach directions about it."""
    helper = np.array([0.0, 0.0, 1.0]) if abs(y[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = _cross(y, helper)
    e1 /= np.linalg.norm(e1)
    e2 = _cross(y, e1)
    out = []
    for j in range(approaches):
        a = 2.0 * math.pi * j / approaches
        z = math.cos(a) * e1 + math.sin(a) * e2
        T = np.eye(4)
        T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = _cross(y, z), y, z, centre
        out.append(T)
    return out


def _near(T: np.ndarray, kept: Sequence[Grasp], separation_m: float, cos_turn: float) -> bool:
    """Whether a kept grasp's tcp is within ``separation_m`` of ``T``'s with an approach turned
    less than the angle of ``cos_turn``."""
    return any(
        np.linalg.norm(T[:3, 3] - k.T_object_tcp[:3, 3]) < separation_m and T[:3, 2] @ k.T_object_tcp[:3, 2] > cos_turn
        for k in kept
    )


def antipodal_grasps(
    parts: Sequence[ConvexPart], com_m: np.ndarray, settings: AntipodalSettings | None = None, seed: int = 0
) -> tuple[Grasp, ...]:
    """Grasps for an object of ``parts`` with centre of mass ``com_m`` (3,) [m] (see the
    module), best first; same seed, same grasps. :class:`ShapeError` when none fits."""
    st = settings or AntipodalSettings()
    centres, ys, widths, quality = antipodal_pairs(parts, st, seed)
    if len(centres) == 0:
        raise ShapeError(
            f"no antipodal grasp fits the gripper: no two opposite faces of the object are less than "
            f"{MAX_GRIPPER_OPENING_M - st.clearance_m:.3f} m apart within a {st.friction_deg:g} deg friction cone"
        )
    lo = np.min([p.bounds[0] for p in parts], axis=0)
    hi = np.max([p.bounds[1] for p in parts], axis=0)
    size = float(np.linalg.norm(hi - lo))
    cands = []
    for i in range(len(centres)):
        for T in _frames(centres[i], ys[i], st.approaches):
            top = -T[2, 2]  # approach pointing down the object's z: from above
            score = quality[i] + 0.5 * top - np.linalg.norm(centres[i] - com_m) / size
            cands.append((-round(float(score), 9), i, T))
    cands.sort(key=lambda c: (c[0], c[1]))
    kept: list[Grasp] = []
    cos_turn = math.cos(math.radians(st.min_turn_deg))
    for tries, (_, _, T) in enumerate(cands):
        if len(kept) >= st.count or tries >= st.max_tries:
            break
        if _near(T, kept, st.min_separation_m, cos_turn):
            continue
        g = measured_grasp(parts, T, f"ap{len(kept):02d}", st.clearance_m)
        if g is None or _near(g.T_object_tcp, kept, st.min_separation_m, cos_turn):
            continue
        kept.append(g)
    if not kept:
        raise ShapeError(
            f"no antipodal grasp fits the gripper: {len(centres)} antipodal contact pairs, but at each the "
            "fingers would close on more than the gripper opens or the object would enter the gripper's body"
        )
    return tuple(kept)
