"""Averages of study records: overall (over pairs, as the paper's "Average" row), by area and
by object (Table IV's two halves), and the paper's expected orderings checked on them."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

COLUMNS: tuple[tuple[str, str | None], ...] = (
    ("chance", None),
    ("flat-upright", None),
    ("lowest-point", None),
    ("independent", "SESO"),
    ("independent", "SENO"),
    ("independent", "NESO"),
    ("independent", "NENO"),
    ("shared", "NENO"),
    ("shared", "SESO"),
    ("shared", "SENO"),
    ("shared", "NESO"),
    ("joint", "NENO"),
    ("boosted", "SESO"),
    ("boosted", "SENO"),
    ("boosted", "NESO"),
    ("boosted", "NENO"),
    ("independent-raw", "NENO"),
    ("shared-raw", "NENO"),
    ("orientation-prior", "NENO"),
    ("oracle-tilt", "NENO"),
)
"""Table IV's columns (the paper's eight, then ours: shared sparsity in the other scenarios, joint,
boosted trees in all four, voting by the paper's raw mean, and the two diagnostics)."""

LEARNED_COLUMNS: tuple[tuple[str, str], ...] = tuple(
    (m, s) for m, s in COLUMNS if s is not None and m in ("independent", "shared", "joint", "boosted")
)
DIAGNOSTIC_METHODS: tuple[str, ...] = ("orientation-prior", "oracle-tilt")


def column_name(method: str, scenario: str | None) -> str:
    return method if scenario is None else f"{method}/{scenario}"


def select(records: Iterable[dict], method: str, scenario: str | None, features: str = "all") -> list[dict]:
    return [r for r in records if r["method"] == method and r["scenario"] == scenario and r["features"] == features]


def mean_of(recs: list[dict]) -> tuple[float | None, float | None, int]:
    """(mean R0, mean Pre@5, pairs averaged) over available records; None when none is."""
    ok = [r for r in recs if r["available"]]
    if not ok:
        return None, None, 0
    return float(np.mean([r["r0"] for r in ok])), float(np.mean([r["pre5"] for r in ok])), len(ok)


def grouped(records: list[dict], method: str, scenario: str | None, by: str, features: str = "all") -> dict:
    """``by`` = "area" or "object": group -> (mean R0, mean Pre@5, n)."""
    recs = select(records, method, scenario, features)
    groups: dict[str, list[dict]] = {}
    for r in recs:
        groups.setdefault(r[by], []).append(r)
    return {g: mean_of(v) for g, v in groups.items()}


def orderings(records: list[dict]) -> list[tuple[str, bool | None]]:
    """The paper's expectations, each True/False on these records (None: not measured)."""

    def avg(m, s, f="all"):
        return mean_of(select(records, m, s, f))

    checks: list[tuple[str, bool | None]] = []

    def cmp(text, a, b, key=1):  # key 1: Pre@5 higher is better
        if a[2] == 0 or b[2] == 0:
            checks.append((text, None))
        else:
            checks.append((text, bool(a[key] >= b[key])))

    heur = [avg(m, None) for m in ("chance", "flat-upright", "lowest-point")]
    learned = [avg("independent", s) for s in ("SESO", "SENO", "NESO", "NENO")] + [avg("shared", "NENO")]
    if all(h[2] for h in heur) and all(x[2] for x in learned):
        checks.append(
            (
                "every learned column beats every heuristic in mean Pre@5",
                bool(min(x[1] for x in learned) > max(h[1] for h in heur)),
            )
        )
    else:
        checks.append(("every learned column beats every heuristic in mean Pre@5", None))
    cmp("independent: SESO >= SENO (Pre@5)", avg("independent", "SESO"), avg("independent", "SENO"))
    cmp("independent: SENO >= NESO (Pre@5)", avg("independent", "SENO"), avg("independent", "NESO"))
    cmp("NENO: shared >= independent (Pre@5)", avg("shared", "NENO"), avg("independent", "NENO"))
    cmp("NENO: independent >= joint (Pre@5)", avg("independent", "NENO"), avg("joint", "NENO"))
    # issue 16's goals: every transfer scenario of a method better than chance and both heuristics
    for m in ("independent", "shared", "boosted"):
        cols = [avg(m, s) for s in ("SENO", "NESO", "NENO")]
        if not all(h[2] for h in heur) or not all(c[2] for c in cols):
            checks.append((f"{m}: SENO, NESO and NENO each beat chance and both heuristics on R0 and Pre@5", None))
            continue
        ok = all(c[1] > max(h[1] for h in heur) and c[0] < min(h[0] for h in heur) for c in cols)
        checks.append((f"{m}: SENO, NESO and NENO each beat chance and both heuristics on R0 and Pre@5", bool(ok)))
    return checks
