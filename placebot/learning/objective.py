"""The training objectives of Jiang et al.: the classic soft-margin SVM (Eq. 1) and the
shared-sparsity multi-task SVM (Eq. 2).

Eq. 2, for ``r`` tasks with task ``i`` having ``X_i`` ``(n_i, p)`` and ``y_i`` in {-1, +1}::

    sum_i [ 0.5 ||w_i||^2 + C sum_j max(0, 1 - y_ij (w_i . x_ij + b_i)) ]
        + lam_s sum_{i,k} |S_ik| + lam_b sum_k max_i |B_ik|,      w_i = S_i + B_i.

All quantities are dimensionless (scores, margins); ``S``, ``B`` are ``(r, p)`` in units of
1 / feature units, ``b`` is ``(r,)``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from placebot.learning.data import check_hyper, check_tasks, check_weights


def hinge_sum(w: np.ndarray, b: float, X: np.ndarray, y: np.ndarray) -> float:
    """``sum_j max(0, 1 - y_j (w . x_j + b))`` for ``w`` ``(p,)``, ``X`` ``(n, p)``, ``y`` ``(n,)`` (unchecked)."""
    return float(np.maximum(0.0, 1.0 - y * (X @ w + b)).sum())


def regularizer(S: np.ndarray, B: np.ndarray, lam_s: float, lam_b: float) -> float:
    """``lam_s * sum |S| + lam_b * sum_k max_i |B_ik|`` for ``S``, ``B`` of shape ``(r, p)`` (unchecked)."""
    val = 0.0
    if lam_s:
        val += lam_s * float(np.abs(S).sum())
    if lam_b:
        val += lam_b * float(np.abs(B).max(axis=0).sum())
    return val


def shared_objective_unchecked(
    S: np.ndarray,
    B: np.ndarray,
    b: np.ndarray,
    Xs: Sequence[np.ndarray],
    ys: Sequence[np.ndarray],
    C: float,
    lam_s: float,
    lam_b: float,
) -> float:
    """Eq. 2 without input validation (for solvers that already validated)."""
    W = S + B
    val = 0.5 * float(np.sum(W * W)) + regularizer(S, B, lam_s, lam_b)
    for i, (X, y) in enumerate(zip(Xs, ys)):
        val += C * hinge_sum(W[i], float(b[i]), X, y)
    return val


def shared_objective(
    S: np.ndarray,
    B: np.ndarray,
    b: np.ndarray,
    Xs: Sequence[np.ndarray],
    ys: Sequence[np.ndarray],
    C: float,
    lam_s: float,
    lam_b: float,
) -> float:
    """Value of the shared-sparsity objective (Eq. 2).

    Args:
        S: ``(r, p)`` task-specific weights (penalised by ``lam_s`` * L1).
        B: ``(r, p)`` shared-support weights (penalised by ``lam_b`` * sum over features of the
            max over tasks of ``|B|``).
        b: ``(r,)`` per-task biases.
        Xs: ``r`` matrices ``(n_i, p)`` of finite features.
        ys: ``r`` vectors ``(n_i,)`` of labels in {-1, +1}.
        C: hinge weight, > 0.
        lam_s, lam_b: penalties, >= 0.

    Returns:
        The objective (dimensionless float).

    Raises:
        LearningError: malformed data, weights or hyper-parameters.
    """
    t = check_tasks(Xs, ys)
    C, lam_s, lam_b = check_hyper(C, lam_s, lam_b)
    S, B, b = check_weights(S, B, b, t.r, t.p)
    return shared_objective_unchecked(S, B, b, t.Xs, t.ys, C, lam_s, lam_b)


def svm_objective(w: np.ndarray, b: float, X: np.ndarray, y: np.ndarray, C: float) -> float:
    """Value of the classic soft-margin SVM objective (Eq. 1):
    ``0.5 ||w||^2 + C sum_j max(0, 1 - y_j (w . x_j + b))``.

    Args:
        w: ``(p,)`` weights; b: bias; X: ``(n, p)`` features; y: ``(n,)`` labels in {-1, +1}; C > 0.

    Raises:
        LearningError: malformed data, weights or ``C``.
    """
    t = check_tasks([X], [y])
    C, _, _ = check_hyper(C)
    w = np.asarray(w, dtype=np.float64)
    S, _, bb = check_weights(
        w.reshape(1, -1) if w.ndim == 1 else w,
        np.zeros((1, t.p)),
        np.atleast_1d(np.asarray(b, dtype=np.float64)),
        1,
        t.p,
    )
    return 0.5 * float(S[0] @ S[0]) + C * hinge_sum(S[0], float(bb[0]), t.Xs[0], t.ys[0])
