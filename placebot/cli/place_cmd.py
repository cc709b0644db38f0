"""``placebot place``: send one place request to the daemon and print its reply."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from placebot.cli.base import Command
from placebot.service.client import send_place_request
from placebot.service.config import load_config
from placebot.service.keys import ServiceKeys
from placebot.service.zenoh_session import client_settings, open_session


class PlaceCommand(Command):
    name = "place"
    help = "ask the daemon to place an object in an area and print the reply"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--object", required=True, help="object name, e.g. martini")
        parser.add_argument("--area", required=True, help="configured area name, e.g. stemware-holder")
        parser.add_argument("--top-k", type=int, default=None, help="how many to rank and verify (daemon default)")
        parser.add_argument(
            "--verify",
            dest="verify",
            action="store_true",
            default=None,
            help="verify in simulation (the daemon's default)",
        )
        parser.add_argument("--no-verify", dest="verify", action="store_false", help="rank only")
        parser.add_argument("--execute", action="store_true", help="plan and carry out the placement on the arm")
        parser.add_argument(
            "--plan", action="store_true", help="plan the place motion without executing it (the reply has the plan)"
        )
        parser.add_argument(
            "--grasp",
            default=None,
            metavar="NAME|any",
            help="the grasp the object is held in (default: its own; 'placebot shapes grasps OBJECT' "
            "lists them); 'any' with --plan: the planner chooses, and says which",
        )
        parser.add_argument("--request-id", default=None, help="request id (default: the daemon makes one)")
        parser.add_argument(
            "--connect",
            action="append",
            default=None,
            metavar="ENDPOINT",
            help="the daemon's endpoint (default: from --config, else tcp/127.0.0.1:7447)",
        )
        parser.add_argument("--config", default=None, help="TOML configuration (for the endpoint and the key prefix)")
        parser.add_argument(
            "--timeout", type=float, default=None, help="seconds to wait for the reply (client.timeout_s)"
        )
        parser.add_argument("--json", action="store_true", help="print the reply as JSON")

    def run(self, args: argparse.Namespace) -> int:
        config = load_config(args.config)
        request: dict = {"object": args.object, "area": args.area, "execute": bool(args.execute)}
        if args.request_id is not None:
            request["request_id"] = args.request_id
        if args.top_k is not None:
            request["top_k"] = args.top_k
        if args.verify is not None:
            request["verify"] = args.verify
        if args.plan:
            request["plan"] = True
        if args.grasp is not None:
            request["grasp"] = args.grasp
        timeout = args.timeout if args.timeout is not None else config.client.timeout_s
        sec = config.security
        session = open_session(client_settings(config, args.connect), sec, sec.client_identity, config.arm.node)
        try:
            who = sec.client_identity if sec.enforced else None
            reply = send_place_request(session, ServiceKeys(config.zenoh.prefix), request, timeout, who)
        finally:
            session.close()
        if args.json:
            print(json.dumps(reply, indent=2))
        else:
            _print_reply(reply)
        return 1 if "error" in reply else 0


def _print_reply(reply: dict) -> None:
    if "error" in reply:
        e = reply["error"]
        print(f"placebot: request {reply.get('request_id')} failed: {e['code']}: {e['message']}", file=sys.stderr)
        return
    rk = reply["ranking"]
    print(
        f"{reply['object']}:{reply['area']} (request {reply['request_id']}): {rk['num_candidates']} candidates, "
        f"scored by {rk['scored_by']} ({rk['method']} model){', cached' if rk['cached'] else ''}"
    )
    for c in reply["candidates"]:
        t = np.round(np.asarray(c["T_area_object"])[:3, 3], 3).tolist()
        line = f"#{c['rank']} score {c['score']:+.3f} candidate {c['candidate']} at {t}"
        v = c["verify"]
        if v is not None:
            line += (
                f"  {'stable' if v['stable'] else 'UNSTABLE'}{', preferred' if v['preferred'] else ''}"
                f" (moved {100 * v['moved_m']:.1f} cm, {v['turned_deg']:.0f} deg)"
            )
        print(line)
    ch = reply["chosen"]
    if ch is None:
        print(f"outcome: {reply['outcome']} (no candidate passed verification)")
    else:
        p = np.round(np.asarray(ch["T_base_object"])[:3, 3], 3).tolist()
        print(
            f"outcome: {reply['outcome']}: rank {ch['rank']} (score {ch['score']:+.3f}), object at {p} m in the base frame"
        )
    plan = reply.get("plan")
    if plan is not None:
        sm = plan["summary"]
        extra = f", {sm['duration_s']:.2f} s of motion" if "duration_s" in sm else ""
        print(
            f"plan: holding the object in grasp {plan['grasp']}{extra}, from the joints of "
            f"{'the arm' if plan['q_start_from'] == 'arm' else 'planning.start_joints_deg'}"
        )
    tm = {k: v for k, v in reply["timings_s"].items() if v is not None}
    print("timings: " + ", ".join(f"{k[:-2]} {1000 * v:.1f} ms" for k, v in tm.items()))
