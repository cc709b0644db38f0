"""The shared-sparsity regulariser of Eq. 2 as a function of the total weights ``W = S + B``.

For fixed ``W`` (``(r, p)``), the best split is, per feature column ``k``::

    R_k(w) = min_{S + B = w} lam_s ||S||_1 + lam_b ||B||_inf          (w = W[:, k], length r)

(the infimal convolution of ``lam_s`` L1 and ``lam_b`` L-infinity). Its convex conjugate is the
indicator of ``K = {v : |v_i| <= lam_s, ||v||_1 <= lam_b}``, so by Moreau's decomposition
``prox_R(z) = z - proj_K(z)``. Everything here is exact (sorting, no iterations) and
vectorised over the ``p`` columns.
"""

from __future__ import annotations

import math

import numpy as np

from placebot.learning.objective import regularizer


def project_K(Z: np.ndarray, lam_s: float, lam_b: float) -> np.ndarray:
    """Euclidean projection of each column of ``Z`` (``(r, p)``) onto
    ``{v : |v_i| <= lam_s, ||v||_1 <= lam_b}``.

    The projection is ``sign(z) * clip(|z| - theta, 0, lam_s)`` with the smallest ``theta >= 0``
    meeting the L1 budget; ``theta`` is found exactly from the piecewise-linear budget curve.
    """
    Z = np.asarray(Z, dtype=np.float64)
    if lam_s <= 0.0 or lam_b <= 0.0:
        return np.zeros_like(Z)
    a = np.abs(Z)
    r, p = a.shape
    box = np.minimum(a, lam_s)
    within = box.sum(axis=0) <= lam_b  # theta = 0 suffices
    theta = np.zeros(p)
    cols = np.flatnonzero(~within)
    if cols.size:
        ac = a[:, cols]
        bp = np.concatenate([np.zeros((1, cols.size)), ac, np.maximum(ac - lam_s, 0.0)], axis=0)
        bp.sort(axis=0)  # (2r+1, m) candidate thetas
        g = np.clip(ac[None, :, :] - bp[:, None, :], 0.0, lam_s).sum(axis=1)  # (2r+1, m), non-increasing
        # first breakpoint where the budget is met (g(max a) = 0 <= lam_b always exists)
        k = np.argmax(g <= lam_b, axis=0)  # >= 1 since g(0) > lam_b
        j = np.arange(cols.size)
        t0, t1 = bp[k - 1, j], bp[k, j]
        g0, g1 = g[k - 1, j], g[k, j]
        denom = np.where(g0 > g1, g0 - g1, 1.0)
        theta[cols] = np.where(g0 > g1, t0 + (g0 - lam_b) / denom * (t1 - t0), t1)
    return np.sign(Z) * np.clip(a - theta[None, :], 0.0, lam_s)


def prox_R(Z: np.ndarray, lam_s: float, lam_b: float) -> np.ndarray:
    """``argmin_W 0.5 ||W - Z||^2 + sum_k R_k(W[:, k])`` for ``Z`` of shape ``(r, p)``."""
    return Z - project_K(Z, lam_s, lam_b)


def split_SB(W: np.ndarray, lam_s: float, lam_b: float) -> tuple[np.ndarray, np.ndarray]:
    """Optimal split ``W = S + B`` minimising ``lam_s sum|S| + lam_b sum_k max_i |B_ik|`` (exact).

    Per column, ``B = clip(w, -t, t)``, ``S = w - B`` with ``t`` the ``(m+1)``-th largest ``|w_i|``,
    ``m = floor(lam_b / lam_s)`` (``t = 0`` if ``m >= r``, i.e. all weight in ``S``; if
    ``lam_s = 0`` the weight goes to ``S`` which is then free).
    Returns ``(S, B)``, both ``(r, p)``.
    """
    W = np.asarray(W, dtype=np.float64)
    r, p = W.shape
    if lam_s <= 0.0:
        return W.copy(), np.zeros_like(W)
    m = r if lam_b >= r * lam_s else int(math.floor(lam_b / lam_s))
    if m >= r:
        return W.copy(), np.zeros_like(W)
    a = -np.sort(-np.abs(W), axis=0)  # descending per column
    t = a[m]  # (p,), the (m+1)-th largest
    B = np.clip(W, -t[None, :], t[None, :])
    return W - B, B


def R_value(W: np.ndarray, lam_s: float, lam_b: float) -> float:
    """``sum_k R_k(W[:, k])`` (the regulariser at its optimal split)."""
    return regularizer(*split_SB(W, lam_s, lam_b), lam_s, lam_b)
