"""FAST solver of Eq. 2: ADMM on a splitting of the exact (non-smoothed) problem, certified by a
duality gap.

Splitting (per task ``i``, ``x_i = (w_i, b_i)``, ``A_i = diag(y_i) [X_i, 1]``)::

    min  0.5 ||W||^2 + C sum h(u) + R(V)     s.t.  u_i = A_i x_i,  V = W

with ``h(u) = max(0, 1 - u)`` and ``R`` the shared-sparsity regulariser written in ``W = S + B``
(:mod:`placebot.learning.regularizer`). Each ADMM iteration costs two passes over the data
(``A x`` and ``A^T u``), one ``(p+1) x (p+1)`` solve per task (pre-inverted), the closed-form
prox of the hinge, and the exact prox of ``R`` (a per-column projection onto an L1 ball
intersected with a box, Moreau decomposition). The penalties ``rho`` (margins) and ``sigma``
(consensus) adapt by residual balancing (OSQP's rule); iterations are over-relaxed (1.6).

Certificate (every ``check_every`` iterations): the hinge prox yields multipliers
``alpha = -rho * eta`` in ``[0, C]``; projecting them onto the dual feasible set (also
``y_i . alpha_i = 0``) gives a dual lower bound ``D`` (:mod:`placebot.learning.dual`). Primal
candidates are the ADMM ``W`` and ``V`` and the dual's ``prox_R(Z(alpha))``, each with its exact
best bias; the best gives the upper bound ``P``. The solver stops when
``(P - D) / max(1, |P|) <= tol``. ``S, B`` are recovered from ``W`` by the exact optimal split, so
the reported objective is Eq. 2 at the returned ``(S, B, b)``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np
import scipy.linalg

from placebot.learning.data import check_hyper, check_tasks
from placebot.learning.dual import best_bias, dual_objective, project_dual_feasible
from placebot.learning.errors import LearningError
from placebot.learning.objective import shared_objective_unchecked
from placebot.learning.regularizer import prox_R, split_SB
from placebot.learning.result import SharedResult


def _primal_value(
    W: np.ndarray, Xs, ys, C: float, lam_s: float, lam_b: float
) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """Eq. 2 at ``W`` with the exact best biases and split: ``(objective, S, B, b)``."""
    b = np.array([best_bias(X @ W[i], y) for i, (X, y) in enumerate(zip(Xs, ys))])
    S, B = split_SB(W, lam_s, lam_b)
    return shared_objective_unchecked(S, B, b, Xs, ys, C, lam_s, lam_b), S, B, b


def solve_shared_fast(
    Xs: Sequence[np.ndarray],
    ys: Sequence[np.ndarray],
    C: float,
    lam_s: float,
    lam_b: float,
    *,
    tol: float = 1e-6,
    max_iter: int = 20000,
    check_every: int = 20,
    rho: float | None = None,
    sigma: float = 1.0,
    relax: float = 1.6,
    strict: bool = False,
) -> SharedResult:
    """Solve Eq. 2 by certified ADMM.

    Args:
        Xs: ``r`` matrices ``(n_i, p)``; ys: ``r`` label vectors ``(n_i,)`` in {-1, +1}.
        C: hinge weight (> 0); lam_s, lam_b: penalties (>= 0).
        tol: stop when the relative duality gap ``(P - D) / max(1, |P|)`` is at most this.
        max_iter: iteration limit; check_every: iterations between certificates and penalty updates.
        rho, sigma: initial ADMM penalties (``rho`` defaults to ``1 / mean ||[x, 1]||^2``).
        relax: over-relaxation factor in (0, 2).
        strict: raise :class:`LearningError` if ``tol`` is not reached (else ``status="max_iter"``).

    Returns:
        :class:`SharedResult` with ``duality_gap``, ``relative_gap``, ``dual_objective`` (a
        certified lower bound), and the ADMM primal/dual residuals at the end.
    """
    t0 = time.process_time()
    t = check_tasks(Xs, ys)
    C, lam_s, lam_b = check_hyper(C, lam_s, lam_b)
    if not 0.0 < relax < 2.0:
        raise LearningError(f"relax must be in (0, 2), got {relax}")
    if not tol > 0.0:
        raise LearningError(f"tol must be positive, got {tol}")
    Xs_, ys_ = t.Xs, t.ys
    r, p = t.r, t.p
    A = [y[:, None] * np.hstack([X, np.ones((X.shape[0], 1))]) for X, y in zip(Xs_, ys_)]
    G = np.stack([a.T @ a for a in A])  # (r, p+1, p+1)
    if rho is None:
        rho = 1.0 / float(np.mean(np.concatenate([np.einsum("ij,ij->i", a, a) for a in A])))
    dreg = np.ones(p + 1)
    dreg[-1] = 0.0

    def factor(rho: float, sigma: float) -> np.ndarray:
        M = rho * G + ((1.0 + sigma) * dreg)[None, :, None] * np.eye(p + 1)[None]
        M[:, -1, -1] += 1e-12 * (1.0 + rho * G[:, -1, -1])  # keeps b well-posed
        eye = np.eye(p + 1)
        # scipy's Cholesky per task (numpy's batched inverse can be very slow with threaded BLAS)
        return np.stack([scipy.linalg.cho_solve(scipy.linalg.cho_factor(m), eye) for m in M])

    Minv = factor(rho, sigma)
    x = np.zeros((r, p + 1))
    u = [np.zeros(a.shape[0]) for a in A]
    eta = [np.zeros(a.shape[0]) for a in A]
    V = np.zeros((r, p))
    zeta = np.zeros((r, p))

    best: tuple[float, tuple[np.ndarray, np.ndarray, np.ndarray] | None] = (np.inf, None)
    D_best, gap, rel = -np.inf, np.inf, np.inf
    status, it = "max_iter", 0
    rp_norm = dp_norm = np.nan
    for it in range(1, max_iter + 1):
        rhs = np.stack([rho * (a.T @ (ui - ei)) for a, ui, ei in zip(A, u, eta)])
        rhs[:, :p] += sigma * (V - zeta)
        x = np.einsum("rij,rj->ri", Minv, rhs)
        W = x[:, :p]
        u_old = u
        Ax = [a @ xi for a, xi in zip(A, x)]
        Axh = [relax * ax + (1.0 - relax) * uo for ax, uo in zip(Ax, u_old)]
        c = C / rho
        u = []
        for axh, e in zip(Axh, eta):
            z = axh + e
            u.append(np.where(z >= 1.0, z, np.where(z <= 1.0 - c, z + c, 1.0)))
        eta = [e + axh - ui for e, axh, ui in zip(eta, Axh, u)]
        V_old = V
        Wh = relax * W + (1.0 - relax) * V_old
        V = prox_R(Wh + zeta, lam_s / sigma, lam_b / sigma)
        zeta = zeta + Wh - V

        if it % check_every == 0 or it == max_iter:
            # residuals (OSQP-style, relative)
            r1 = np.sqrt(sum(float(np.sum((ax - ui) ** 2)) for ax, ui in zip(Ax, u)))
            r2 = float(np.linalg.norm(W - V))
            s1 = rho * np.sqrt(float(np.sum(sum_sq_AT(A, [ui - uo for ui, uo in zip(u, u_old)]))))
            s2 = sigma * float(np.linalg.norm(V - V_old))
            rp_norm, dp_norm = float(np.hypot(r1, r2)), float(np.hypot(s1, s2))
            # certificate
            alphas = project_dual_feasible([-rho * e for e in eta], ys_, C)
            D, Wd = dual_objective(alphas, Xs_, ys_, lam_s, lam_b)
            D_best = max(D_best, D)
            for Wc in (W, V, Wd):
                val, S, B, b = _primal_value(Wc, Xs_, ys_, C, lam_s, lam_b)
                if val < best[0]:
                    best = (val, (S, B, b))
            gap = best[0] - D_best
            rel = gap / max(1.0, abs(best[0]))
            if rel <= tol:
                status = "solved"
                break
            # penalty adaptation
            n1 = max(np.sqrt(sum(float(ax @ ax) for ax in Ax)), np.sqrt(sum(float(ui @ ui) for ui in u)), 1e-12)
            d1 = max(rho * np.sqrt(float(np.sum(sum_sq_AT(A, eta)))), 1e-12)
            f1 = np.sqrt((r1 / n1) / max(s1 / d1, 1e-30))
            n2 = max(float(np.linalg.norm(W)), float(np.linalg.norm(V)), 1e-12)
            d2 = max(sigma * float(np.linalg.norm(zeta)), 1e-12)
            f2 = np.sqrt((r2 / n2) / max(s2 / d2, 1e-30)) if (r2 > 0 or s2 > 0) else 1.0
            f1, f2 = float(np.clip(f1, 0.1, 10.0)), float(np.clip(f2, 0.1, 10.0))
            if f1 > 2.0 or f1 < 0.5 or f2 > 2.0 or f2 < 0.5:
                rho_new, sigma_new = rho * f1, sigma * f2
                eta = [e * (rho / rho_new) for e in eta]
                zeta = zeta * (sigma / sigma_new)
                rho, sigma = rho_new, sigma_new
                Minv = factor(rho, sigma)

    if strict and status != "solved":
        raise LearningError(
            f"ADMM did not reach relative duality gap {tol:g} in {max_iter} iterations (reached {rel:.3g})"
        )
    obj, solution = best
    assert solution is not None  # the first iteration records one
    S, B, b = solution
    return SharedResult(
        S=S,
        B=B,
        b=b,
        objective=float(obj),
        solver="admm",
        status=status,
        iterations=it,
        time_s=time.process_time() - t0,
        primal_residual=rp_norm,
        dual_residual=dp_norm,
        duality_gap=float(gap),
        relative_gap=float(rel),
        dual_objective=float(D_best),
    )


def sum_sq_AT(A: Sequence[np.ndarray], vs: Sequence[np.ndarray]) -> np.ndarray:
    """Squared entries of ``A_i^T v_i`` for all tasks, ``(r, p+1)``."""
    return np.stack([(a.T @ v) ** 2 for a, v in zip(A, vs)])
