"""``placebot serve``: the place-request daemon (see docs/protocol.md and systemd/placebot.service)."""

from __future__ import annotations

import argparse
import logging

from placebot.cli.base import Command
from placebot.service.config import check_endpoint, load_config


class ServeCommand(Command):
    name = "serve"
    help = "run the place-request daemon: a Zenoh node serving <prefix>/place"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument(
            "--config",
            default=None,
            help="TOML configuration file (default: built-in defaults, as in config/placebot.toml)",
        )
        parser.add_argument(
            "--listen",
            action="append",
            default=None,
            metavar="ENDPOINT",
            help="listen here instead of zenoh.listen (repeatable), e.g. tcp/127.0.0.1:7447",
        )
        parser.add_argument(
            "--connect",
            action="append",
            default=None,
            metavar="ENDPOINT",
            help="connect here instead of zenoh.connect (repeatable)",
        )

    def run(self, args: argparse.Namespace) -> int:
        from placebot.service.daemon import Daemon

        config = load_config(args.config)
        z = config.zenoh
        if args.listen is not None:
            z = z.replace(listen=tuple(check_endpoint(e, "--listen") for e in args.listen))
        if args.connect is not None:
            z = z.replace(connect=tuple(check_endpoint(e, "--connect") for e in args.connect))
        config = config.replace(zenoh=z)
        if not logging.getLogger().isEnabledFor(logging.INFO):
            logging.getLogger("placebot").setLevel(logging.INFO)
        daemon = Daemon(config)
        try:
            daemon.start()
        except BaseException:
            daemon.close()
            raise
        return daemon.run()
