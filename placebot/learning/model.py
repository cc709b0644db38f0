"""A trained placement model: per-task weights, the scaling, and how it was made; scores
placements of a training task with that task's model and of any other pair by voting (paper:
Learning Algorithm: the mean of all task models' scores).

Voting (spec, Clarifications): task models trained and scaled independently give margins on
different scales (on a new pair their spreads differ by a factor of up to 60), so a raw mean
is decided by a few of them. By default each task model's scores are standardised over the
candidates being ranked (zero mean, unit deviation) before they are averaged
(``voting="standardised"``); ``voting="raw"`` is the paper's literal mean."""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from placebot.errors import choices
from placebot.io.atomic import write_npz_atomic
from placebot.learning.errors import LearningError
from placebot.learning.scaling import Standardizer

MODEL_MAGIC = "placebot-model"
MODEL_FORMAT = 1
METHODS: tuple[str, ...] = ("joint", "independent", "shared")
VOTING: tuple[str, ...] = ("standardised", "raw")


def vote(task_scores: np.ndarray, voting: str = "standardised") -> np.ndarray:
    """The vote (N,) of r task models' scores (N,r) over N candidates: the mean of each
    model's scores standardised over the candidates (``"standardised"``; a model whose scores
    are all equal contributes zeros), or their raw mean (``"raw"``, the paper's rule)."""
    S = np.asarray(task_scores, dtype=np.float64)
    if S.ndim != 2:
        raise LearningError(f"task scores must have shape (N, r), got {S.shape}")
    if voting not in VOTING:
        raise LearningError(f"unknown voting {voting!r}; valid: {choices(VOTING)}")
    if voting == "raw":
        return S.mean(axis=1)
    sd = S.std(axis=0)
    Z = (S - S.mean(axis=0)) / np.where(sd > 1e-12, sd, 1.0)
    return Z.mean(axis=1)


@dataclass(frozen=True)
class PlacementModel:
    """Weights ``W`` (r,p) and biases ``b`` (r,) of r task models (one for ``joint``), on scaled
    features; for ``shared`` also ``S`` and ``B`` (W = S + B)."""

    method: str
    tasks: tuple[str, ...]  # the training pairs, "object:area"
    W: np.ndarray
    b: np.ndarray
    scaler: Standardizer
    feature_version: int
    data_digest: str
    hyper: dict[str, float] = field(default_factory=dict)
    solver: dict[str, Any] = field(default_factory=dict)
    S: np.ndarray | None = None
    B: np.ndarray | None = None
    selection: dict[str, Any] = field(default_factory=dict)
    """How the hyper-parameters were chosen (grid, rule, training-split scores), if they were."""
    voting: str = "standardised"
    """How task models' scores are combined for a pair that is not a task (:func:`vote`)."""

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise LearningError(f"unknown method {self.method!r}; valid: {choices(METHODS)}")
        if self.voting not in VOTING:
            raise LearningError(f"unknown voting {self.voting!r}; valid: {choices(VOTING)}")
        rows = 1 if self.method == "joint" else len(self.tasks)
        if self.W.shape != (rows, len(self.scaler.mean)) or self.b.shape != (rows,):
            raise LearningError(f"weights {self.W.shape} and biases {self.b.shape} do not fit {rows} task models")

    def scores(self, features: np.ndarray, pair: str | None = None) -> np.ndarray:
        """Scores (N,) of placements with features (N,120): the pair's own model when it is a
        training task, else the vote of every task model (:func:`vote`, ``self.voting``)."""
        X = self.scaler.transform(features)
        if self.method == "joint":
            return X @ self.W[0] + self.b[0]
        if pair is not None and pair in self.tasks:
            i = self.tasks.index(pair)
            return X @ self.W[i] + self.b[i]
        return vote(X @ self.W.T + self.b, self.voting)

    def save(self, path: str | Path) -> Path:
        """Write the model atomically as a ``.npz`` file."""
        meta = {
            "magic": MODEL_MAGIC,
            "format": MODEL_FORMAT,
            "method": self.method,
            "tasks": list(self.tasks),
            "feature_version": self.feature_version,
            "data_digest": self.data_digest,
            "hyper": self.hyper,
            "solver": self.solver,
            "selection": self.selection,
            "voting": self.voting,
        }
        arrays = {"W": self.W, "b": self.b, "scale_mean": self.scaler.mean, "scale_scale": self.scaler.scale}
        if self.S is not None and self.B is not None:
            arrays |= {"S": self.S, "B": self.B}
        return write_npz_atomic(path, meta_json=np.array(json.dumps(meta, default=float)), **arrays)


def load_model(path: str | Path, feature_version: int | None = None) -> PlacementModel:
    """Read a model; raise :class:`LearningError` if the file is missing, is not a placebot
    model, or was made for other features than ``feature_version``."""
    p = Path(path)
    if not p.is_file():
        raise LearningError(f"model file {str(p)!r} does not exist")
    try:
        with np.load(p, allow_pickle=False) as z:
            meta = json.loads(str(z["meta_json"]))
            arrays = {k: z[k] for k in z.files if k != "meta_json"}
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, json.JSONDecodeError, EOFError) as exc:
        raise LearningError(
            f"{str(p)!r} is not a placebot model file (expected an .npz written by 'placebot train')"
        ) from exc
    if not isinstance(meta, dict) or meta.get("magic") != MODEL_MAGIC:
        raise LearningError(f"{str(p)!r} is not a placebot model file (expected an .npz written by 'placebot train')")
    if meta.get("format") != MODEL_FORMAT:
        raise LearningError(
            f"{str(p)!r} is model format {meta.get('format')}; this placebot reads format {MODEL_FORMAT}"
        )
    if feature_version is not None and meta.get("feature_version") != feature_version:
        raise LearningError(
            f"{str(p)!r} was trained on feature version {meta.get('feature_version')}; these features are version "
            f"{feature_version}: retrain it with 'placebot train'"
        )
    return PlacementModel(
        method=meta["method"],
        tasks=tuple(meta["tasks"]),
        W=arrays["W"],
        b=arrays["b"],
        scaler=Standardizer(arrays["scale_mean"], arrays["scale_scale"]),
        feature_version=int(meta["feature_version"]),
        data_digest=meta["data_digest"],
        hyper=meta.get("hyper", {}),
        solver=meta.get("solver", {}),
        S=arrays.get("S"),
        B=arrays.get("B"),
        selection=meta.get("selection", {}),
        voting=meta.get("voting", "raw"),  # models written before voting was standardised
    )
