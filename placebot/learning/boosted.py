"""A learner beyond the paper: gradient-boosted trees on the 120 features, one model for all
training tasks (issue 16).

Why: a linear model on these features scores each feature the same way in every area, so it
cannot say "opening down where the area cages the object, opening up where it is flat": an
interaction between what the object's counts say about its orientation and what the area's
say about its surroundings. Trees split on one feature inside another's split, so they learn
such interactions from the training tasks themselves; they need no feature scaling (a split
is a threshold), so a new area's features that fall outside the training range land in the
outermost leaf rather than far out on a linear score.

scikit-learn's ``HistGradientBoostingClassifier`` (binned features, log-loss) does the
boosting: a well-kept implementation, faster and better tested than one we would write.
Every task weighs the same in the loss (weights 1 / its placements, times the number of
tasks), and within a task the valid and the other placements can be balanced
(``balance="class"``), so that a table pair with 400 positives does not drown a rack pair
with 9. Deterministic: the seed fixes the trees (there is no subsampling, and early
stopping is off, so there is no validation split either).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from placebot.errors import choices
from placebot.learning.errors import LearningError

BALANCE: tuple[str, ...] = ("task", "class")


@dataclass(frozen=True)
class BoostedHyper:
    """``learning_rate``, ``max_leaf_nodes`` per tree, ``max_iter`` trees, ``l2`` leaf
    regularisation, ``min_samples_leaf``, and ``balance`` ("task": every task weighs the same;
    "class": and within it the valid placements weigh as much as the rest)."""

    learning_rate: float = 0.1
    max_leaf_nodes: int = 15
    max_iter: int = 150
    l2: float = 1.0
    min_samples_leaf: int = 20
    balance: str = "class"

    def __post_init__(self) -> None:
        if not 0 < self.learning_rate <= 1:
            raise LearningError(f"BoostedHyper.learning_rate must be in (0, 1], got {self.learning_rate}")
        for name in ("max_leaf_nodes", "max_iter", "min_samples_leaf"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < (2 if name == "max_leaf_nodes" else 1):
                raise LearningError(f"BoostedHyper.{name} must be a positive integer, got {v!r}")
        if self.l2 < 0:
            raise LearningError(f"BoostedHyper.l2 must be >= 0, got {self.l2}")
        if self.balance not in BALANCE:
            raise LearningError(f"unknown balance {self.balance!r}; valid: {choices(BALANCE)}")

    def to_json(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def task_weights(labels: list[np.ndarray], balance: str) -> list[np.ndarray]:
    """Sample weights per task: each task sums to 1 (times the number of tasks, so the mean
    weight is about 1); with ``"class"`` its valid and its other placements each sum to half
    (a task with only one class keeps 1)."""
    out = []
    for y in labels:
        y = np.asarray(y, dtype=bool)
        w = np.full(len(y), 1.0 / max(len(y), 1))
        if balance == "class" and y.any() and (~y).any():
            w = np.where(y, 0.5 / y.sum(), 0.5 / (~y).sum())
        out.append(w * len(labels))
    return out


@dataclass
class BoostedModel:
    """A trained boosted-trees ranker: ``scores(features)`` (N,) is the log-odds of valid."""

    tasks: tuple[str, ...]
    hyper: BoostedHyper
    estimator: Any
    constant: float | None = None
    """The score of every placement when the training labels held one class only."""

    def scores(self, features: np.ndarray, pair: str | None = None) -> np.ndarray:
        X = np.asarray(features, dtype=np.float64)
        if self.estimator is None:
            if X.ndim != 2:
                raise LearningError(f"features have shape {X.shape}; expected (n, p)")
            return np.full(len(X), 0.0 if self.constant is None else float(self.constant))
        if X.ndim != 2 or X.shape[1] != self.estimator.n_features_in_:
            raise LearningError(
                f"features have shape {X.shape}; this model expects (n, {self.estimator.n_features_in_})"
            )
        return np.asarray(self.estimator.decision_function(X), dtype=np.float64)


def train_boosted(
    tasks: Mapping[str, tuple[np.ndarray, np.ndarray]], hyper: BoostedHyper | None = None, seed: int = 0
) -> BoostedModel:
    """Train on ``tasks``: pair -> (features (n,p), valid (n,) bool), all tasks pooled."""
    h = hyper or BoostedHyper()
    if not tasks:
        raise LearningError("no training tasks given")
    names = tuple(tasks)
    X = np.concatenate([np.asarray(tasks[t][0], dtype=np.float64) for t in names])
    ys = [np.asarray(tasks[t][1], dtype=bool) for t in names]
    y = np.concatenate(ys)
    if not y.any() or y.all():
        # one class only (a task without a valid placement, trained alone): every placement
        # scores the same, as an SVM's bias-only model would
        return BoostedModel(tasks=names, hyper=h, estimator=None, constant=1.0 if y.all() else -1.0)
    w = np.concatenate(task_weights(ys, h.balance))
    # one thread per process: the study runs one training per core
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from sklearn.ensemble import HistGradientBoostingClassifier

    est = HistGradientBoostingClassifier(
        learning_rate=h.learning_rate,
        max_leaf_nodes=h.max_leaf_nodes,
        max_iter=h.max_iter,
        l2_regularization=h.l2,
        min_samples_leaf=h.min_samples_leaf,
        early_stopping=False,
        random_state=int(seed) & 0x7FFFFFFF,
    )
    est.fit(X, y, sample_weight=w)
    return BoostedModel(tasks=names, hyper=h, estimator=est)
