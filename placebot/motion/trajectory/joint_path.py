"""A geometric joint path ``q(s)``, ``s`` in [0, 1]: the C2 cubic spline (not-a-knot) through
joint configurations at evenly spaced path parameters, with the exact bounds of its
derivatives and of its positions (a cubic's extrema are at the ends of a piece or at the
roots of its derivative)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

from placebot.motion.errors import TrajectoryError


@dataclass(frozen=True)
class JointPath:
    """The spline through ``samples`` (N+1, n) [rad] at ``s = 0, 1/N, ..., 1`` (N >= 1)."""

    samples: np.ndarray
    _spline: CubicSpline = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        q = np.asarray(self.samples, dtype=float)
        if q.ndim != 2 or len(q) < 2:
            raise TrajectoryError(f"a joint path needs samples of shape (N+1, n) with N >= 1, got {q.shape}")
        if not np.all(np.isfinite(q)):
            raise TrajectoryError("joint path samples have non-finite entries (NaN or inf)")
        object.__setattr__(self, "samples", q)
        object.__setattr__(self, "_spline", CubicSpline(self.knots, q, axis=0, bc_type="not-a-knot"))

    @property
    def knots(self) -> np.ndarray:
        """Path parameters (N+1,) of the samples."""
        return np.linspace(0.0, 1.0, len(self.samples))

    @property
    def dofs(self) -> int:
        return self.samples.shape[1]

    def evaluate(self, s: np.ndarray, derivative: int = 0) -> np.ndarray:
        """``q(s)`` (K, n) [rad], or its ``derivative``-th derivative with respect to s, at
        ``s`` (K,) clipped to [0, 1]."""
        return self._spline(np.clip(np.asarray(s, dtype=float), 0.0, 1.0), derivative)

    def _pieces(self) -> tuple[np.ndarray, ...]:
        """Per piece and joint, ``q = c3 x^3 + c2 x^2 + c1 x + c0`` for x in [0, h]; (m, n) each, and h."""
        c = self._spline.c  # (4, m, n), highest power first
        return c[0], c[1], c[2], c[3], np.diff(self._spline.x)[:, None]

    def derivative_bounds(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``max_s |q'|``, ``max_s |q''|``, ``max_s |q'''|`` (n,) each, over s in [0, 1]."""
        c3, c2, c1, _, h = self._pieces()
        d1_ends = np.maximum(np.abs(c1), np.abs(3 * c3 * h**2 + 2 * c2 * h + c1))
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(c3 != 0.0, -c2 / (3.0 * c3), -1.0)  # the vertex of the quadratic q'
        inside = (x > 0.0) & (x < h)
        d1_vertex = np.where(inside, np.abs(3 * c3 * x**2 + 2 * c2 * x + c1), 0.0)
        Q1 = np.maximum(d1_ends, d1_vertex).max(axis=0)
        Q2 = np.maximum(np.abs(2 * c2), np.abs(6 * c3 * h + 2 * c2)).max(axis=0)
        Q3 = np.abs(6 * c3).max(axis=0)
        return Q1, Q2, Q3

    def position_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """``min_s q`` and ``max_s q`` (n,) [rad] over s in [0, 1]."""
        c3, c2, c1, c0, h = self._pieces()
        h = np.broadcast_to(h, c0.shape)
        candidates = [c0, ((c3 * h + c2) * h + c1) * h + c0]
        # roots of q' = 3 c3 x^2 + 2 c2 x + c1 inside the piece
        A, B, C = 3 * c3, 2 * c2, c1
        with np.errstate(divide="ignore", invalid="ignore"):
            disc = B * B - 4 * A * C
            sq = np.sqrt(np.where(disc >= 0.0, disc, np.nan))
            roots = [(-B + sq) / (2 * A), (-B - sq) / (2 * A)]
            roots = [np.where(A != 0.0, r, np.where(B != 0.0, -C / B, np.nan)) for r in roots]
        for x in roots:
            ok = np.isfinite(x) & (x > 0.0) & (x < h)
            xs = np.where(ok, x, 0.0)
            candidates.append(np.where(ok, ((c3 * xs + c2) * xs + c1) * xs + c0, c0))
        stack = np.stack(candidates)
        return stack.min(axis=(0, 1)), stack.max(axis=(0, 1))
