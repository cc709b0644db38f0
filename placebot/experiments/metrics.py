"""Table V's metrics from recorded trials (pure functions on the JSON-ready trial records).

A trial is ``{"model", "pair", "trial", "attempts": [...], ...}``; an attempt is
``{"placed": bool, "stable": bool | None, "preferred": bool | None, "rank": int | None, ...}``:
``placed`` when the daemon carried out a placement on the arm (its reply's outcome was
``placed``) and the cell judged it (``stable``, ``preferred``: the ground truth's outcome once
the object settled), ``rank`` the placed candidate's rank in the model's list (1 is best).
An attempt *succeeds* when it was placed, stable and preferred.

- ``R0`` of a trial: the number of the first attempt that succeeded (1 when the first
  executed placement succeeded); None when none of its attempts did.
- ``rank`` of a trial: the model rank of the placement that succeeded (the paper's "rank of
  the first valid placement", as the daemon skips the candidates that fail verification);
  None when none did.
- ``P_stability`` [%]: of the trials whose first attempt was placed, the share whose first
  placement was stable; ``P_preference`` [%]: the share that was stable and preferred (the
  paper counts a stable placement that is not the preferred one as a failure).

Per (model, pair) the trials' values are averaged (None values left out, their number kept);
the "average" row of a model is the mean of its pairs' values, as the paper's Average row.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

STAT_KEYS: tuple[str, ...] = ("r0", "rank", "p_stability", "p_preference")


def attempt_succeeded(attempt: Mapping[str, Any]) -> bool:
    """Placed, stable and preferred."""
    return bool(attempt.get("placed")) and attempt.get("stable") is True and attempt.get("preferred") is True


def trial_r0(trial: Mapping[str, Any]) -> int | None:
    """The number (from 1) of the trial's first attempt that succeeded; None if none did."""
    for i, a in enumerate(trial["attempts"]):
        if attempt_succeeded(a):
            return i + 1
    return None


def trial_rank(trial: Mapping[str, Any]) -> int | None:
    """The model rank of the trial's first placement that succeeded; None if none did."""
    for a in trial["attempts"]:
        if attempt_succeeded(a):
            return a.get("rank")
    return None


def first_placement(trial: Mapping[str, Any]) -> Mapping[str, Any] | None:
    """The trial's first attempt when it was placed, else None (nothing was executed first)."""
    attempts = trial["attempts"]
    return attempts[0] if attempts and attempts[0].get("placed") else None


def _mean(values: Sequence[float]) -> float | None:
    return sum(values) / len(values) if values else None


def group_stats(trials: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The metrics of a group of trials: ``trials`` (how many), ``placed`` (how many had a
    first placement), ``r0`` and ``rank`` (means over the trials that succeeded; ``failed``
    counts the others), ``p_stability`` and ``p_preference`` [%] (None when nothing was placed)."""
    r0s = [r for r in (trial_r0(t) for t in trials) if r is not None]
    ranks = [r for r in (trial_rank(t) for t in trials) if r is not None]
    firsts = [f for f in (first_placement(t) for t in trials) if f is not None]
    return {
        "trials": len(trials),
        "placed": len(firsts),
        "failed": len(trials) - len(r0s),
        "r0": _mean(r0s),
        "rank": _mean(ranks),
        "p_stability": _mean([100.0 * (f.get("stable") is True) for f in firsts]),
        "p_preference": _mean([100.0 * attempt_succeeded(f) for f in firsts]),
    }


def summarize(trials: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """``{"per_pair": {model: {pair: group_stats}}, "average": {model: {...}}}``, models and
    pairs in the order of their first trial. The average of a statistic is the mean over the
    pairs that have it; ``trials``, ``placed`` and ``failed`` are summed."""
    groups: dict[str, dict[str, list[Mapping[str, Any]]]] = {}
    for t in trials:
        groups.setdefault(t["model"], {}).setdefault(t["pair"], []).append(t)
    per_pair = {m: {p: group_stats(ts) for p, ts in by_pair.items()} for m, by_pair in groups.items()}
    average = {}
    for m, rows in per_pair.items():
        avg: dict[str, Any] = {k: sum(r[k] for r in rows.values()) for k in ("trials", "placed", "failed")}
        for k in STAT_KEYS:
            avg[k] = _mean([r[k] for r in rows.values() if r[k] is not None])
        average[m] = avg
    return {"per_pair": per_pair, "average": average}
