"""A built dataset as the study reads it: per pair and split, features and labels; for the
test split also what the heuristic baselines look at (placements and point clouds)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from placebot.baselines.base import CandidateSet
from placebot.dataset.build import Job
from placebot.dataset.errors import DatasetError
from placebot.dataset.pairs import Pair


@dataclass(frozen=True)
class SplitData:
    """One pair file: features (N,120) float32, labels (N,) bool, its stored input digest."""

    features: np.ndarray
    valid: np.ndarray
    stable: np.ndarray
    digest: str
    candidates: CandidateSet


def load_split(data: str | Path, pair: Pair, split: str) -> SplitData:
    """Read ``OBJECT__AREA__SPLIT.npz``; a clear error when it is missing or unreadable."""
    path = Path(data) / Job(pair, split).filename
    if not path.is_file():
        raise DatasetError(
            f"no pair file {str(path)!r}; build it with 'placebot dataset build --out {data} --pairs {pair.key}'"
        )
    try:
        with np.load(path, allow_pickle=False) as z:
            missing = [
                k
                for k in (
                    "features",
                    "valid",
                    "stable",
                    "poses",
                    "orientation_index",
                    "object_points",
                    "area_points",
                    "digest",
                )
                if k not in z.files
            ]
            if missing:
                raise DatasetError(
                    f"{str(path)!r} lacks {', '.join(missing)} (built by an older placebot?); rebuild it"
                )
            cands = CandidateSet(
                poses=z["poses"],
                orientation_index=z["orientation_index"],
                object_points=z["object_points"].astype(np.float64),
                area_points=z["area_points"].astype(np.float64),
                object_name=pair.object,
                supported=z["supported"].astype(bool) if "supported" in z.files else None,
            )
            return SplitData(
                features=z["features"],
                valid=z["valid"].astype(bool),
                stable=z["stable"].astype(bool),
                digest=str(z["digest"]),
                candidates=cands,
            )
    except (OSError, ValueError, KeyError, EOFError) as exc:
        raise DatasetError(f"{str(path)!r} is not a readable pair file: {exc}") from exc


_CACHE: dict[tuple[str, Pair, str], SplitData] = {}


def cached_split(data: str | Path, pair: Pair, split: str) -> SplitData:
    """:func:`load_split`, memoized per process (workers read each file once)."""
    key = (str(Path(data).resolve()), pair, split)
    if key not in _CACHE:
        _CACHE[key] = load_split(data, pair, split)
    return _CACHE[key]
