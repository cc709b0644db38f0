"""Named regions of a placing area, in the area's frame, used by the preference rules.

A region answers one question: which of these points [m] lie inside it.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


class Region(ABC):
    """A volume in the area frame."""

    @abstractmethod
    def contains(self, points: np.ndarray) -> np.ndarray:
        """Boolean mask (N,) of the points (N,3) [m] inside the region."""

    @abstractmethod
    def to_json(self) -> dict:
        """A JSON-ready description."""


@dataclass(frozen=True)
class BoxRegion(Region):
    """An axis-aligned box from ``lo_m`` to ``hi_m`` [m]."""

    lo_m: tuple[float, float, float]
    hi_m: tuple[float, float, float]

    def contains(self, points: np.ndarray) -> np.ndarray:
        p = np.atleast_2d(points)
        return np.all((p >= np.asarray(self.lo_m)) & (p <= np.asarray(self.hi_m)), axis=1)

    def to_json(self) -> dict:
        return {"type": "box", "lo_m": list(self.lo_m), "hi_m": list(self.hi_m)}


@dataclass(frozen=True)
class CylinderRegion(Region):
    """A vertical cylinder of ``radius_m`` about ``(x, y) = center_xy_m`` from ``z_min_m`` to ``z_max_m``."""

    center_xy_m: tuple[float, float]
    radius_m: float
    z_min_m: float
    z_max_m: float

    def contains(self, points: np.ndarray) -> np.ndarray:
        p = np.atleast_2d(points)
        r = np.linalg.norm(p[:, :2] - np.asarray(self.center_xy_m), axis=1)
        return (r <= self.radius_m) & (p[:, 2] >= self.z_min_m) & (p[:, 2] <= self.z_max_m)

    def to_json(self) -> dict:
        return {
            "type": "cylinder",
            "center_xy_m": list(self.center_xy_m),
            "radius_m": self.radius_m,
            "z_min_m": self.z_min_m,
            "z_max_m": self.z_max_m,
        }


@dataclass(frozen=True)
class CapsuleRegion(Region):
    """Points within ``radius_m`` of the segment from ``p0_m`` to ``p1_m`` [m] (e.g. a hook's rod)."""

    p0_m: tuple[float, float, float]
    p1_m: tuple[float, float, float]
    radius_m: float

    def contains(self, points: np.ndarray) -> np.ndarray:
        p = np.atleast_2d(points)
        a, b = np.asarray(self.p0_m), np.asarray(self.p1_m)
        ab = b - a
        t = np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)
        d = np.linalg.norm(p - (a + t[:, None] * ab), axis=1)
        return d <= self.radius_m

    def to_json(self) -> dict:
        return {"type": "capsule", "p0_m": list(self.p0_m), "p1_m": list(self.p1_m), "radius_m": self.radius_m}
