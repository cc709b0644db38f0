"""The ``--executor`` and ``--address`` options of the batch commands (dataset build, evaluate)."""

from __future__ import annotations

import argparse

from placebot.executors.base import Executor
from placebot.executors.registry import DEFAULT_EXECUTOR, EXECUTORS, make_executor


def add_executor_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--executor",
        choices=tuple(EXECUTORS),
        default=DEFAULT_EXECUTOR,
        help="where the jobs run: process (local worker processes, the default) or ray",
    )
    parser.add_argument(
        "--address",
        default=None,
        help="with --executor ray: the cluster (e.g. ray://HEAD:10001 or auto); default: a local Ray instance",
    )


def executor_from_args(args: argparse.Namespace, workers: int | None) -> Executor | None:
    """The executor asked for; None for the default process pool with no address (the command's
    own default then applies)."""
    if args.executor == DEFAULT_EXECUTOR and not args.address:
        return None
    return make_executor(args.executor, workers, args.address)
