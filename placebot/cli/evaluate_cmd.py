"""``placebot evaluate``: the paper's learning experiments (Tables II, III, IV) on a built dataset."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from tqdm import tqdm

from placebot.cli.base import Command
from placebot.dataset.pairs import parse_pairs
from placebot.evaluation.config import StudyConfig, parse_methods
from placebot.evaluation.errors import EvaluationError
from placebot.evaluation.scenarios import parse_scenarios
from placebot.io.atomic import check_writable_dir


class _Lines:
    """Progress as a line per tenth of the work, where stderr is not a terminal (logs, CI)."""

    def __init__(self, label: str, total: int) -> None:
        self.label, self.total, self.done, self.t0 = label, total, 0, time.perf_counter()
        self.next = max(1, total // 10)

    def update(self, n: int) -> None:
        self.done += n
        if self.done >= self.next or self.done == self.total:
            print(
                f"{self.label}: {self.done}/{self.total} models ({time.perf_counter() - self.t0:.0f} s)",
                file=sys.stderr,
                flush=True,
            )
            self.next += max(1, self.total // 10)

    def close(self) -> None:
        pass


class EvaluateCommand(Command):
    name = "evaluate"
    help = "run the study (baselines, SESO/SENO/NESO/NENO, joint/independent/shared) and write a report"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--data", required=True, help="a dataset built by 'placebot dataset build'")
        parser.add_argument("--out", required=True, help="report directory (created)")
        parser.add_argument("--pairs", default=None, help="test pairs, e.g. plate:rack-1,mug:flat (default: the pool)")
        parser.add_argument(
            "--pool",
            default=None,
            help="pairs that may be training tasks (default: all 27); the test pairs must be among them",
        )
        parser.add_argument("--scenarios", default=None, help="SESO,SENO,NESO,NENO (default: all)")
        parser.add_argument(
            "--methods",
            default=None,
            help="chance,flat-upright,lowest-point,independent,joint,shared,boosted (default: all)",
        )
        parser.add_argument(
            "--quick",
            action="store_true",
            help="one grid point per method (C=1; C=1, lambda_S=1, lambda_B=1; 50 trees): no selection",
        )
        parser.add_argument("--workers", type=int, default=0, help="training processes (default: one per CPU)")
        parser.add_argument("--seed", type=int, default=0, help="seed of the random baselines (default 0)")
        parser.add_argument("--no-pictures", action="store_true", help="skip the rendered top-5 pictures")
        parser.add_argument("--no-progress", action="store_true", help="no progress bars")

    def run(self, args: argparse.Namespace) -> int:
        from placebot.evaluation.pictures import render_top5
        from placebot.evaluation.plots import plot_metrics
        from placebot.evaluation.report import recompute, write_report
        from placebot.evaluation.runner import run_study

        if not Path(args.data).is_dir():
            raise EvaluationError(
                f"--data {args.data!r} is not a directory; build one with 'placebot dataset build --out DIR'"
            )
        out = check_writable_dir(args.out)
        kw = {}
        if args.quick:
            from placebot.learning.boosted import BoostedHyper

            kw = {"grid_C": (1.0,), "grid_shared": ((1.0, 1.0, 1.0),), "grid_boosted": (BoostedHyper(max_iter=50),)}
        pool = parse_pairs(args.pool)
        pairs = parse_pairs(args.pairs) if args.pairs else pool
        cfg = StudyConfig(
            pairs=pairs,
            pool=pool,
            scenarios=parse_scenarios(args.scenarios),
            methods=parse_methods(args.methods),
            workers=args.workers,
            seed=args.seed,
            **kw,
        )
        show = not args.no_progress and sys.stderr.isatty()

        def progress(label: str, total: int):
            if show:
                return tqdm(total=total, desc=label, unit="model", file=sys.stderr)
            return _Lines(label, total) if not args.no_progress else None

        if not show:
            print(
                f"evaluating {len(cfg.pairs)} pairs, scenarios {','.join(cfg.scenarios)}, "
                f"methods {','.join(cfg.methods)} ...",
                file=sys.stderr,
                flush=True,
            )
        res = run_study(args.data, cfg, progress)
        rep = write_report(res, out)
        plot_metrics(res.records, out)
        if not args.no_pictures:
            chosen = [p for p in cfg.pairs if p.key in cfg.pictures] or list(cfg.pairs[:1])
            render_top5(args.data, res, chosen, out)
        bad = recompute(out)
        if bad:
            raise EvaluationError("the report does not match its own scores: " + "; ".join(bad[:5]))
        print(f"wrote {out / 'report.md'}, report.json, scores.npz and plots ({res.timings['total_s']:.0f} s)")
        for name, col in rep["averages"].items():
            print(f"  {name:20s} R0 {col['r0']:7.2f}  Pre@5 {col['pre5']:.2f}  ({col['pairs']} pairs)")
        return 0
