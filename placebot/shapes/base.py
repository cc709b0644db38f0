"""A shape: a union of convex parts with a canonical frame, physical properties and, for
objects, a set of pre-defined grasps (the family's own first; :mod:`placebot.shapes.grasp_set`).

Canonical frames (z up, metres) are documented per family; every object's model z axis is
its principal axis (the opening of a mug, bowl or glass; the normal of a plate or disc; the
long axis of a spoon, tuning fork or candy cane), which the preference rules refer to.
"""

from __future__ import annotations

import logging
from abc import ABC, abstractmethod
from dataclasses import asdict, dataclass, field, fields, is_dataclass
from functools import cached_property
from typing import Any, ClassVar, Literal

import numpy as np
import trimesh

from placebot import validation
from placebot.geometry.convex import ConvexPart
from placebot.shapes.errors import ShapeError, ShapeParamsError
from placebot.shapes.regions import Region

log = logging.getLogger(__name__)

Kind = Literal["object", "area"]
KINDS: tuple[Kind, ...] = ("object", "area")
MAX_GRIPPER_OPENING_M = 0.05
MIN_THICKNESS_M = 0.0012  # thinnest part the simulation handles without tunnelling [m]


@dataclass(frozen=True)
class Grasp:
    """A pre-defined grasp: the gripper's TCP pose in the object frame and its opening.

    TCP frame: z is the approach direction (from the gripper into the object), y is the
    closing direction of the two plates, the origin is midway between the fingertips.
    """

    T_object_tcp: np.ndarray
    width_m: float
    name: str = "default"

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ShapeParamsError(f"a grasp needs a non-empty name, got {self.name!r}")
        if not 0.0 < self.width_m <= MAX_GRIPPER_OPENING_M:
            raise ShapeParamsError(
                f"grasp width {self.width_m:.4f} m is outside (0, {MAX_GRIPPER_OPENING_M}] m, the gripper's opening"
            )

    def to_json(self) -> dict:
        return {"name": self.name, "T_object_tcp": np.asarray(self.T_object_tcp).tolist(), "width_m": self.width_m}


@dataclass(frozen=True, eq=False)
class Shape:
    """One object or placing area, built from a family's parameters or loaded from a mesh."""

    name: str
    kind: Kind
    parts: tuple[ConvexPart, ...]
    params: dict[str, Any]
    frame: str
    density_kg_m3: float | None = None
    grasps: tuple[Grasp, ...] = ()
    regions: dict[str, Region] = field(default_factory=dict)
    description: str = ""
    source: str = "family"

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ShapeError(f"shape {self.name!r} has kind {self.kind!r}; expected one of {KINDS}")
        if not self.parts:
            raise ShapeError(f"shape {self.name!r} has no convex parts")
        if self.kind == "object" and (self.density_kg_m3 is None or self.density_kg_m3 <= 0):
            raise ShapeError(f"object {self.name!r} needs a positive density, got {self.density_kg_m3}")
        names = [g.name for g in self.grasps]
        if len(set(names)) != len(names):
            raise ShapeError(f"shape {self.name!r} has grasps with the same name: {names}")

    # --- grasps ---------------------------------------------------------------------------
    @property
    def grasp(self) -> Grasp | None:
        """The object's own grasp (the first of :attr:`grasps`), None if it has none."""
        return self.grasps[0] if self.grasps else None

    @property
    def grasp_names(self) -> tuple[str, ...]:
        return tuple(g.name for g in self.grasps)

    def grasp_named(self, name: str) -> Grasp:
        """The grasp called ``name``; :class:`ShapeError` listing the valid names otherwise."""
        for g in self.grasps:
            if g.name == name:
                return g
        if not self.grasps:
            raise ShapeError(f"{self.kind} {self.name!r} has no grasps")
        raise ShapeError(f"object {self.name!r} has no grasp {name!r}; valid: {', '.join(self.grasp_names)}")

    # --- geometry -------------------------------------------------------------------------
    @cached_property
    def surface(self) -> trimesh.Trimesh:
        """The watertight outer surface: the exact boolean union of the convex parts."""
        meshes = [trimesh.Trimesh(p.vertices, p.faces, process=False) for p in self.parts]
        if len(meshes) == 1:
            return meshes[0]
        union = trimesh.boolean.union(meshes, engine="manifold")
        if union.is_empty:
            raise ShapeError(f"shape {self.name!r}: the union of its parts is empty")
        return union

    @cached_property
    def bounds(self) -> np.ndarray:
        """Axis-aligned bounds (2,3) of all parts in the model frame [m]."""
        b = np.stack([p.bounds for p in self.parts])
        return np.stack([b[:, 0].min(axis=0), b[:, 1].max(axis=0)])

    def sample_surface(self, count: int, seed: int) -> np.ndarray:
        """``count`` points (count,3) [m] on the outer surface, uniform by area; same seed, same points."""
        if count <= 0:
            raise ShapeError(f"sample count must be positive, got {count}")
        pts, _ = trimesh.sample.sample_surface(self.surface, int(count), seed=int(seed))
        return np.asarray(pts, dtype=float)

    # --- mass properties (objects) --------------------------------------------------------
    @cached_property
    def _mass_properties(self) -> tuple[float, np.ndarray, np.ndarray]:
        if self.density_kg_m3 is None:
            raise ShapeError(f"{self.kind} {self.name!r} has no density; it is static")
        m = self.surface
        mp = trimesh.triangles.mass_properties(m.triangles, density=self.density_kg_m3)
        if mp.volume <= 0:
            raise ShapeError(f"shape {self.name!r} has non-positive volume {mp.volume}")
        return float(mp.mass), np.asarray(mp.center_mass), np.asarray(mp.inertia)

    @property
    def volume_m3(self) -> float:
        """Volume of the union [m^3]."""
        return float(self.surface.volume)

    @property
    def mass_kg(self) -> float:
        """Mass [kg] = density x volume of the union of parts."""
        return self._mass_properties[0]

    @property
    def com_m(self) -> np.ndarray:
        """Centre of mass (3,) in the model frame [m]."""
        return self._mass_properties[1]

    @property
    def inertia_kg_m2(self) -> np.ndarray:
        """Inertia tensor (3,3) about the centre of mass, model-frame axes [kg m^2]."""
        return self._mass_properties[2]

    def to_json(self) -> dict:
        """Everything but the geometry, JSON-ready."""
        out: dict[str, Any] = {
            "name": self.name,
            "kind": self.kind,
            "description": self.description,
            "source": self.source,
            "params": self.params,
            "frame": self.frame,
            "bounds_m": self.bounds.tolist(),
            "num_parts": len(self.parts),
            "regions": {k: r.to_json() for k, r in self.regions.items()},
        }
        if self.density_kg_m3 is not None:
            out.update(
                density_kg_m3=self.density_kg_m3,
                mass_kg=self.mass_kg,
                com_m=self.com_m.tolist(),
                inertia_kg_m2=self.inertia_kg_m2.tolist(),
            )
        if self.grasp is not None:
            out["grasp"] = self.grasp.to_json()
            out["grasps"] = [g.to_json() for g in self.grasps]
        return out


def check_positive(params: object, *names: str) -> None:
    """Raise :class:`ShapeParamsError` unless each named field of ``params`` is finite and > 0 [m]."""
    validation.check_positive(params, *names, error=ShapeParamsError, what="a positive number of metres")


def check_int(params: object, name: str, minimum: int, maximum: int | None = None) -> None:
    """Raise :class:`ShapeParamsError` unless field ``name`` is an integer in ``[minimum, maximum]``
    (``>= minimum`` when ``maximum`` is None); a tessellation count, for instance."""
    validation.check_int(params, name, minimum, ShapeParamsError, maximum)


def check_min_thickness(params: object, *names: str, tolerance_m: float = 0.0) -> None:
    """Raise :class:`ShapeParamsError` if a named field [m] is thinner than :data:`MIN_THICKNESS_M`.

    ``tolerance_m`` [m] lets a value rounded just below the minimum pass.
    """
    validation.check_min_thickness(params, names, MIN_THICKNESS_M, ShapeParamsError, tolerance_m=tolerance_m)


class ShapeFamily(ABC):
    """A parameterized family of shapes; ``Params`` is a frozen dataclass of real-world defaults."""

    name: ClassVar[str]
    kind: ClassVar[Kind]
    description: ClassVar[str]
    Params: ClassVar[type]

    def default_params(self) -> Any:
        return self.Params()

    def make_params(self, overrides: dict[str, Any] | None = None) -> Any:
        """Defaults updated by ``overrides``; unknown parameter names are an error."""
        overrides = overrides or {}
        valid = [f.name for f in fields(self.Params)]
        unknown = sorted(set(overrides) - set(valid))
        if unknown:
            raise ShapeParamsError(f"{self.name}: unknown parameters {unknown}; valid: {valid}")
        return self.Params(**overrides)

    def build(self, params: Any | None = None) -> Shape:
        """Build the shape from ``params`` (defaults when None)."""
        p = self.default_params() if params is None else params
        assert is_dataclass(p)
        return self._build(p)

    @abstractmethod
    def _build(self, params: Any) -> Shape:
        """Build the shape from validated parameters."""

    def params_json(self) -> dict[str, Any]:
        return asdict(self.default_params())
