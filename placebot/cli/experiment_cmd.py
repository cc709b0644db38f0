"""``placebot experiment robot``: the paper's robot experiments (Table V) on the simulated cell
(the protocol: :mod:`placebot.experiments.robot`)."""

from __future__ import annotations

import argparse

from placebot.cli.base import Command
from placebot.experiments.models import MODEL_KINDS
from placebot.experiments.paper import TABLE_V_PAIRS


class ExperimentCommand(Command):
    name = "experiment"
    help = "the paper's robot experiments (Table V) on the simulated cell"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        sub = parser.add_subparsers(dest="experiment", required=True, metavar="{robot}")
        p = sub.add_parser(
            "robot",
            help="Table V: SESO and NENO models, perturbed trials, daemon + simulated cell",
            description="Table V: SESO and NENO models, perturbed trials, daemon + simulated cell",
        )
        p.add_argument("--data", default=None, help="a built dataset (placebot dataset build), for the NENO models")
        p.add_argument("--out", default="experiment_robot", help="output folder (default experiment_robot)")
        p.add_argument(
            "--pairs",
            default=None,
            metavar="OBJECT:AREA,...",
            help=f"pairs (default Table V's ten: {','.join(TABLE_V_PAIRS)})",
        )
        p.add_argument("--trials", type=int, default=5, help="trials per pair and model (default 5)")
        p.add_argument(
            "--models",
            default=",".join(MODEL_KINDS),
            help=f"model kinds, comma-separated (default {','.join(MODEL_KINDS)})",
        )
        p.add_argument("--seed", type=int, default=0, help="seed of the perturbations (default 0)")
        p.add_argument(
            "--realtime-factor",
            type=float,
            default=0.0,
            help="the cell's sim seconds per wall second (default 0: as fast as possible)",
        )
        p.add_argument("--max-attempts", type=int, default=5, help="attempts per trial (default 5)")
        p.add_argument(
            "--top-k", type=int, default=10, help="placements ranked and verified per request (default 10, at most 20)"
        )
        p.add_argument(
            "--pages",
            type=int,
            default=3,
            help="when none of the top-k verifies, ask for the next top-k, up to this many pages (default 3)",
        )
        p.add_argument(
            "--grasps",
            choices=("choose", "own"),
            default="choose",
            help="choose: the daemon picks the grasp (a plan-only request), the object is handed over "
            "in it, then placed (default); own: the object stays in its own grasp",
        )

    def run(self, args: argparse.Namespace) -> int:
        from placebot.experiments.robot import (
            RobotExperimentConfig,
            run_robot_experiment,
        )

        pairs = TABLE_V_PAIRS if args.pairs is None else tuple(p.strip() for p in args.pairs.split(",") if p.strip())
        models = tuple(m.strip().lower() for m in args.models.split(",") if m.strip())
        cfg = RobotExperimentConfig(
            pairs=pairs,
            trials=args.trials,
            models=models,
            seed=args.seed,
            realtime_factor=args.realtime_factor,
            max_attempts=args.max_attempts,
            grasps=args.grasps,
            top_k=args.top_k,
            pages=args.pages,
        )
        doc = run_robot_experiment(cfg, args.out, args.data, progress=lambda line: print(line, flush=True))
        for m, avg in doc["summary"]["average"].items():
            r0 = "-" if avg["r0"] is None else f"{avg['r0']:.2f}"
            ps = "-" if avg["p_stability"] is None else f"{avg['p_stability']:.0f} %"
            pp = "-" if avg["p_preference"] is None else f"{avg['p_preference']:.0f} %"
            print(
                f"{m.upper()}: R0 {r0}, P_stability {ps}, P_preference {pp} over {avg['placed']} first placements "
                f"of {avg['trials']} trials ({avg['failed']} without a success)"
            )
        print(
            f"wrote {args.out}/robot.json, {args.out}/robot.md and pictures in {args.out}/pictures/ "
            f"({doc['wall_s']:.0f} s)"
        )
        return 0
