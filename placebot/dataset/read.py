"""Reading a built dataset's features and labels for training and evaluation."""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from placebot.dataset.build import Job
from placebot.dataset.errors import DatasetError
from placebot.dataset.pairs import Pair


def load_tasks(
    data: str | Path, pairs: Sequence[Pair], split: str
) -> tuple[dict[str, tuple[np.ndarray, np.ndarray]], str]:
    """pair key -> (features (n,120) float32, valid (n,) bool) for ``split``, and a digest of
    the files' contents (their stored input digests)."""
    d = Path(data)
    tasks: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    h = hashlib.sha256()
    for pair in pairs:
        path = d / Job(pair, split).filename
        if not path.is_file():
            raise DatasetError(f"no pair file {str(path)!r}; build it with 'placebot dataset build --pairs {pair.key}'")
        try:
            with np.load(path, allow_pickle=False) as z:
                if "features" not in z.files:
                    raise DatasetError(f"{str(path)!r} has no features (built by an older placebot); rebuild it")
                tasks[pair.key] = (z["features"], z["valid"])
                h.update(str(z["digest"]).encode())
        except (OSError, ValueError, KeyError, EOFError) as exc:
            raise DatasetError(f"{str(path)!r} is not a readable pair file: {exc}") from exc
    return tasks, h.hexdigest()[:32]
