"""How many verified placements have not settled when the stability simulation stops.

    .venv/bin/python bench/settling.py [--top-k 20] [--long-s 10] [--no-save]

For each of the 27 study pairs: the shipped model's best ``--top-k`` candidates (seed 0) are
simulated as verification does (``StabilityConfig()``: released at rest, judged at rest or at
the 3 s cap, then nudged); of those judged stable and preferred, how many had not settled by
the cap (their kinetic energy still changing: the object still creeping). Each of those is
simulated again for ``--long-s`` seconds (no nudge) to show where it goes. Writes
bench/results/settling.json (unless ``--no-save``) and prints a table.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

from placebot.dataset.pairs import STUDY_PAIRS
from placebot.io.atomic import write_json_atomic
from placebot.labels.preferences import preferred
from placebot.learning.model import load_model
from placebot.physics.config import StabilityConfig
from placebot.physics.stability import simulate_placements
from placebot.ranking import score_candidates
from placebot.service.config import SHIPPED_MODEL
from placebot.shapes.registry import get_shape


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--top-k", type=int, default=20, help="candidates per pair (default 20)")
    ap.add_argument("--long-s", type=float, default=10.0, help="the longer simulation of the unsettled ones [s]")
    ap.add_argument("--no-save", action="store_true", help="do not write bench/results/settling.json")
    args = ap.parse_args()
    model = load_model(SHIPPED_MODEL)
    cfg = StabilityConfig()
    long_cfg = cfg.replace(max_time_s=args.long_s, perturb=False)
    rows, total_valid, total_unsettled = [], 0, 0
    for pair in STUDY_PAIRS:
        obj, area = get_shape(pair.object, "object"), get_shape(pair.area, "area")
        poses = np.stack([r.T_area_object for r in score_candidates(obj, area, model, 0).top(args.top_k)])
        res = simulate_placements(obj, area, poses, cfg)
        valid = res.stable & preferred(obj, area, res.rest_poses)
        unsettled = valid & ~res.settled
        total_valid += int(valid.sum())
        total_unsettled += int(unsettled.sum())
        if not unsettled.any():
            continue
        idx = np.flatnonzero(unsettled)
        late = simulate_placements(obj, area, poses[idx], long_cfg)
        rows.append(
            {
                "pair": pair.key,
                "valid": int(valid.sum()),
                "unsettled_at_cap": int(unsettled.sum()),
                "turned_at_cap_deg": np.degrees(res.rotation_rad[idx]).round(2).tolist(),
                f"turned_at_{args.long_s:g}s_deg": np.degrees(late.rotation_rad).round(2).tolist(),
                f"stable_at_{args.long_s:g}s": late.stable.tolist(),
            }
        )
    result = {
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "top_k": args.top_k,
        "cap_s": cfg.max_time_s,
        "long_s": args.long_s,
        "valid": total_valid,
        "unsettled_at_cap": total_unsettled,
        "pairs": rows,
    }
    if not args.no_save:
        write_json_atomic(Path(__file__).parent / "results" / "settling.json", result)
    print(
        f"{total_unsettled} of {total_valid} stable and preferred placements (top {args.top_k} of 27 pairs) had not "
        f"settled at the {cfg.max_time_s:g} s cap:\n"
    )
    print(
        f"| pair | valid | not settled | turned at {cfg.max_time_s:g} s [deg] | turned at {args.long_s:g} s [deg] | "
        f"still stable at {args.long_s:g} s |"
    )
    print("|---|---:|---:|---|---|---:|")
    for r in rows:
        t_cap, t_long = r["turned_at_cap_deg"], r[f"turned_at_{args.long_s:g}s_deg"]
        print(
            f"| {r['pair']} | {r['valid']} | {r['unsettled_at_cap']} | {min(t_cap):.1f}-{max(t_cap):.1f} | "
            f"{min(t_long):.1f}-{max(t_long):.1f} | {sum(r[f'stable_at_{args.long_s:g}s'])} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
