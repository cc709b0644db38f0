"""Feature scaling, fit on training data only and saved with the model."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from placebot.learning.errors import LearningError


@dataclass(frozen=True)
class Standardizer:
    """Per-feature ``(x - mean) / scale``; a constant feature gets scale 1."""

    mean: np.ndarray  # (p,)
    scale: np.ndarray  # (p,)

    @staticmethod
    def fit(X: np.ndarray) -> Standardizer:
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or len(X) == 0:
            raise LearningError(f"cannot fit scaling on features of shape {X.shape}; expected (n, p) with n >= 1")
        std = X.std(axis=0)
        return Standardizer(X.mean(axis=0), np.where(std > 1e-12, std, 1.0))

    def transform(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != len(self.mean):
            raise LearningError(f"features have shape {X.shape}; this model expects (n, {len(self.mean)})")
        return (X - self.mean) / self.scale
