"""``placebot sim``: the simulated cell as a Zenoh arm node (sim_backend/README.md)."""

from __future__ import annotations

import argparse
import logging

from placebot.cli.base import Command
from placebot.errors import PlacebotError
from placebot.service.config import check_endpoint


class SimCommand(Command):
    name = "sim"
    help = "run the simulated cell (PyBullet) as the arm node <prefix>/<node>, with ground truth"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument(
            "--config",
            default=None,
            help="the daemon's TOML file; the cell reads its [sim] table, [zenoh], [arm] node and "
            "[areas] (default: built-in defaults)",
        )
        parser.add_argument(
            "--connect",
            action="append",
            default=None,
            metavar="ENDPOINT",
            help="connect here (repeatable; default: the daemon's zenoh.listen, unless --listen is given)",
        )
        parser.add_argument(
            "--listen",
            action="append",
            default=None,
            metavar="ENDPOINT",
            help="listen here (repeatable), e.g. tcp/127.0.0.1:7448 (default: no listening)",
        )
        parser.add_argument("--object", default=None, help="the held object (sim.object), e.g. martini")
        parser.add_argument("--area", default=None, help="the configured placing area in the cell (sim.area)")
        parser.add_argument(
            "--grasp",
            default=None,
            help="the grasp the object is held in at start (sim.grasp; default its own; "
            "'placebot shapes grasps OBJECT' lists them)",
        )
        parser.add_argument(
            "--realtime-factor",
            type=float,
            default=None,
            help="sim seconds per wall second (sim.realtime_factor; 0: as fast as possible)",
        )
        parser.add_argument(
            "--picture",
            default=None,
            metavar="PNG",
            help="write a picture of the scene to this PNG file and exit (no Zenoh)",
        )
        parser.add_argument(
            "--final-picture",
            default=None,
            metavar="PNG",
            help="serve, and write a picture of the scene to this PNG file when shutting down",
        )

    def run(self, args: argparse.Namespace) -> int:
        try:
            from sim_backend.config import load_sim_setup
            from sim_backend.node import SimNode, build_cell
            from sim_backend.render import save_picture
        except ModuleNotFoundError as exc:
            if exc.name != "sim_backend":
                raise
            raise PlacebotError(
                "the simulated cell (the sim_backend package next to placebot/) is not importable: run "
                "placebot from the repository, or install it with `pip install -e .`"
            ) from exc

        setup = load_sim_setup(args.config)
        changes = {
            k: v
            for k, v in (
                ("object", args.object),
                ("area", args.area),
                ("grasp", args.grasp),
                ("realtime_factor", args.realtime_factor),
            )
            if v is not None
        }
        if args.object is not None and args.grasp is None and setup.sim.object != args.object:
            changes["grasp"] = ""  # a grasp of the file's object is not one of this object's
        if changes:
            setup = setup.with_changes(**changes)
        if args.picture is not None:
            cell = build_cell(setup)
            try:
                print(save_picture(cell, args.picture))
            finally:
                cell.close()
            return 0
        listen = tuple(check_endpoint(e, "--listen") for e in args.listen or ())
        if args.connect is not None:
            connect = tuple(check_endpoint(e, "--connect") for e in args.connect)
        elif listen:
            connect = ()
        else:  # the daemon's endpoints, a wildcard host read as loopback
            connect = tuple(
                e.replace("/0.0.0.0:", "/127.0.0.1:").replace("/[::]:", "/[::1]:") for e in setup.daemon.zenoh.listen
            )
        zenoh = setup.daemon.zenoh.replace(mode="peer", listen=listen, connect=connect)
        if not logging.getLogger().isEnabledFor(logging.INFO):
            logging.getLogger("placebot").setLevel(logging.INFO)
            logging.getLogger("sim_backend").setLevel(logging.INFO)
        node = SimNode(setup, zenoh)
        node.final_picture = args.final_picture
        try:
            node.start()
        except BaseException:
            node.close()
            raise
        return node.run()
