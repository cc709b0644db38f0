"""The classic soft-margin SVM (Eq. 1), used for the paper's joint and independent baselines.

Implemented as the shared-sparsity problem with ``lam_s = lam_b = 0`` solved by the certified
ADMM of :mod:`placebot.learning.shared_fast` (with no penalties Eq. 2 separates into one Eq. 1
per task, and the bias is handled exactly: unregularised, its best value is computed in closed
form for the certificate). The duality gap of the result is therefore certified too.

* ``train_svm``: one SVM on one data set (the *joint* model: all tasks' samples pooled).
* ``train_independent``: one SVM per task, solved together (Eq. 2 with no penalties).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from placebot.learning.data import check_tasks
from placebot.learning.result import SharedResult
from placebot.learning.shared_fast import solve_shared_fast


@dataclass(frozen=True)
class SvmResult:
    """One trained SVM: ``w`` ``(p,)``, bias ``b``, Eq. 1 objective and its certificate."""

    w: np.ndarray
    b: float
    objective: float
    status: str
    iterations: int
    time_s: float
    duality_gap: float
    relative_gap: float

    def decision(self, X: np.ndarray) -> np.ndarray:
        """Scores ``X @ w + b`` for ``X`` ``(n, p)``; positive means label +1."""
        return np.asarray(X, dtype=np.float64) @ self.w + self.b


def train_svm(X: np.ndarray, y: np.ndarray, C: float, *, tol: float = 1e-6, max_iter: int = 20000) -> SvmResult:
    """Train Eq. 1 on ``X`` ``(n, p)``, ``y`` ``(n,)`` in {-1, +1}, with hinge weight ``C`` > 0.

    Raises:
        LearningError: malformed data or ``C``.
    """
    res = solve_shared_fast([X], [y], C, 0.0, 0.0, tol=tol, max_iter=max_iter)
    assert res.duality_gap is not None and res.relative_gap is not None  # the fast solver reports both
    return SvmResult(
        w=res.W[0].copy(),
        b=float(res.b[0]),
        objective=res.objective,
        status=res.status,
        iterations=res.iterations,
        time_s=res.time_s,
        duality_gap=float(res.duality_gap),
        relative_gap=float(res.relative_gap),
    )


def train_joint(Xs: Sequence[np.ndarray], ys: Sequence[np.ndarray], C: float, **kw) -> SvmResult:
    """The paper's *joint* baseline: one SVM on all tasks' samples pooled."""
    t = check_tasks(Xs, ys)
    return train_svm(np.concatenate(t.Xs), np.concatenate(t.ys), C, **kw)


def train_independent(Xs: Sequence[np.ndarray], ys: Sequence[np.ndarray], C: float, **kw) -> SharedResult:
    """The paper's *independent* baseline: one SVM per task (``W = S``, ``B = 0``); the reported
    objective is the sum of the per-task Eq. 1 objectives."""
    return solve_shared_fast(Xs, ys, C, 0.0, 0.0, **kw)
