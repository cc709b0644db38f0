"""Training a placement model from per-task features and labels (valid = +1, else -1)."""

from __future__ import annotations

import logging
from collections.abc import Mapping

import numpy as np

from placebot.errors import choices
from placebot.learning.errors import LearningError
from placebot.learning.model import METHODS, PlacementModel
from placebot.learning.scaling import Standardizer
from placebot.learning.shared_fast import solve_shared_fast
from placebot.learning.svm import train_joint

log = logging.getLogger(__name__)

DEFAULT_HYPER = {"C": 1.0, "lam_s": 0.5, "lam_b": 1.0}
"""Untuned defaults: hyper-parameters are meant to be chosen on training data (not yet built)."""


def train_model(
    tasks: Mapping[str, tuple[np.ndarray, np.ndarray]],
    method: str,
    feature_version: int,
    data_digest: str,
    C: float = DEFAULT_HYPER["C"],
    lam_s: float = DEFAULT_HYPER["lam_s"],
    lam_b: float = DEFAULT_HYPER["lam_b"],
    tol: float = 1e-5,
    max_iter: int = 20000,
) -> PlacementModel:
    """Train ``method`` on ``tasks``: pair -> (features (n,p), valid (n,) bool)."""
    if method not in METHODS:
        raise LearningError(f"unknown method {method!r}; valid: {choices(METHODS)}")
    if not tasks:
        raise LearningError("no training tasks given")
    names = tuple(tasks)
    Xraw = [np.asarray(tasks[t][0], dtype=np.float64) for t in names]
    ys = [np.where(np.asarray(tasks[t][1], dtype=bool), 1.0, -1.0) for t in names]
    for t, y in zip(names, ys):
        if len(y) == 0:
            raise LearningError(f"task {t!r} has no placements")
    scaler = Standardizer.fit(np.concatenate(Xraw))
    Xs = [scaler.transform(X) for X in Xraw]
    if method == "joint":
        r = train_joint(Xs, ys, C, tol=tol, max_iter=max_iter)
        W, b, S, B = r.w[None, :], np.array([r.b]), None, None
        solver = {
            "solver": "admm",
            "status": r.status,
            "iterations": r.iterations,
            "time_s": r.time_s,
            "objective": r.objective,
            "duality_gap": r.duality_gap,
            "relative_gap": r.relative_gap,
        }
        hyper = {"C": C}
    else:
        ls, lb = (lam_s, lam_b) if method == "shared" else (0.0, 0.0)
        sr = solve_shared_fast(Xs, ys, C, ls, lb, tol=tol, max_iter=max_iter)
        W, b = sr.W, sr.b
        S, B = (sr.S, sr.B) if method == "shared" else (None, None)
        solver = {
            "solver": sr.solver,
            "status": sr.status,
            "iterations": sr.iterations,
            "time_s": sr.time_s,
            "objective": sr.objective,
            "duality_gap": sr.duality_gap,
            "relative_gap": sr.relative_gap,
            "dual_objective": sr.dual_objective,
        }
        hyper = {"C": C, "lam_s": ls, "lam_b": lb}
    log.info("trained %s on %d tasks: %s", method, len(names), solver)
    return PlacementModel(
        method=method,
        tasks=names,
        W=W,
        b=b,
        scaler=scaler,
        feature_version=feature_version,
        data_digest=data_digest,
        hyper=hyper,
        solver=solver,
        S=S,
        B=B,
    )
