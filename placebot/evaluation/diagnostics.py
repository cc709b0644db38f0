"""Diagnostics of the study (issue 16): rankings that separate "the labels conflict between
tasks" from "the learner or the code is wrong". They are reported beside the methods and are
never methods themselves.

- **Orientation prior** (NENO): rank a test pair's candidates by how often their orientation
  (one of the 18) was valid in the NENO training tasks (training splits; the mean over tasks of
  each task's valid fraction among its candidates in that orientation). It sees no geometry at
  all: where it matches a learned method, that method has learned little more than "which
  orientations are usually right".
- **Preferred-tilt oracle** (NENO): a learned ranking (the NENO scores it is given), with every
  candidate at the test pair's preferred tilt (the tilt, of 0, 45, 90, 135 and 180 degrees,
  whose candidates are valid most often in the pair's *training* split) ranked before every
  other. It tells how well the ranking would do if only the preferred orientation were known:
  what remains is where, not how.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from placebot.candidates.orientations import NUM_ORIENTATIONS, ORIENTATION_SPECS
from placebot.evaluation.errors import EvaluationError

TILTS_DEG: np.ndarray = np.array([t for t, _ in ORIENTATION_SPECS])
"""The tilt [deg] of each of the 18 orientations."""


def orientation_prior(orientations: Sequence[np.ndarray], valid: Sequence[np.ndarray]) -> np.ndarray:
    """(18,) per orientation, the mean over tasks of the valid fraction of the task's candidates
    in that orientation (tasks without a candidate in it are left out; 0 when none has one)."""
    if len(orientations) != len(valid) or not orientations:
        raise EvaluationError("orientation_prior needs one orientation and one label vector per task")
    num = np.zeros(NUM_ORIENTATIONS)
    den = np.zeros(NUM_ORIENTATIONS)
    for o, v in zip(orientations, valid):
        o = np.asarray(o, dtype=np.int64)
        v = np.asarray(v, dtype=bool)
        n = np.bincount(o, minlength=NUM_ORIENTATIONS)
        k = np.bincount(o, weights=v.astype(float), minlength=NUM_ORIENTATIONS)
        has = n > 0
        num[has] += k[has] / n[has]
        den[has] += 1
    return np.where(den > 0, num / np.maximum(den, 1), 0.0)


def orientation_prior_scores(
    train_orientations: Sequence[np.ndarray], train_valid: Sequence[np.ndarray], test_orientations: np.ndarray
) -> np.ndarray:
    """Scores (N,) of the test candidates: the prior of their orientation (ties by index)."""
    return orientation_prior(train_orientations, train_valid)[np.asarray(test_orientations, dtype=np.int64)]


def preferred_tilt(orientations: np.ndarray, valid: np.ndarray) -> float:
    """The tilt [deg] whose candidates are valid most often (the lowest tilt on a tie)."""
    o = np.asarray(orientations, dtype=np.int64)
    v = np.asarray(valid, dtype=bool)
    best, best_f = float(TILTS_DEG[0]), -1.0
    for t in sorted(set(TILTS_DEG.tolist())):
        m = TILTS_DEG[o] == t
        f = float(v[m].mean()) if m.any() else 0.0
        if f > best_f:
            best, best_f = float(t), f
    return best


def preferred_tilt_oracle_scores(
    scores: np.ndarray, train_orientations: np.ndarray, train_valid: np.ndarray, test_orientations: np.ndarray
) -> np.ndarray:
    """``scores`` (N,) with the candidates at the pair's preferred tilt (from its training split)
    moved ahead of all others, their order kept."""
    s = np.asarray(scores, dtype=np.float64)
    at = TILTS_DEG[np.asarray(test_orientations, dtype=np.int64)] == preferred_tilt(train_orientations, train_valid)
    span = float(np.ptp(s)) + 1.0 if len(s) else 1.0
    return s + span * at
