"""``placebot train``: a placement model from a built dataset's training split."""

from __future__ import annotations

import argparse
import dataclasses
import sys

from placebot.cli.base import Command
from placebot.dataset.pairs import parse_pairs
from placebot.dataset.read import load_tasks
from placebot.features import FEATURE_VERSION
from placebot.learning.model import METHODS
from placebot.learning.train import DEFAULT_HYPER, train_model


def select_hyper(data: str, pairs, method: str, workers: int) -> tuple[dict, dict]:
    """Leave-one-task-out on the training splits of ``pairs`` (each held out in turn; trained on
    the pairs sharing neither its object nor its area), as ``placebot evaluate`` does."""
    from placebot.evaluation.config import StudyConfig
    from placebot.evaluation.runner import run_study

    cfg = StudyConfig(
        pairs=pairs,
        pool=pairs,
        scenarios=("NENO",),
        methods=(method,),
        workers=workers,
        table2=False,
        selection_only=True,
    )
    sel = run_study(data, cfg).selection[method]
    chosen = sel["chosen"]
    chosen = (chosen,) if isinstance(chosen, float) else tuple(chosen)
    hyper = dict(zip(("C", "lam_s", "lam_b"), chosen))
    return hyper, sel


class TrainCommand(Command):
    name = "train"
    help = "train a joint, independent or shared-sparsity SVM on a dataset's training split"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--data", required=True, help="a built dataset folder")
        parser.add_argument("--method", required=True, choices=METHODS)
        parser.add_argument("--train-pairs", default=None, help="comma-separated OBJECT:AREA pairs (default: all 27)")
        parser.add_argument("--out", required=True, help="model file (.npz)")
        parser.add_argument("--C", type=float, default=DEFAULT_HYPER["C"], help="hinge weight")
        parser.add_argument("--lam-s", type=float, default=DEFAULT_HYPER["lam_s"], help="shared: L1,1 weight on S")
        parser.add_argument("--lam-b", type=float, default=DEFAULT_HYPER["lam_b"], help="shared: L1,inf weight on B")
        parser.add_argument(
            "--select",
            action="store_true",
            help="choose the hyper-parameters on the training splits by leave-one-task-out "
            "(NENO rule; the grid of 'placebot evaluate') instead of --C/--lam-s/--lam-b",
        )
        parser.add_argument("--workers", type=int, default=0, help="--select: processes (default: one per CPU)")
        parser.add_argument("--tol", type=float, default=1e-5, help="relative duality gap to certify (default 1e-5)")

    def run(self, args: argparse.Namespace) -> int:
        pairs = parse_pairs(args.train_pairs)
        tasks, digest = load_tasks(args.data, pairs, "train")
        hyper: dict = {"C": args.C, "lam_s": args.lam_s, "lam_b": args.lam_b}
        selection: dict = {}
        if args.select:
            hyper, selection = select_hyper(args.data, pairs, args.method, args.workers)
            print(f"chose {hyper} by leave-one-task-out on the training splits", file=sys.stderr)
        model = train_model(tasks, args.method, FEATURE_VERSION, digest, tol=args.tol, **hyper)
        if selection:
            model = dataclasses.replace(model, selection=selection)
        path = model.save(args.out)
        n = sum(len(y) for _, y in tasks.values())
        pos = sum(int(y.sum()) for _, y in tasks.values())
        s = model.solver
        print(
            f"{args.method} model on {len(tasks)} tasks, {n} placements ({pos} valid): objective {s['objective']:.6g}, "
            f"relative duality gap {s['relative_gap']:.2e} ({s['status']}, {s['iterations']} iterations, "
            f"{s['time_s']:.1f} CPU s) -> {path}"
        )
        return 0
