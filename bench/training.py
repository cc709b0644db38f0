"""The full NENO training per method, and the fast solver against the reference QP on real data.

    .venv/bin/python bench/training.py --data DATA [--save]

DATA is a dataset from ``placebot dataset build`` (seed 0). For each of the 27 study pairs, the
NENO fold trains on the training splits of the pairs that share neither its object nor its
area; each method runs all 27 folds in this one process, one after the other, at the
hyper-parameters the study chose (``placebot evaluate``: independent C = 0.01, joint C = 0.1,
shared C = 0.1, lambda_S = 0.1, lambda_B = 1), each model certified to a relative duality gap
of 1e-3 (the study's tolerance) and, for shared sparsity, also 1e-5. Independent SVMs are one
per task, trained once (27) and shared by all folds. Then the reference (PIQP) and the fast
solver run on the same real instance (the first 4 NENO tasks of plate:rack-1, 150 placements
each), and their objectives and times are compared. Wall seconds (``time.perf_counter``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from placebot.dataset.pairs import STUDY_PAIRS, Pair
from placebot.evaluation.scenarios import training_pairs
from placebot.evaluation.study_data import cached_split
from placebot.learning import solve_shared_fast

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repo root: the test oracles in tests/
from placebot.learning.scaling import Standardizer
from placebot.learning.train import train_model
from tests.shared_qp_reference import solve_shared_qp

HYPER = {"independent": {"C": 0.01}, "joint": {"C": 0.1}, "shared": {"C": 0.1, "lam_s": 0.1, "lam_b": 1.0}}


def tasks_of(data: str, pairs) -> dict:
    return {p.key: (cached_split(data, p, "train").features, cached_split(data, p, "train").valid) for p in pairs}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True)
    ap.add_argument("--save", action="store_true", help="write bench/results/training.json")
    args = ap.parse_args()
    rows = []
    t0 = time.perf_counter()
    for p in STUDY_PAIRS:
        train_model(tasks_of(args.data, [p]), "independent", 1, "", tol=1e-3, **HYPER["independent"])
    rows.append(
        {
            "method": "independent",
            "tol": 1e-3,
            "folds": 27,
            "wall_s": time.perf_counter() - t0,
            "note": "27 per-task SVMs, reused by every fold",
        }
    )
    for method, tol in (("joint", 1e-3), ("shared", 1e-3), ("shared", 1e-5)):
        t0 = time.perf_counter()
        gaps = []
        for p in STUDY_PAIRS:
            m = train_model(tasks_of(args.data, training_pairs("NENO", p)), method, 1, "", tol=tol, **HYPER[method])
            gaps.append(m.solver["relative_gap"])
        rows.append(
            {
                "method": method,
                "tol": tol,
                "folds": 27,
                "wall_s": time.perf_counter() - t0,
                "max_relative_gap": float(max(gaps)),
            }
        )
        print(rows[-1], flush=True)
    # reference vs fast on one real instance
    tr = training_pairs("NENO", Pair("plate", "rack-1"))[:4]
    Xs, ys = [], []
    for q in tr:
        d = cached_split(args.data, q, "train")
        Xs.append(d.features[:150].astype(np.float64))
        ys.append(np.where(d.valid[:150], 1.0, -1.0))
    sc = Standardizer.fit(np.concatenate(Xs))
    Xs = [sc.transform(X) for X in Xs]
    h = HYPER["shared"]
    t0 = time.perf_counter()
    ref = solve_shared_qp(Xs, ys, h["C"], h["lam_s"], h["lam_b"])
    t_ref = time.perf_counter() - t0
    t0 = time.perf_counter()
    fast = solve_shared_fast(Xs, ys, h["C"], h["lam_s"], h["lam_b"], tol=1e-6)
    t_fast = time.perf_counter() - t0
    comp = {
        "instance": f"{len(Xs)} tasks x 150 x 120 ({', '.join(q.key for q in tr)})",
        "reference_s": t_ref,
        "fast_s": t_fast,
        "ratio": t_ref / t_fast,
        "reference_objective": ref.objective,
        "fast_objective": fast.objective,
        "relative_difference": abs(fast.objective - ref.objective) / abs(ref.objective),
        "fast_relative_gap": fast.relative_gap,
    }
    out = {
        "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "neno": rows,
        "reference_vs_fast": comp,
    }
    print(json.dumps(out, indent=1))
    if args.save:
        Path("bench/results").mkdir(parents=True, exist_ok=True)
        Path("bench/results/training.json").write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
