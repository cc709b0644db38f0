"""Feature throughput: candidates per second on one core (issue 3's goal: 20,000/s, i.e. 1800
candidates in under 0.1 s), for an object of 1000 points and an area of 5000.

    .venv/bin/python bench/features.py

Candidates are generated here (seed 0) and repeated up to 1800. Prints a Markdown table and
saves bench/results/features.json.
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

from placebot.candidates.generate import generate_candidates
from placebot.features import FeatureConfig, featurize, point_clouds
from placebot.features.contacts import BelowIndex
from placebot.shapes.registry import get_shape

PAIRS = (("plate", "rack-1"), ("mug", "flat"), ("spoon", "pen-holder"), ("martini", "stemware-holder"))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    cfg = FeatureConfig()
    rows = []
    if True:  # one process; these numpy operations are single-threaded
        for o, a in PAIRS:
            obj, area = get_shape(o, "object"), get_shape(a, "area")
            poses = generate_candidates(obj, area, seed=0).poses
            poses = np.concatenate([poses] * (1800 // len(poses) + 1))[:1800]
            op, apts = point_clouds(obj, area, cfg, seed=0)
            index = BelowIndex.build(apts, cfg.contact_cell_m)
            best = float("inf")
            for _ in range(args.repeats):
                t = time.process_time()
                featurize(op, apts, poses, cfg, index)
                best = min(best, time.process_time() - t)
            rows.append({"pair": f"{o}:{a}", "candidates": len(poses), "cpu_s": best, "per_s": len(poses) / best})
            print(f"  {o}:{a}: 1800 candidates in {best:.3f} CPU s", file=sys.stderr)
    result = {"date": time.strftime("%Y-%m-%d %H:%M"),
              "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}", "rows": rows}
    out = Path(__file__).parent / "results"
    out.mkdir(exist_ok=True)
    (out / "features.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"Feature throughput, one core ({result['machine']}, {result['date']}), best of {args.repeats}:\n")
    print("| pair | candidates | CPU s | candidates / s |")
    print("|---|---:|---:|---:|")
    for r in rows:
        print(f"| {r['pair']} | {r['candidates']} | {r['cpu_s']:.3f} | {r['per_s']:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
