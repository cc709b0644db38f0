"""A trained placement model: per-task weights, the scaling, and how it was made; scores
placements of a training task with that task's model and of any other pair by voting (the
mean of all task models' scores, paper: Learning Algorithm)."""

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

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise LearningError(f"unknown method {self.method!r}; valid: {choices(METHODS)}")
        rows = 1 if self.method == "joint" else len(self.tasks)
        if self.W.shape != (rows, len(self.scaler.mean)) or self.b.shape != (rows,):
            raise LearningError(f"weights {self.W.shape} and biases {self.b.shape} do not fit {rows} task models")

    def scores(self, features: np.ndarray, pair: str | None = None) -> np.ndarray:
        """Scores (N,) of placements with features (N,120): the pair's own model when it is a
        training task, else the mean of every task model's score (voting)."""
        X = self.scaler.transform(features)
        if self.method == "joint":
            return X @ self.W[0] + self.b[0]
        if pair is not None and pair in self.tasks:
            i = self.tasks.index(pair)
            return X @ self.W[i] + self.b[i]
        return (X @ self.W.T + self.b).mean(axis=1)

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
    )
