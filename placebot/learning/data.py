"""Validation of the multi-task training data and hyper-parameters.

A problem has ``r`` tasks; task ``i`` has a feature matrix ``X_i`` of shape ``(n_i, p)`` (any
units, finite) and labels ``y_i`` of shape ``(n_i,)`` with values in ``{-1, +1}``. Every function
here is pure: it returns float64 copies and raises :class:`LearningError` naming the problem.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from placebot.learning.errors import LearningError


@dataclass(frozen=True)
class Tasks:
    """Validated training data: ``Xs[i]`` is ``(n_i, p)`` float64, ``ys[i]`` is ``(n_i,)`` float64 in {-1, +1}."""

    Xs: tuple[np.ndarray, ...]
    ys: tuple[np.ndarray, ...]

    @property
    def r(self) -> int:
        """Number of tasks."""
        return len(self.Xs)

    @property
    def p(self) -> int:
        """Number of features."""
        return self.Xs[0].shape[1]

    @property
    def n(self) -> tuple[int, ...]:
        """Samples per task."""
        return tuple(X.shape[0] for X in self.Xs)


def check_tasks(Xs: Sequence[np.ndarray], ys: Sequence[np.ndarray]) -> Tasks:
    """Validate per-task features and labels; return float64 copies.

    Raises :class:`LearningError` if the number of feature matrices and label vectors differ,
    there are no tasks, a task is empty, a matrix is not 2-D, feature counts differ between
    tasks, a label vector's length differs from its matrix's rows, a label is not -1 or +1,
    or a feature is NaN or infinite.
    """
    if isinstance(Xs, np.ndarray) and Xs.ndim == 2:
        raise LearningError("Xs must be a sequence of per-task (n_i, p) matrices, got one 2-D array; wrap it in a list")
    Xs, ys = list(Xs), list(ys)
    if len(Xs) != len(ys):
        raise LearningError(f"mismatched lengths: {len(Xs)} feature matrices but {len(ys)} label vectors")
    if not Xs:
        raise LearningError("no tasks: Xs and ys are empty")
    out_X, out_y = [], []
    p = None
    for i, (X, y) in enumerate(zip(Xs, ys)):
        try:
            X = np.array(X, dtype=np.float64)
            y = np.array(y, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise LearningError(f"task {i}: features and labels must be numeric arrays ({e})") from None
        if X.ndim != 2:
            raise LearningError(f"task {i}: features must be a 2-D (n_i, p) matrix, got shape {X.shape}")
        if y.ndim != 1:
            raise LearningError(f"task {i}: labels must be a 1-D (n_i,) vector, got shape {y.shape}")
        if X.shape[0] != y.shape[0]:
            raise LearningError(f"task {i}: mismatched lengths: {X.shape[0]} feature rows but {y.shape[0]} labels")
        if X.shape[0] == 0:
            raise LearningError(f"task {i}: empty task (no samples)")
        if p is None:
            p = X.shape[1]
            if p == 0:
                raise LearningError("features have zero columns")
        elif X.shape[1] != p:
            raise LearningError(f"task {i}: has {X.shape[1]} features but task 0 has {p}")
        if not np.all(np.isfinite(X)):
            bad = np.argwhere(~np.isfinite(X))[0]
            raise LearningError(f"task {i}: NaN or infinite feature at row {bad[0]}, column {bad[1]}")
        bad = ~((y == 1.0) | (y == -1.0))
        if bad.any():
            j = int(np.flatnonzero(bad)[0])
            raise LearningError(f"task {i}: labels must be -1 or +1, got {y[j]!r} at index {j}")
        out_X.append(X)
        out_y.append(y)
    return Tasks(tuple(out_X), tuple(out_y))


def check_hyper(C: float, lam_s: float = 0.0, lam_b: float = 0.0) -> tuple[float, float, float]:
    """Validate the hinge weight ``C`` (> 0) and the penalties ``lam_s``, ``lam_b`` (>= 0), all finite."""
    vals = []
    for name, v, strict in (("C", C, True), ("lam_s", lam_s, False), ("lam_b", lam_b, False)):
        try:
            f = float(v)
        except (TypeError, ValueError):
            raise LearningError(f"{name} must be a number, got {v!r}") from None
        if not math.isfinite(f):
            raise LearningError(f"{name} must be finite, got {f}")
        if strict and f <= 0.0:
            raise LearningError(f"{name} must be positive, got {f}")
        if not strict and f < 0.0:
            raise LearningError(f"{name} must be non-negative, got {f}")
        vals.append(f)
    return vals[0], vals[1], vals[2]


def check_weights(
    S: np.ndarray, B: np.ndarray, b: np.ndarray, r: int, p: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validate model weights: ``S`` and ``B`` of shape ``(r, p)``, ``b`` of shape ``(r,)``, all finite."""
    S, B, b = (np.asarray(a, dtype=np.float64) for a in (S, B, b))
    for name, a, shape in (("S", S, (r, p)), ("B", B, (r, p)), ("b", b, (r,))):
        if a.shape != shape:
            raise LearningError(f"{name} must have shape {shape} (tasks, features), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise LearningError(f"{name} contains NaN or infinite values")
    return S, B, b
