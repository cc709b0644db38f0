"""Reference (PIQP QP) vs fast (certified ADMM) solvers of the shared-sparsity SVM (Eq. 2).

    .venv/bin/python bench/solvers.py [--skip-large]

Synthetic instances from a seeded rng (seed 0): 120 standard-normal features, labels from noisy
linear rules sharing 10 features (plus 3 task-specific ones each). Both solvers run on
10 tasks x 300 samples; the fast one alone also on 27 tasks x 700 samples (~19,000 samples).
C = 1, lam_s = 0.05, lam_b = 0.5. Prints a Markdown table (CPU seconds, ``time.process_time``)
and, with ``--save``, writes bench/results/solvers.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from placebot.learning import solve_shared_fast

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repo root: the test oracles in tests/
from tests.shared_qp_reference import solve_shared_qp


def instance(r: int, n: int, p: int = 120, seed: int = 0):
    rng = np.random.default_rng(seed)
    wt = np.zeros((r, p))
    shared = rng.choice(p, 10, replace=False)
    wt[:, shared] = rng.normal(size=10) + 0.3 * rng.normal(size=(r, 10))
    for i in range(r):
        wt[i, rng.choice(p, 3)] += rng.normal(size=3)
    Xs = [rng.normal(size=(n, p)) for _ in range(r)]
    ys = [np.where(X @ wt[i] + 0.5 * rng.normal(size=n) > 0, 1.0, -1.0) for i, X in enumerate(Xs)]
    return Xs, ys


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--skip-large", action="store_true", help="skip the 27 x 700 instance")
    ap.add_argument("--save", action="store_true", help="write bench/results/solvers.json")
    ap.add_argument("--tol", type=float, default=1e-6, help="fast solver's relative-gap target")
    args = ap.parse_args()
    C, lam_s, lam_b = 1.0, 0.05, 0.5
    rows = []
    sizes = [(10, 300, True)] + ([] if args.skip_large else [(27, 700, False)])
    for r, n, with_ref in sizes:
        Xs, ys = instance(r, n)
        name = f"{r} x {n} x 120"
        ref = solve_shared_qp(Xs, ys, C, lam_s, lam_b) if with_ref else None
        fast = solve_shared_fast(Xs, ys, C, lam_s, lam_b, tol=args.tol)
        for res in ([ref] if ref else []) + [fast]:
            rows.append(
                {
                    "instance": name,
                    "solver": res.solver,
                    "status": res.status,
                    "objective": res.objective,
                    "relative_gap": res.relative_gap,
                    "iterations": res.iterations,
                    "cpu_s": res.time_s,
                    "rel_diff_vs_ref": None if ref is None else (res.objective - ref.objective) / abs(ref.objective),
                    "speedup_vs_ref": None if ref is None else ref.time_s / res.time_s,
                }
            )
    result = {
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "C": C,
        "lam_s": lam_s,
        "lam_b": lam_b,
        "rows": rows,
    }
    if args.save:
        out = Path(__file__).parent / "results"
        out.mkdir(exist_ok=True)
        (out / "solvers.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"Eq. 2 solvers ({result['machine']}, {result['date']}), C={C}, lam_s={lam_s}, lam_b={lam_b}:\n")
    print("| instance | solver | status | objective | rel. gap | vs ref | iterations | CPU s | ref CPU / CPU |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|")
    for w in rows:
        g = "n/a" if w["relative_gap"] is None else f"{w['relative_gap']:.1e}"
        d = "" if w["rel_diff_vs_ref"] is None else f"{w['rel_diff_vs_ref']:+.1e}"
        s = "" if w["speedup_vs_ref"] is None else f"{w['speedup_vs_ref']:.2f}"
        print(
            f"| {w['instance']} | {w['solver']} | {w['status']} | {w['objective']:.6f} | {g} | {d} | "
            f"{w['iterations']} | {w['cpu_s']:.2f} | {s} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
