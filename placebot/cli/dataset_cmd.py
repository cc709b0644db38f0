"""``placebot dataset build``."""

from __future__ import annotations

import argparse

from placebot.cli.base import Command
from placebot.dataset.build import build_dataset
from placebot.dataset.pairs import parse_pairs, parse_splits


class DatasetCommand(Command):
    name = "dataset"
    help = "build the study's labelled dataset"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        sub = parser.add_subparsers(dest="dataset_cmd", required=True, metavar="{build,crosscheck,show,digest}")
        b = sub.add_parser("build", help="candidates and physics labels per pair and split")
        b.add_argument("--out", required=True, help="output folder")
        b.add_argument("--pairs", default=None, help="comma-separated OBJECT:AREA pairs (default: all 27)")
        b.add_argument("--split", default="both", help="train, test or both (default both)")
        b.add_argument("--seed", type=int, default=0, help="build seed (default 0)")
        b.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores)")
        b.add_argument(
            "--unlowered",
            action="store_true",
            help="keep candidates where they are drawn in the box, not lowered onto a support (the paper's apparent way)",
        )
        b.add_argument("--no-progress", action="store_true", help="no progress bar")
        c = sub.add_parser("crosscheck", help="re-simulate a sample of the labels in MuJoCo and report agreement")
        c.add_argument("--data", required=True, help="a built dataset folder")
        c.add_argument("--pairs", default=None, help="comma-separated OBJECT:AREA pairs (default: all 27)")
        c.add_argument("--split", default="both", help="train, test or both (default both)")
        c.add_argument("--per-class", type=int, default=10, help="stable and unstable placements per file (default 10)")
        c.add_argument("--seed", type=int, default=0)
        c.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores)")
        c.add_argument("--no-progress", action="store_true", help="no progress bar")
        sh = sub.add_parser("show", help="pictures of a pair file's placements: valid, stable only, unstable")
        sh.add_argument("--data", required=True, help="a built dataset folder")
        sh.add_argument("--pair", required=True, help="OBJECT:AREA")
        sh.add_argument("--split", default="train", choices=("train", "test"))
        sh.add_argument("--per-class", type=int, default=4, help="placements of each kind (default 4)")
        sh.add_argument("--out", default=None, help="PNG path (default DATA/OBJECT__AREA__SPLIT.png)")

        dg = sub.add_parser("digest", help="digest of a built dataset's contents, and of the shapes' surfaces")
        dg.add_argument("--data", required=True, help="a built dataset folder")
        dg.add_argument("--files", action="store_true", help="also every file's digest")

    def run(self, args: argparse.Namespace) -> int:
        if args.dataset_cmd == "digest":
            from placebot.dataset.digest import content_digest, surface_digest
            from placebot.dataset.pairs import STUDY_PAIRS
            from placebot.shapes.registry import get_shape

            digest, files = content_digest(args.data)
            print(f"dataset {digest} ({len(files)} files)")
            if args.files:
                for name, d in files.items():
                    print(f"  {name} {d}")
            objects = sorted({p.object for p in STUDY_PAIRS})
            areas = sorted({p.area for p in STUDY_PAIRS})
            print("object surfaces: " + ", ".join(f"{n} {surface_digest(get_shape(n, 'object'))}" for n in objects))
            print("area surfaces: " + ", ".join(f"{n} {surface_digest(get_shape(n, 'area'))}" for n in areas))
            return 0
        if args.dataset_cmd == "show":
            from pathlib import Path

            from placebot.dataset.build import Job
            from placebot.dataset.errors import DatasetError
            from placebot.render.pair_file import render_pair_file

            (pair,) = parse_pairs(args.pair)
            job = Job(pair, args.split)
            npz = Path(args.data) / job.filename
            if not npz.is_file():
                raise DatasetError(
                    f"no pair file {str(npz)!r}; build it with 'placebot dataset build --pairs {pair.key}'"
                )
            png = render_pair_file(npz, pair, Path(args.out) if args.out else npz.with_suffix(".png"), args.per_class)
            print(png if png is not None else f"{job.filename} has no placements to show")
            return 0
        if args.dataset_cmd == "crosscheck":
            from placebot.dataset.crosscheck import crosscheck

            r = crosscheck(
                args.data,
                parse_pairs(args.pairs),
                parse_splits(args.split),
                args.per_class,
                args.seed,
                show_progress=not args.no_progress,
                workers=args.workers,
            )
            print(
                f"stable: {r['agree']} of {r['checked']} placements agree between PyBullet and MuJoCo "
                f"({100 * (r['agreement'] or 0):.1f} %); valid: {r['valid_agree']} agree "
                f"({100 * (r['valid_agreement'] or 0):.1f} %); report: {args.data}/crosscheck.md"
            )
            return 0
        pairs = parse_pairs(args.pairs)
        splits = parse_splits(args.split)
        from placebot.candidates.config import CandidateConfig
        from placebot.dataset.label import LabelSettings

        settings = LabelSettings(candidates=CandidateConfig(lower=not args.unlowered))
        summary = build_dataset(
            args.out,
            pairs,
            splits,
            seed=args.seed,
            workers=args.workers,
            show_progress=not args.no_progress,
            settings=settings,
        )
        t = summary["totals"]
        print(
            f"{len(summary['pairs'])} pair files in {args.out}: {t['candidates']} candidates, "
            f"{t['collision_free']} collision-free, {t['stable']} stable, {t['valid']} valid "
            f"({summary['run']['built']} built, {summary['run']['skipped']} skipped, {summary['run']['wall_s']:.1f} s)"
        )
        for f in summary["failures"]:
            print(f"no valid placement: {f['pair']} ({f['split']}): {f['why']}")
        return 1 if summary["failures"] else 0
