"""The models of the two learning scenarios of Table V.

- **SESO**: the shipped model (``placebot/models/shared_all.npz``: shared sparsity trained on
  the training splits of all 27 study pairs). Every Table V pair is one of its training
  tasks, so the test pair's environment and object have both been seen: the pair's own
  model. (It has seen the other pairs too; the paper's SESO saw only the pair.)
- **NENO**: a shared-sparsity model trained at run time on the training splits of the test
  pair's NENO pairs (neither its object nor its area) of a built dataset, with the
  hyper-parameters leave-one-task-out chose in ``placebot evaluate`` (C = 0.1,
  lambda_S = 0.1, lambda_B = 1) and tolerance 1e-3; saved as ``OUT/models/neno__<pair>.npz``.
"""

from __future__ import annotations

import logging
from pathlib import Path

from placebot.dataset.pairs import Pair
from placebot.experiments.errors import ExperimentError
from placebot.service.config import SHIPPED_MODEL

log = logging.getLogger(__name__)

MODEL_KINDS: tuple[str, ...] = ("seso", "neno")
NENO_HYPER: dict[str, float] = {"C": 0.1, "lam_s": 0.1, "lam_b": 1.0}
NENO_TOL = 1e-3


def seso_model() -> Path:
    """The shipped model file."""
    return SHIPPED_MODEL


def train_neno_model(data: Path, pair: Pair, out_dir: Path) -> Path:
    """Train and save the NENO model of ``pair`` from the dataset folder ``data``; its path."""
    from placebot.dataset.read import load_tasks
    from placebot.evaluation.scenarios import training_pairs
    from placebot.features import FEATURE_VERSION
    from placebot.learning.train import train_model

    train = training_pairs("NENO", pair)
    if not train:
        raise ExperimentError(
            f"{pair.key} has no NENO training pairs (no study pair shares neither its object nor its area)"
        )
    tasks, digest = load_tasks(data, train, "train")
    model = train_model(
        tasks,
        "shared",
        FEATURE_VERSION,
        digest,
        NENO_HYPER["C"],
        NENO_HYPER["lam_s"],
        NENO_HYPER["lam_b"],
        tol=NENO_TOL,
    )
    path = model.save(out_dir / f"neno__{pair.stem}.npz")
    log.info("NENO model of %s: %d training pairs, saved %s", pair.key, len(train), path)
    return path
