"""``placebot library add|list|show|remove``: the object and area library."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from placebot.cli.base import Command
from placebot.library.config import LibraryConfig
from placebot.library.entry import AddRequest
from placebot.library.mesh_check import UP_AXES
from placebot.library.store import Library
from placebot.shapes.library_shape import PREVIEW, set_library_dir


def library_config(args: argparse.Namespace) -> LibraryConfig:
    """The library's settings: ``--library-dir`` over the defaults (exported to child processes)."""
    cfg = LibraryConfig(dir=Path(args.library_dir) if getattr(args, "library_dir", None) else None)
    set_library_dir(cfg.dir)
    return cfg


def add_library_dir_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--library-dir",
        default=None,
        help="the library folder (default: $PLACEBOT_LIBRARY_DIR, else $XDG_DATA_HOME/placebot/library)",
    )


def _line(m: dict) -> str:
    extra = f"{m['mass']['mass_kg']:.3f} kg, {m['grasps']['count']} grasps, " if m["kind"] == "object" else ""
    size = [round(hi - lo, 3) for lo, hi in zip(*m["bounds_m"])]
    return f"{m['name']:<20} {m['kind']:<7} {extra}{m['decomposition'].get('parts', 1)} parts, {size} m, from {m['source']['file']}"


class LibraryCommand(Command):
    name = "library"
    help = "the object and area library: add a mesh once, then use its name anywhere"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        add_library_dir_argument(parser)
        sub = parser.add_subparsers(dest="library_cmd", required=True, metavar="{add,list,show,remove}")
        add = sub.add_parser("add", help="check a mesh, decompose it, give it grasps and store it as NAME")
        add.add_argument("name", help="the entry's name (lower-case letters, digits, '-', '_')")
        add.add_argument("--mesh", required=True, help="an OBJ, STL or PLY file")
        add.add_argument("--kind", choices=("object", "area"), default="object", help="object (default) or area")
        add.add_argument("--scale", type=float, default=1.0, help="file units to metres (0.001 for millimetres)")
        mass = add.add_mutually_exclusive_group()
        mass.add_argument("--mass", type=float, default=None, help="the object's mass [kg]")
        mass.add_argument("--density", type=float, default=None, help="the object's density [kg/m^3] (default 1000)")
        add.add_argument("--up-axis", choices=UP_AXES, default="z", help="the file's axis that points up (default z)")
        add.add_argument("--replace", action="store_true", help="replace an entry of that name")
        add.add_argument("--json", action="store_true", help="print the manifest as JSON")
        ls = sub.add_parser("list", help="the library's entries")
        ls.add_argument("--kind", choices=("object", "area"), default=None)
        ls.add_argument("--json", action="store_true", help="print JSON")
        show = sub.add_parser("show", help="one entry's manifest")
        show.add_argument("name")
        show.add_argument("--json", action="store_true", help="print JSON")
        rm = sub.add_parser("remove", help="remove an entry")
        rm.add_argument("name")

    def run(self, args: argparse.Namespace) -> int:
        lib = Library(library_config(args))
        if args.library_cmd == "add":
            req = AddRequest(
                name=args.name,
                mesh=Path(args.mesh),
                kind=args.kind,
                scale=args.scale,
                mass_kg=args.mass,
                density_kg_m3=args.density,
                up_axis=args.up_axis,
            )
            m = lib.add(req, replace=args.replace)
            if args.json:
                print(json.dumps(m, indent=2))
            else:
                print(f"added {_line(m)}")
                print(f"  in {lib.root / m['name']} ({sum(m['timings_s'].values()):.1f} s); preview: {PREVIEW}")
            return 0
        if args.library_cmd == "list":
            rows = lib.entries(args.kind)
            if args.json:
                print(json.dumps(rows, indent=2))
            elif not rows:
                print(f"the library in {lib.root} is empty ('placebot library add NAME --mesh FILE')")
            else:
                for m in rows:
                    print(_line(m))
            return 0
        if args.library_cmd == "show":
            m = lib.manifest(args.name)
            if args.json:
                print(json.dumps(m, indent=2))
            else:
                print(_line(m))
                print(f"  folder {lib.root / m['name']}, digest {m['digest']}")
                print(
                    f"  source {m['source']['file']} ({m['source']['triangles']} triangles, scale "
                    f"{m['source']['scale']:g}, up {m['source']['up_axis']}); repairs: {', '.join(m['source']['repairs']) or 'none'}"
                )
                print(f"  decomposition: {json.dumps(m['decomposition'])}")
                if m["kind"] == "object":
                    ms = m["mass"]
                    print(
                        f"  mass {ms['mass_kg']:.4f} kg ({ms['how']}), density {ms['density_kg_m3']:.1f} kg/m^3, "
                        f"centre of mass {[round(c, 4) for c in ms['com_m']]} m"
                    )
                print(f"  points: {m['points']['count']} ({m['points']['per_cm2']:.2f} per cm^2)")
            return 0
        path = lib.remove(args.name)
        print(f"removed {args.name} ({path})")
        return 0
