"""``placebot config show|check``: the effective configuration, and a file's validation."""

from __future__ import annotations

import argparse
import sys

from placebot.cli.base import Command
from placebot.io.toml_file import dumps_toml


def _load(path: str | None):  # -> sim_backend.config.SimSetup (the whole file: the daemon's and the cell's sections)
    from sim_backend.config import load_sim_setup

    return load_sim_setup(path)


class ConfigCommand(Command):
    name = "config"
    help = "print the effective configuration (every key, defaults included) or validate a file"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        sub = parser.add_subparsers(dest="action", required=True, metavar="{show,check}")
        show = sub.add_parser("show", help="print the effective configuration as TOML, every default included")
        show.add_argument("--config", metavar="FILE", help="the TOML file (default: none, the built-in defaults)")
        check = sub.add_parser("check", help="validate FILE; exit 2 naming every bad key")
        check.add_argument("file", metavar="FILE")

    def run(self, args: argparse.Namespace) -> int:
        if args.action == "show":
            setup = _load(args.config)
            header = f"# placebot: the effective configuration ({setup.daemon.source}), every key at its value\n"
            sys.stdout.write(header + dumps_toml(setup.effective()))
            return 0
        _load(args.file)  # raises (exit 2) naming the bad keys and what they accept
        print(f"{args.file}: valid")
        return 0
