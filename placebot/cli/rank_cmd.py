"""``placebot rank``: candidates of an object in an area, scored by a model, best first."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from placebot.cli.base import Command
from placebot.features import FEATURE_VERSION
from placebot.learning.errors import LearningError
from placebot.learning.model import load_model
from placebot.ranking import score_candidates, verify_placements
from placebot.shapes.registry import get_shape

DEFAULT_MODEL = Path(__file__).resolve().parents[1] / "models" / "shared_all.npz"


class RankCommand(Command):
    name = "rank"
    help = "rank candidate placements of an object in an area with a trained model"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--object", required=True, help="an object name or a mesh file")
        parser.add_argument("--area", required=True, help="an area name or a mesh file")
        parser.add_argument("--model", default=str(DEFAULT_MODEL), help="model file (default: the shipped model)")
        parser.add_argument("--top", type=int, default=5, help="how many to print (default 5)")
        parser.add_argument("--seed", type=int, default=0, help="candidate seed (default 0)")
        parser.add_argument("--verify", action="store_true", help="simulate the top placements and report stability")
        parser.add_argument("--json", action="store_true", help="print JSON")

    def run(self, args: argparse.Namespace) -> int:
        if args.top < 1:
            raise LearningError(f"--top must be at least 1, got {args.top}")
        t0 = time.perf_counter()
        model = load_model(args.model, FEATURE_VERSION)
        obj, area = get_shape(args.object, "object"), get_shape(args.area, "area")
        load_s = time.perf_counter() - t0
        scored = score_candidates(obj, area, model, args.seed)
        top = scored.top(args.top)
        rows = [r.to_json() for r in top]
        timings = {
            "candidates_s": load_s + scored.timings_s["candidates_s"],
            "features_and_scores_s": scored.timings_s["features_and_scores_s"],
        }
        if args.verify:
            t2 = time.perf_counter()
            checks = verify_placements(obj, area, np.stack([r.T_area_object for r in top]))
            for r, v in zip(rows, checks):
                r["verify"] = v.to_json()
            timings["verify_s"] = time.perf_counter() - t2
        pair = scored.pair
        out = {
            "object": obj.name,
            "area": area.name,
            "model": str(args.model),
            "method": model.method,
            "scored_by": scored.scored_by,
            "candidates": len(scored),
            "top": rows,
            "timings_s": timings,
        }
        if args.json:
            print(json.dumps(out, indent=2))
            return 0
        print(f"{pair}: {len(scored)} candidates, scored by {out['scored_by']} ({model.method} model {args.model})")
        for r in rows:
            T = np.asarray(r["T_area_object"])
            line = (
                f"#{r['rank']} score {r['score']:+.3f} candidate {r['candidate']} at {np.round(T[:3, 3], 3).tolist()}"
            )
            if "verify" in r:
                v = r["verify"]
                line += f"  {'stable' if v['stable'] else 'UNSTABLE'}{', preferred' if v['preferred'] else ''} (moved {100 * v['moved_m']:.1f} cm, {v['turned_deg']:.0f} deg)"
            print(line)
        return 0
