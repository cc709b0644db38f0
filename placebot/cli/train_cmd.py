"""``placebot train``: a placement model from a built dataset's training split."""

from __future__ import annotations

import argparse

from placebot.cli.base import Command
from placebot.dataset.pairs import parse_pairs
from placebot.dataset.read import load_tasks
from placebot.features import FEATURE_VERSION
from placebot.learning.model import METHODS
from placebot.learning.train import DEFAULT_HYPER, train_model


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

    def run(self, args: argparse.Namespace) -> int:
        pairs = parse_pairs(args.train_pairs)
        tasks, digest = load_tasks(args.data, pairs, "train")
        model = train_model(tasks, args.method, FEATURE_VERSION, digest, C=args.C, lam_s=args.lam_s, lam_b=args.lam_b)
        path = model.save(args.out)
        n = sum(len(y) for _, y in tasks.values())
        pos = sum(int(y.sum()) for _, y in tasks.values())
        s = model.solver
        print(f"{args.method} model on {len(tasks)} tasks, {n} placements ({pos} valid): objective {s['objective']:.6g}, "
              f"relative duality gap {s['relative_gap']:.2e} ({s['status']}, {s['iterations']} iterations, "
              f"{s['time_s']:.1f} CPU s) -> {path}")
        return 0
