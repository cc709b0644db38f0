"""The result of training the shared-sparsity SVM (any solver)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SharedResult:
    """A trained multi-task model and how well its optimality is established.

    Attributes:
        S: ``(r, p)`` task-specific weights.
        B: ``(r, p)`` shared-support weights.
        b: ``(r,)`` biases.
        objective: Eq. 2 at ``(S, B, b)``.
        solver: ``"piqp-qp"`` (reference) or ``"admm"`` (fast), etc.
        status: the solver's status string (``"solved"`` when converged).
        iterations: iterations the solver ran.
        time_s: CPU seconds spent (``time.process_time``), including problem assembly.
        primal_residual, dual_residual: the solver's residuals (``None`` if unavailable).
        duality_gap: primal objective minus a dual lower bound (``None`` if unavailable).
        relative_gap: ``duality_gap / max(1, |objective|)`` (``None`` if unavailable).
        dual_objective: the certified lower bound on the optimum (``None`` if unavailable).
    """

    S: np.ndarray
    B: np.ndarray
    b: np.ndarray
    objective: float
    solver: str
    status: str
    iterations: int
    time_s: float
    primal_residual: float | None = None
    dual_residual: float | None = None
    duality_gap: float | None = None
    relative_gap: float | None = None
    dual_objective: float | None = None

    @property
    def W(self) -> np.ndarray:
        """``(r, p)`` total weights ``S + B``."""
        return self.S + self.B

    def decision(self, X: np.ndarray, task: int) -> np.ndarray:
        """Scores ``X @ w_task + b_task`` for ``X`` ``(n, p)``; positive means label +1."""
        return np.asarray(X, dtype=np.float64) @ self.W[task] + self.b[task]
