"""Entry point of the ``placebot`` console script: a registry of commands."""

from __future__ import annotations

import argparse
import logging
import os
import sys
from collections.abc import Sequence

from placebot import __version__
from placebot.cli.base import Command
from placebot.cli.calibrate_cmd import CalibrateCommand
from placebot.cli.config_cmd import ConfigCommand
from placebot.cli.dataset_cmd import DatasetCommand
from placebot.cli.demo_cmd import DemoCommand
from placebot.cli.evaluate_cmd import EvaluateCommand
from placebot.cli.experiment_cmd import ExperimentCommand
from placebot.cli.library_cmd import LibraryCommand
from placebot.cli.perceive_cmd import PerceiveCommand
from placebot.cli.place_cmd import PlaceCommand
from placebot.cli.plan_cmd import PlanCommand
from placebot.cli.rank_cmd import RankCommand
from placebot.cli.robot_cmd import RobotCommand
from placebot.cli.security_cmd import SecurityCommand
from placebot.cli.serve_cmd import ServeCommand
from placebot.cli.shapes_cmd import ShapesCommand
from placebot.cli.sim_cmd import SimCommand
from placebot.cli.train_cmd import TrainCommand
from placebot.errors import PlacebotError

COMMANDS: tuple[Command, ...] = (
    ShapesCommand(),
    DatasetCommand(),
    TrainCommand(),
    RankCommand(),
    EvaluateCommand(),
    DemoCommand(),
    ServeCommand(),
    PlaceCommand(),
    SimCommand(),
    RobotCommand(),
    PlanCommand(),
    ExperimentCommand(),
    LibraryCommand(),
    PerceiveCommand(),
    ConfigCommand(),
    SecurityCommand(),
    CalibrateCommand(),
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="placebot", description="Learning to place new objects.")
    parser.add_argument("--version", action="version", version=f"placebot {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    sub = parser.add_subparsers(dest="command", required=True, metavar="{" + ",".join(c.name for c in COMMANDS) + "}")
    for cmd in COMMANDS:
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.help)
        cmd.add_arguments(p)
        p.set_defaults(_command=cmd)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        return int(args._command.run(args))
    except PlacebotError as exc:
        print(f"placebot: error: {exc}", file=sys.stderr)
        return 2
    except PermissionError as exc:
        print(f"placebot: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("placebot: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (e.g. `| head`): not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
