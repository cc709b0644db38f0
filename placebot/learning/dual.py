"""Lagrange duality of Eq. 2: dual points, the dual objective, and the exact best bias.

With ``Z_i = sum_j alpha_ij y_ij x_ij`` (``Z`` ``(r, p)``), the dual of Eq. 2 is::

    max_alpha  sum alpha - 0.5 ||prox_R(Z)||^2
    s.t.       0 <= alpha_ij <= C,   sum_j alpha_ij y_ij = 0  (each task),

(``prox_R`` from :mod:`placebot.learning.regularizer`); at the optimum ``W = prox_R(Z)``. Any
feasible ``alpha`` gives a lower bound on the optimum of Eq. 2 (weak duality), any ``(W, b)``
an upper bound: their difference is the duality-gap certificate.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from placebot.learning.regularizer import prox_R


def project_dual_feasible(
    alphas: Sequence[np.ndarray], ys: Sequence[np.ndarray], C: float, iters: int = 100
) -> list[np.ndarray]:
    """Euclidean projection of each task's ``alpha_i`` ``(n_i,)`` onto
    ``{0 <= a <= C, y_i . a = 0}``: ``a = clip(alpha - tau y, 0, C)`` with ``tau`` by bisection
    (``y . a`` is non-increasing in ``tau``), to machine precision."""
    out = []
    for a, y in zip(alphas, ys):
        a = np.clip(a, 0.0, C)
        lo, hi = -2.0 * C - 1.0, 2.0 * C + 1.0  # y.a(lo) = C n_+ >= 0 >= -C n_- = y.a(hi)
        for _ in range(iters):
            mid = 0.5 * (lo + hi)
            s = float(y @ np.clip(a - mid * y, 0.0, C))
            if s > 0.0:
                lo = mid
            else:
                hi = mid
            if hi - lo <= 1e-15 * max(1.0, abs(mid)):
                break
        out.append(np.clip(a - 0.5 * (lo + hi) * y, 0.0, C))
    return out


def dual_Z(alphas: Sequence[np.ndarray], Xs: Sequence[np.ndarray], ys: Sequence[np.ndarray]) -> np.ndarray:
    """``Z`` ``(r, p)`` with ``Z_i = X_i^T (alpha_i * y_i)``."""
    return np.stack([X.T @ (a * y) for a, X, y in zip(alphas, Xs, ys)])


def dual_objective(
    alphas: Sequence[np.ndarray], Xs: Sequence[np.ndarray], ys: Sequence[np.ndarray], lam_s: float, lam_b: float
) -> tuple[float, np.ndarray]:
    """Dual objective at a feasible ``alpha`` and the matching primal weights ``W = prox_R(Z)`` ``(r, p)``."""
    W = prox_R(dual_Z(alphas, Xs, ys), lam_s, lam_b)
    return float(sum(a.sum() for a in alphas)) - 0.5 * float(np.sum(W * W)), W


def best_bias(s: np.ndarray, y: np.ndarray) -> float:
    """Exact ``argmin_b sum_j max(0, 1 - y_j (s_j + b))`` for scores ``s`` ``(n,)`` without bias.

    The function is convex piecewise linear with breakpoints ``beta_j = y_j - s_j``; its slope is
    ``C (k - n_+)`` after ``k`` breakpoints, so the ``n_+``-th smallest breakpoint is a minimiser.
    """
    beta = y - s
    n_pos = int(np.count_nonzero(y > 0))
    k = max(n_pos - 1, 0)
    return float(np.partition(beta, k)[k])
