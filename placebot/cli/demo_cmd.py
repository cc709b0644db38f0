"""``placebot demo``: the main job on the simulated cell, end to end.

It starts the daemon (``placebot serve``) and, for each placement, the simulated cell
(``placebot sim``) as separate processes on loopback Zenoh; asks the daemon how it would place
the object and in which grasp (a plan-only request, ``"grasp": "any"``), hands the object over
into the cell's gripper in that grasp (``{prefix}/sim/hold``, as an operator would), asks the
daemon to place it (rank, verify, plan, execute); reads the cell's ground truth to judge the outcome;
saves a picture of the final scene; shuts everything down with SIGTERM and checks that each
process exits 0. Exit code 0 when every placement was carried out and judged stable and
preferred, 1 when one was not, 2 on a setup error.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from placebot.cli.base import Command
from placebot.io.atomic import check_writable_dir, write_json_atomic, write_text_atomic
from placebot.system.cell_client import ask_place, ground_truth, place_handing_over
from placebot.system.errors import CellProcessError
from placebot.system.process import PlacebotProcess, free_port, wait_token

DEFAULT_PLACEMENTS = ("martini:stemware-holder", "plate:rack-1", "plate:flat", "spoon:pen-holder")


def _config_text(port: int, prefix: str, realtime_factor: float, obj: str, area: str, preload: list[str]) -> str:
    return (
        f'[zenoh]\nlisten = ["tcp/127.0.0.1:{port}"]\nprefix = "{prefix}"\n'
        f'[arm]\ndriver = "zenoh"\n'
        f"[ranking]\npreload = {json.dumps(preload)}\ndefault_top_k = 10\n"
        f"[planning]\nmax_attempts = 10\n"
        f'[sim]\nrealtime_factor = {realtime_factor}\nobject = "{obj}"\narea = "{area}"\n'
    )


class DemoCommand(Command):
    name = "demo"
    help = "the main job on the simulated cell: daemon + cell on loopback, a few placements, pictures"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--out", default="demo_out", help="output folder (default demo_out)")
        parser.add_argument(
            "--place",
            action="append",
            default=None,
            metavar="OBJECT:AREA",
            help=f"a placement to make (repeatable; default: {', '.join(DEFAULT_PLACEMENTS)})",
        )
        parser.add_argument(
            "--realtime-factor",
            type=float,
            default=0.0,
            help="the cell's sim seconds per wall second (default 0: as fast as possible)",
        )
        parser.add_argument("--timeout", type=float, default=120.0, help="seconds per placement (default 120)")
        parser.add_argument(
            "--grasps",
            choices=("choose", "own"),
            default="choose",
            help="choose: the daemon picks the grasp and the object is handed over in it (default); "
            "own: the object stays in its own grasp",
        )

    def run(self, args: argparse.Namespace) -> int:
        from placebot.dataset.pairs import parse_pairs
        from placebot.service.config import ZenohSettings
        from placebot.service.zenoh_session import open_session

        out = check_writable_dir(args.out)
        places = tuple(args.place or DEFAULT_PLACEMENTS)
        pairs = [parse_pairs(p)[0] for p in places]  # validates the names
        port, prefix = free_port(), f"placebot-demo-{os.getpid()}"
        cfg_path = out / "cell.toml"
        write_text_atomic(
            cfg_path,
            _config_text(port, prefix, args.realtime_factor, pairs[0].object, pairs[0].area, [p.key for p in pairs]),
        )
        print(f"placebot demo: daemon and simulated cell on tcp/127.0.0.1:{port} (config {cfg_path})", flush=True)
        daemon = PlacebotProcess("the daemon", ["serve", "--config", str(cfg_path)], out / "daemon.log")
        session = None
        results, ok_all = [], True
        try:
            # Zenoh peers do not route for each other: the cell connects to the daemon and to us
            demo_port = free_port()
            session = open_session(
                ZenohSettings(listen=(f"tcp/127.0.0.1:{demo_port}",), connect=(f"tcp/127.0.0.1:{port}",), prefix=prefix)
            )
            wait_token(session, f"{prefix}/daemon/alive", daemon, 120.0)
            for pair in pairs:
                stem = pair.stem
                sim = PlacebotProcess(
                    f"the simulated cell ({pair.key})",
                    [
                        "sim",
                        "--config",
                        str(cfg_path),
                        "--object",
                        pair.object,
                        "--area",
                        pair.area,
                        "--connect",
                        f"tcp/127.0.0.1:{port}",
                        "--connect",
                        f"tcp/127.0.0.1:{demo_port}",
                        "--final-picture",
                        str(out / f"{stem}.png"),
                    ],
                    out / f"sim_{stem}.log",
                )
                try:
                    wait_token(session, f"{prefix}/arm/alive", sim, 60.0)
                    time.sleep(0.5)  # the daemon sees the node's token and first joint states
                    t0 = time.perf_counter()
                    req = {"request_id": f"demo-{stem}", "object": pair.object, "area": pair.area, "execute": True}
                    if args.grasps == "choose":
                        _, reply = place_handing_over(session, prefix, req, args.timeout, daemon)
                    else:
                        reply = ask_place(session, prefix, req, args.timeout, daemon)
                    wall = time.perf_counter() - t0
                    truth = ground_truth(session, prefix, 30.0) if "error" not in reply else {}
                finally:
                    code = sim.stop()
                if code != 0:
                    raise CellProcessError(f"{sim.name} exited with code {code}:\n{sim.tail()}")
                row = self._report(pair.key, reply, truth, wall, out / f"{stem}.png")
                ok_all &= row["ok"]
                results.append(row)
                write_json_atomic(out / f"{stem}_reply.json", {"reply": reply, "ground_truth": truth})
        finally:
            if session is not None:
                session.close()
            code = daemon.stop()
        if code != 0:
            raise CellProcessError(f"the daemon exited with code {code}:\n{daemon.tail()}")
        write_json_atomic(out / "demo.json", results)
        print(f"all processes stopped cleanly; replies, ground truth and pictures in {out}/")
        return 0 if ok_all else 1

    @staticmethod
    def _report(pair: str, reply: dict, truth: dict, wall_s: float, png: Path) -> dict:
        if "error" in reply:
            e = reply["error"]
            print(f"{pair}: FAILED {e['code']}: {e['message']}")
            return {"pair": pair, "ok": False, "error": e}
        ch, t = reply["chosen"], reply["timings_s"]
        o = truth.get("outcome", {})
        stable, preferred = bool(o.get("stable")), bool(o.get("preferred"))
        pos = np.round(np.asarray(ch["T_base_object"])[:3, 3], 3).tolist()
        grasp = (reply.get("execution") or {}).get("grasp")
        print(
            f"{pair}: {reply['outcome']} rank {ch['rank']} of {len(reply['candidates'])} (score {ch['score']:+.3f}) "
            f"at {pos} m, held in grasp {grasp}; in the cell it came to rest {'stable' if stable else 'NOT stable'}"
            f"{' and preferred' if preferred else ', not preferred'} (moved {100 * o.get('moved_m', float('nan')):.1f} cm, "
            f"turned {o.get('turned_deg', float('nan')):.0f} deg)"
        )
        print(
            f"  timings: rank {1e3 * (t['rank_s'] or 0):.0f} ms, verify {1e3 * (t['verify_s'] or 0):.0f} ms, "
            f"plan {1e3 * (t['plan_s'] or 0):.0f} ms, to first trajectory {1e3 * (t['to_first_trajectory_s'] or 0):.0f} ms, "
            f"execution {t['execute_s'] or 0:.1f} s; asking, handing over and placing took {wall_s:.1f} s; "
            f"picture {png}"
        )
        return {
            "pair": pair,
            "ok": stable and preferred and reply["outcome"] == "placed",
            "rank": ch["rank"],
            "grasp": grasp,
            "stable": stable,
            "preferred": preferred,
            "timings_s": t,
            "picture": str(png),
        }
