"""``placebot demo``: build and label one pair, print its statistics, save a picture."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from placebot.cli.base import Command
from placebot.dataset.build import build_dataset
from placebot.dataset.pairs import Pair, parse_pairs
from placebot.render.placements import render_placements
from placebot.shapes.registry import get_shape


def pick_examples(valid: np.ndarray, stable: np.ndarray, per_class: int = 4) -> list[tuple[int, str]]:
    """Up to ``per_class`` indices of valid, stable-not-preferred and unstable placements."""
    out: list[tuple[int, str]] = []
    for mask, lab in ((valid, "valid"), (stable & ~valid, "stable"), (~stable, "unstable")):
        idx = np.flatnonzero(mask)
        if len(idx) > per_class:  # spread over the list, not the first few of one location
            idx = idx[np.linspace(0, len(idx) - 1, per_class).round().astype(int)]
        out += [(int(i), lab) for i in idx]
    return out


def render_pair_file(npz: Path, pair: Pair, png: Path, per_class: int = 4) -> Path | None:
    """A contact sheet of a pair file's valid, stable-not-preferred and unstable placements."""
    with np.load(npz) as z:
        rest, valid, stable = z["rest_poses"], z["valid"], z["stable"]
        trans, rot = z["translation_m"], z["rotation_rad"]
    ex = pick_examples(valid, stable, per_class)
    if not ex:
        return None
    obj, area = get_shape(pair.object, "object"), get_shape(pair.area, "area")
    captions = [f"#{i} {lab} moved {100 * trans[i]:.1f} cm {np.degrees(rot[i]):.0f} deg" for i, lab in ex]
    return render_placements(obj, area, rest[[i for i, _ in ex]], [lab for _, lab in ex], captions, png)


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
