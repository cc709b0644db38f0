"""Test oracle: the reference solver of Eq. 2 the quadratic program written out as in the paper and handed to
PIQP (interior point, through ``qpsolvers``).

Variables, stacked in this order (``N = sum_i n_i``)::

    S (r*p), B (r*p), b (r), t (r*p) >= |S|, u (p) >= max_i |B_ik|, xi (N) >= 0 (slacks)

    min  0.5 sum_i ||S_i + B_i||^2 + lam_s sum t + lam_b sum u + C sum xi
    s.t. S - t <= 0, -S - t <= 0, B_ik - u_k <= 0, -B_ik - u_k <= 0,
         1 - y_ij (x_ij . (S_i + B_i) + b_i) <= xi_ij,  xi >= 0.

Exact but slow for large problems (the hinge rows are dense: ``2p+2`` entries each); use
:mod:`placebot.learning.shared_fast` for the full data set (``tests/test_learning.py`` checks
it against this one, ``bench/solvers.py`` times both).
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np
import scipy.sparse as sp

from placebot.learning.data import check_hyper, check_tasks
from placebot.learning.errors import LearningError
from placebot.learning.objective import shared_objective_unchecked
from placebot.learning.result import SharedResult


def _float_or_none(f) -> float | None:
    try:
        v = float(f())
    except Exception:  # qpsolvers raises if the solution lacks what a residual needs
        return None
    return v if np.isfinite(v) else None


def build_qp(Xs: Sequence[np.ndarray], ys: Sequence[np.ndarray], C: float, lam_s: float, lam_b: float):
    """Assemble the sparse QP of Eq. 2 (inputs assumed validated).

    Returns ``(P, q, G, h, lb, ub, layout)``: ``P`` ``(m, m)`` CSC, ``G`` ``(k, m)`` CSC, and
    ``layout`` a dict of slices of the variable vector (``"S"``, ``"B"``, ``"b"``, ``"t"``,
    ``"u"``, ``"xi"``).
    """
    r, p = len(Xs), Xs[0].shape[1]
    ns = [X.shape[0] for X in Xs]
    N = int(sum(ns))
    rp = r * p
    oS, oB, ob, ot, ou, ox = 0, rp, 2 * rp, 2 * rp + r, 3 * rp + r, 3 * rp + r + p
    m = ox + N
    layout = {
        "S": slice(oS, oB),
        "B": slice(oB, ob),
        "b": slice(ob, ot),
        "t": slice(ot, ou),
        "u": slice(ou, ox),
        "xi": slice(ox, m),
    }
    I = sp.identity(rp, format="csc")
    PW = sp.bmat([[I, I], [I, I]], format="csc")
    P = sp.block_diag([PW, sp.csc_matrix((m - 2 * rp, m - 2 * rp))], format="csc")
    q = np.zeros(m)
    q[ot:ou] = lam_s
    q[ou:ox] = lam_b
    q[ox:] = C

    rows, cols, vals = [], [], []
    row = 0
    idx = np.arange(rp)
    # +-S - t <= 0
    for sgn in (1.0, -1.0):
        rows += [row + idx, row + idx]
        cols += [oS + idx, ot + idx]
        vals += [np.full(rp, sgn), np.full(rp, -1.0)]
        row += rp
    # +-B_ik - u_k <= 0   (B stored row-major: entry i*p + k)
    kk = idx % p
    for sgn in (1.0, -1.0):
        rows += [row + idx, row + idx]
        cols += [oB + idx, ou + kk]
        vals += [np.full(rp, sgn), np.full(rp, -1.0)]
        row += rp
    h_parts = [np.zeros(4 * rp)]
    # hinge: -y x.S_i - y x.B_i - y b_i - xi <= -1
    start = 0
    for i, (X, y) in enumerate(zip(Xs, ys)):
        n = X.shape[0]
        rr = np.repeat(row + np.arange(n), p)
        cc = np.tile(np.arange(p), n) + i * p
        vv = (-y[:, None] * X).ravel()
        nz = vv != 0.0
        rows += [rr[nz], rr[nz], row + np.arange(n), row + np.arange(n)]
        cols += [oS + cc[nz], oB + cc[nz], np.full(n, ob + i), ox + start + np.arange(n)]
        vals += [vv[nz], vv[nz], -y, np.full(n, -1.0)]
        h_parts.append(np.full(n, -1.0))
        row += n
        start += n
    G = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(row, m))
    h = np.concatenate(h_parts)
    lb = np.full(m, -np.inf)
    lb[ox:] = 0.0
    lb[ot:ox] = 0.0  # t, u >= 0 (implied by the constraints; helps the solver)
    ub = np.full(m, np.inf)
    return P, q, G, h, lb, ub, layout


def solve_shared_qp(
    Xs: Sequence[np.ndarray],
    ys: Sequence[np.ndarray],
    C: float,
    lam_s: float,
    lam_b: float,
    *,
    eps: float = 1e-9,
    max_iter: int = 500,
    verbose: bool = False,
) -> SharedResult:
    """Solve Eq. 2 exactly with PIQP (the reference solver).

    Args:
        Xs: ``r`` matrices ``(n_i, p)``; ys: ``r`` label vectors ``(n_i,)`` in {-1, +1}.
        C: hinge weight (> 0); lam_s, lam_b: penalties (>= 0).
        eps: PIQP's absolute and relative tolerances (and duality-gap tolerances).
        max_iter: PIQP's iteration limit.

    Returns:
        :class:`SharedResult` with PIQP's status, iterations, residuals and duality gap.

    Raises:
        LearningError: malformed input, or PIQP did not report the problem solved.
    """
    import qpsolvers

    t0 = time.process_time()
    t = check_tasks(Xs, ys)
    C, lam_s, lam_b = check_hyper(C, lam_s, lam_b)
    r, p = t.r, t.p
    P, q, G, h, lb, ub, L = build_qp(t.Xs, t.ys, C, lam_s, lam_b)
    problem = qpsolvers.Problem(P, q, G, h, lb=lb, ub=ub)
    settings = dict(
        eps_abs=eps,
        eps_rel=eps,
        check_duality_gap=True,
        eps_duality_gap_abs=eps,
        eps_duality_gap_rel=eps,
        max_iter=max_iter,
    )
    try:
        sol = qpsolvers.solve_problem(problem, solver="piqp", verbose=verbose, **settings)
    except Exception as e:  # qpsolvers / piqp errors are not placebot errors
        raise LearningError(f"PIQP failed on the shared-sparsity QP ({type(e).__name__}: {e})") from e
    info = sol.extras.get("info") if sol.extras else None
    status = str(getattr(info, "status", "unknown")).split(".")[-1]
    if not sol.found or sol.x is None or not np.all(np.isfinite(sol.x)):
        raise LearningError(
            f"PIQP did not solve the shared-sparsity QP: status {status} after "
            f"{getattr(info, 'iter', '?')} iterations (r={r}, p={p}, N={sum(t.n)})"
        )
    x = sol.x
    S = x[L["S"]].reshape(r, p).copy()
    B = x[L["B"]].reshape(r, p).copy()
    b = x[L["b"]].copy()
    obj = shared_objective_unchecked(S, B, b, t.Xs, t.ys, C, lam_s, lam_b)
    gap = _float_or_none(sol.duality_gap)
    return SharedResult(
        S=S,
        B=B,
        b=b,
        objective=obj,
        solver="piqp-qp",
        status="solved" if status.lower().endswith("solved") else status,
        iterations=int(getattr(info, "iter", -1)),
        time_s=time.process_time() - t0,
        primal_residual=_float_or_none(sol.primal_residual),
        dual_residual=_float_or_none(sol.dual_residual),
        duality_gap=gap,
        relative_gap=None if gap is None else abs(gap) / max(1.0, abs(obj)),
    )
