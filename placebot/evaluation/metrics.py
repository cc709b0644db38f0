"""The paper's ranking metrics (Evaluation Metrics): R0 and Pre@k.

A ranking is given by scores (higher is better) over the test candidates of one pair.
**Ties** are broken deterministically by candidate index: among equal scores, the candidate
stored first in the pair file ranks first (``numpy.argsort(-scores, kind="stable")``).
"""

from __future__ import annotations

import numpy as np

from placebot.evaluation.errors import EvaluationError


def ranking(scores: np.ndarray) -> np.ndarray:
    """Candidate indices best first; ties by index (the documented rule)."""
    s = np.asarray(scores, dtype=np.float64)
    if s.ndim != 1 or len(s) == 0:
        raise EvaluationError(f"scores must be a non-empty vector, got shape {s.shape}")
    if not np.all(np.isfinite(s)):
        raise EvaluationError("scores have non-finite values (NaN or inf)")
    return np.argsort(-s, kind="stable")


def _ranked_valid(scores: np.ndarray, valid: np.ndarray) -> np.ndarray:
    v = np.asarray(valid, dtype=bool)
    order = ranking(scores)
    if v.shape != (len(order),):
        raise EvaluationError(f"valid has shape {v.shape}; it must match the {len(order)} scores")
    return v[order]


def r0(scores: np.ndarray, valid: np.ndarray) -> int:
    """Rank (1 = best) of the first valid placement; an error when none is valid."""
    rv = _ranked_valid(scores, valid)
    hits = np.flatnonzero(rv)
    if len(hits) == 0:
        raise EvaluationError("no valid placement among the ranked candidates: R0 is undefined")
    return int(hits[0]) + 1


def precision_at(scores: np.ndarray, valid: np.ndarray, k: int = 5) -> float:
    """Fraction of valid placements among the top ``k`` (Pre@5 for k = 5)."""
    if int(k) != k or k < 1:
        raise EvaluationError(f"k must be a positive integer, got {k!r}")
    rv = _ranked_valid(scores, valid)
    if len(rv) < k:
        raise EvaluationError(f"only {len(rv)} candidates; Pre@{k} needs at least {k}")
    return float(rv[:k].mean())
