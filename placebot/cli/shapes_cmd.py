"""``placebot shapes list|grasps|export``."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from placebot.cli.base import Command
from placebot.io.atomic import write_json_atomic
from placebot.physics.config import StabilityConfig
from placebot.shapes.export import export_shape
from placebot.shapes.registry import families, get_shape


class ShapesCommand(Command):
    name = "shapes"
    help = "list the shape database, an object's grasps, or export shapes"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        sub = parser.add_subparsers(dest="shapes_cmd", required=True, metavar="{list,grasps,export}")
        ls = sub.add_parser("list", help="the objects and placing areas with their parameters")
        ls.add_argument("--json", action="store_true", help="print JSON")
        gr = sub.add_parser("grasps", help="an object's grasps: name, opening, approach and closing directions")
        gr.add_argument("name", help="an object name (see 'placebot shapes list')")
        gr.add_argument("--json", action="store_true", help="print JSON (with every T_object_tcp)")
        ex = sub.add_parser("export", help="write NAME.obj, NAME_part_KK.obj and NAME.json")
        ex.add_argument("name", help="a shape name (see 'placebot shapes list'), 'all', or a mesh file")
        ex.add_argument("--out", required=True, help="output folder")
        ex.add_argument("--kind", choices=("object", "area"), default=None, help="kind, for a mesh file")

    def run(self, args: argparse.Namespace) -> int:
        if args.shapes_cmd == "list":
            rows: list[dict[str, Any]] = [
                {"name": n, "kind": f.kind, "description": f.description, "params": f.params_json()}
                for n, f in families().items()
            ]
            if args.json:
                print(json.dumps(rows, indent=2))
            else:
                for r in rows:
                    params = ", ".join(f"{k}={v}" for k, v in r["params"].items())
                    print(f"{r['name']:<16} {r['kind']:<7} {r['description']}\n{'':<25}{params}")
            return 0
        if args.shapes_cmd == "grasps":
            obj = get_shape(args.name, "object")
            if args.json:
                print(json.dumps([g.to_json() for g in obj.grasps], indent=2))
                return 0
            print(
                f"{len(obj.grasps)} grasps of {obj.name} (the first is its own; the tool's approach and closing "
                "directions in the object's frame):"
            )
            for g in obj.grasps:
                T = g.T_object_tcp
                print(
                    f"  {g.name:<18} opening {g.width_m * 1e3:5.1f} mm  at {(T[:3, 3].round(4) + 0.0).tolist()}  approach "
                    f"{(T[:3, 2].round(3) + 0.0).tolist()}  closing {(T[:3, 1].round(3) + 0.0).tolist()}"
                )
            return 0
        shapes = [get_shape(n) for n in families()] if args.name == "all" else [get_shape(args.name, args.kind)]
        for shape in shapes:
            paths = export_shape(shape, args.out)
            # the simulation settings the labels use, beside the geometry, for other simulators
            meta = json.loads(paths[-1].read_text())
            meta["simulation"] = StabilityConfig().to_json()
            write_json_atomic(paths[-1], meta)
            for p in paths:
                print(p)
            print(f"exported {shape.name}: {len(shape.parts)} convex parts", file=sys.stderr)
        return 0
