"""``placebot demo``: build and label one pair, print its statistics, save a picture."""

from __future__ import annotations

import argparse
from pathlib import Path


from placebot.cli.base import Command
from placebot.dataset.build import build_dataset
from placebot.dataset.pairs import parse_pairs
from placebot.render.pair_file import render_pair_file


class DemoCommand(Command):
    name = "demo"
    help = "build and label one pair on the simulated placing world and print its statistics"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--out", default="demo_out", help="output folder (default demo_out)")
        parser.add_argument("--pair", default="plate:rack-1", help="OBJECT:AREA (default plate:rack-1)")
        parser.add_argument("--seed", type=int, default=0)
        parser.add_argument("--workers", type=int, default=None)

    def run(self, args: argparse.Namespace) -> int:
        (pair,) = parse_pairs(args.pair)[:1] or parse_pairs(None)[:1]
        out = Path(args.out)
        summary = build_dataset(out / "dataset", [pair], ["train", "test"], seed=args.seed, workers=args.workers)
        print(f"placebot demo: {pair.key} (seed {args.seed})")
        print(f"{'split':<6} {'candidates':>10} {'collision-free':>15} {'stable':>7} {'preferred':>10} {'valid':>6}")
        for r in summary["pairs"]:
            print(
                f"{r['split']:<6} {r['candidates']:>10} {r['collision_free']:>15} {r['stable']:>7} "
                f"{r['preferred']:>10} {r['valid']:>6}"
            )
        print(f"preference rule: {summary['pairs'][0]['rule']}")
        png = render_pair_file(out / "dataset" / f"{pair.stem}__train.npz", pair, out / f"{pair.stem}__train.png")
        if png is not None:
            print(f"picture of rest poses: {png}")
        print(f"dataset and summary: {out / 'dataset'}")
        return 0 if not summary["failures"] else 1
