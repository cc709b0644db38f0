"""A collision found by a check: which two objects, how close, where on the path."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Collision:
    """Objects ``first`` and ``second`` (collision-object names) are closer than
    ``clearance_m`` [m]: their signed distance is ``distance_m`` [m] (negative: they
    intersect by that much). On a path: ``index`` of the checked configuration, its time
    ``t_s`` [s] (None when the path has no times), the path parameter ``s`` in [0, 1] of a
    straight-line sweep (None otherwise), and the joints ``q`` (6,) [rad] there."""

    first: str
    second: str
    distance_m: float
    clearance_m: float
    index: int | None = None
    t_s: float | None = None
    s: float | None = None
    q: np.ndarray | None = field(default=None, compare=False)

    def describe(self) -> str:
        """E.g. ``collision between finger_left_0 and area:rack-1:peg_3 at t=0.412 s
        (distance -1.20 mm, clearance 5.00 mm)``."""
        where = ""
        if self.t_s is not None:
            where = f" at t={self.t_s:.3f} s"
        elif self.s is not None:
            where = f" at s={self.s:.3f} of the line"
        return (
            f"collision between {self.first} and {self.second}{where} (distance {self.distance_m * 1000:.2f} mm, "
            f"clearance {self.clearance_m * 1000:.2f} mm)"
        )

    def to_json(self) -> dict:
        return {
            "first": self.first,
            "second": self.second,
            "distance_m": self.distance_m,
            "clearance_m": self.clearance_m,
            "index": self.index,
            "t_s": self.t_s,
            "s": self.s,
            "q": None if self.q is None else np.asarray(self.q).tolist(),
        }
