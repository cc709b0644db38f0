"""Labelling throughput and the full dataset build's wall time.

    .venv/bin/python bench/labeling.py            # throughput on a few pairs (about a minute)
    .venv/bin/python bench/labeling.py --full     # plus the full 27-pair build, train and test

Throughput is simulated placements per CPU-second of one process (candidates excluded, then
included). Results are printed as a Markdown table and saved to bench/results/labeling.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

from placebot.candidates.generate import generate_candidates
from placebot.dataset.build import build_dataset
from placebot.dataset.label import split_seed
from placebot.dataset.pairs import STUDY_PAIRS, Pair
from placebot.physics.stability import simulate_placements
from placebot.shapes.registry import get_shape

PAIRS = (
    Pair("plate", "flat"),
    Pair("plate", "rack-1"),
    Pair("spoon", "pen-holder"),
    Pair("martini", "stemware-holder"),
)


def throughput() -> list[dict]:
    rows = []
    for pair in PAIRS:
        obj, area = get_shape(pair.object, "object"), get_shape(pair.area, "area")
        t0 = time.process_time()
        cands = generate_candidates(obj, area, split_seed(0, pair, "train"))
        t1 = time.process_time()
        res = simulate_placements(obj, area, cands.poses)
        t2 = time.process_time()
        n = len(cands.poses)
        rows.append(
            {
                "pair": pair.key,
                "candidates_drawn": cands.num_drawn,
                "simulated": n,
                "stable": int(res.stable.sum()),
                "candidates_cpu_s": t1 - t0,
                "simulation_cpu_s": t2 - t1,
                "sim_placements_per_cpu_s": n / (t2 - t1),
                "labelled_per_cpu_s": n / (t2 - t0),
            }
        )
        print(
            f"  {pair.key}: {n} placements, {n / (t2 - t1):.0f}/s simulated, {n / (t2 - t0):.0f}/s end to end",
            file=sys.stderr,
        )
    return rows


def full_build() -> dict:
    d = Path(tempfile.mkdtemp(prefix="placebot-bench-"))
    try:
        t0 = time.perf_counter()
        s = build_dataset(d, STUDY_PAIRS, ["train", "test"], seed=0, show_progress=True)
        wall = time.perf_counter() - t0
        return {
            "wall_s": wall,
            "totals": s["totals"],
            "workers": s["run"]["workers"],
            "placements_per_cpu_s": s["run"]["placements_per_cpu_s"],
            "failures": s["failures"],
        }
    finally:
        shutil.rmtree(d, ignore_errors=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--full", action="store_true", help="also time the full 27-pair build")
    args = ap.parse_args()
    result: dict = {
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "throughput": throughput(),
    }
    if args.full:
        result["full_build"] = full_build()
    out = Path(__file__).parent / "results"
    out.mkdir(exist_ok=True)
    (out / "labeling.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"Labelling throughput ({result['machine']}, {result['date']}):\n")
    print("| pair | simulated | stable | sim placements / CPU s | labelled / CPU s |")
    print("|---|---:|---:|---:|---:|")
    for r in result["throughput"]:
        print(
            f"| {r['pair']} | {r['simulated']} | {r['stable']} | {r['sim_placements_per_cpu_s']:.0f} | {r['labelled_per_cpu_s']:.0f} |"
        )
    if args.full:
        fb = result["full_build"]
        t = fb["totals"]
        print(
            f"\nFull build, 27 pairs x 2 splits, {fb['workers']} workers: {fb['wall_s']:.0f} s wall; "
            f"{t['collision_free']} of {t['candidates']} collision-free, {t['stable']} stable, {t['valid']} valid."
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
