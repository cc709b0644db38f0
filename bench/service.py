"""Place-request latency per stage, against a running daemon (issue 6's goal: median under
300 ms from a request to the first trajectory sent).

    .venv/bin/python bench/service.py [--repeats 50] [--connect tcp/127.0.0.1:7447 --prefix placebot]

Without ``--connect`` it starts ``placebot serve`` itself on a free loopback port with
``verify.cache = false`` (nothing preloaded, so the first request of each pair is measured
cold, then ``--repeats`` warm ones with the pair's scored candidates cached, each simulating
its top_k again: the cost of verification itself). Requests are ``execute: false``,
``verify: true``, ``top_k`` 5; ``to_planning_s`` is the arrival to the start of planning.

Then (unless ``--execute-repeats 0``) the end-to-end goal itself: a daemon with the Zenoh arm
and the Viper s850 planner, and the simulated cell at realtime_factor 0, both as processes on
loopback Zenoh (``placebot.system``); ``--execute-repeats`` execute requests per
pair and per top_k (5, the daemon's default, and 10), each in a fresh cell (the scene reset,
the arm at the ready pose), the pairs preloaded; twice: with the verification cache off (every
request simulates its candidates: what a pair's first request costs) and on (the daemon's
default: the preloaded pairs' best 10 verified at start-up, later requests reuse them).
``to_first_trajectory_s`` (arrival to the arm's acceptance of the first trajectory) is
reported as median and p99, with the rank, verify and plan medians. Prints Markdown tables
and saves bench/results/service.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import zenoh

from placebot.io.atomic import write_json_atomic
from placebot.io.json_payload import dumps, loads

PAIRS = (("martini", "stemware-holder"), ("plate", "rack-1"), ("spoon", "pen-holder"), ("mug", "flat"))
STAGES = ("queue_s", "rank_s", "verify_s", "to_planning_s", "total_s", "round_trip_s")
OUT = Path(__file__).resolve().parent / "results" / "service.json"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _session(endpoint: str):
    cfg = zenoh.Config()
    cfg.insert_json5("mode", '"peer"')
    cfg.insert_json5("listen/endpoints", "[]")
    cfg.insert_json5("connect/endpoints", json.dumps([endpoint]))
    cfg.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(cfg)


def _ask(sess, prefix: str, req: dict) -> tuple[dict, float]:
    t0 = time.perf_counter()
    replies = list(sess.get(f"{prefix}/place", payload=dumps(req), timeout=120))
    dt = time.perf_counter() - t0
    reply = loads(replies[0].ok.payload.to_bytes())
    if "error" in reply:
        raise SystemExit(f"request failed: {reply['error']}")
    return reply, dt


def _start_daemon(port: int, prefix: str, tmp: Path) -> subprocess.Popen:
    cfg = tmp / "bench.toml"
    cfg.write_text(
        f'[zenoh]\nlisten = ["tcp/127.0.0.1:{port}"]\nprefix = "{prefix}"\n[service]\nqueue_size = 1\n'
        "[verify]\ncache = false\n"
    )
    proc = subprocess.Popen(
        [sys.executable, "-m", "placebot.cli.main", "serve", "--config", str(cfg)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    sess = _session(f"tcp/127.0.0.1:{port}")
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if list(sess.liveliness().get(f"{prefix}/daemon/alive", timeout=1)):
            sess.close()
            return proc
        time.sleep(0.1)
    proc.kill()
    raise SystemExit("the daemon did not come up within 60 s")


EXEC_PAIRS = (("plate", "rack-1"), ("martini", "stemware-holder"))
EXEC_TOP_K = (5, 10)


def _execute_bench(repeats: int, tmp: Path, cache: bool) -> dict:
    """to_first_trajectory_s and per-stage times of execute requests against daemon + cell,
    with the verification cache on or off."""
    from placebot.service.config import ZenohSettings
    from placebot.service.zenoh_session import open_session
    from placebot.system.cell_client import ask_place
    from placebot.system.process import PlacebotProcess, wait_token
    from placebot.system.process import free_port as fp

    port, cport, prefix = fp(), fp(), f"bench-exec-{os.getpid()}"
    preload = json.dumps([f"{o}:{a}" for o, a in EXEC_PAIRS])
    cfg = tmp / "exec.toml"
    cfg.write_text(
        f'[zenoh]\nlisten = ["tcp/127.0.0.1:{port}"]\nprefix = "{prefix}"\n[arm]\ndriver = "zenoh"\n'
        f"[ranking]\npreload = {preload}\n[planning]\nmax_attempts = 10\n"
        f"[verify]\ncache = {'true' if cache else 'false'}\n[sim]\nrealtime_factor = 0\n"
    )
    daemon = PlacebotProcess("the daemon", ["serve", "--config", str(cfg)], tmp / "daemon.log")
    sess = open_session(
        ZenohSettings(listen=(f"tcp/127.0.0.1:{cport}",), connect=(f"tcp/127.0.0.1:{port}",), prefix=prefix)
    )
    out: dict = {}
    try:
        wait_token(sess, f"{prefix}/daemon/alive", daemon, 120.0)
        for top_k in EXEC_TOP_K:
            for obj, area in EXEC_PAIRS:
                samples: dict[str, list[float]] = {
                    k: [] for k in ("to_first_trajectory_s", "rank_s", "verify_s", "plan_s", "to_planning_s")
                }
                ranks: list[int] = []
                from_cache: list[int] = []
                for _ in range(repeats):
                    sim = PlacebotProcess(
                        "the cell",
                        [
                            "sim",
                            "--config",
                            str(cfg),
                            "--object",
                            obj,
                            "--area",
                            area,
                            "--connect",
                            f"tcp/127.0.0.1:{port}",
                            "--connect",
                            f"tcp/127.0.0.1:{cport}",
                        ],
                        tmp / "sim.log",
                    )
                    try:
                        wait_token(sess, f"{prefix}/arm/alive", sim, 60.0)
                        time.sleep(0.5)
                        r = ask_place(
                            sess, prefix, {"object": obj, "area": area, "top_k": top_k, "execute": True}, 120.0, daemon
                        )
                    finally:
                        sim.stop()
                    if "error" in r:
                        raise SystemExit(f"execute request failed: {r['error']}")
                    for k in samples:
                        samples[k].append(r["timings_s"][k])
                    ranks.append(r["chosen"]["rank"])
                    from_cache.append(r["ranking"]["verified_from_cache"])
                out[f"{obj}:{area}@top_k={top_k}"] = {
                    "top_k": top_k,
                    "pair": f"{obj}:{area}",
                    "samples_s": samples,
                    "ranks_placed": ranks,
                    "verified_from_cache": from_cache,
                    "median_s": {k: float(np.median(v)) for k, v in samples.items()},
                    "p99_s": {k: float(np.percentile(v, 99)) for k, v in samples.items()},
                }
        for top_k in EXEC_TOP_K:
            v = np.concatenate(
                [out[f"{o}:{a}@top_k={top_k}"]["samples_s"]["to_first_trajectory_s"] for o, a in EXEC_PAIRS]
            )
            out[f"all@top_k={top_k}"] = {
                "to_first_trajectory_s": {
                    "median": float(np.median(v)),
                    "p99": float(np.percentile(v, 99)),
                    "n": len(v),
                }
            }
    finally:
        sess.close()
        daemon.stop()
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=50, help="warm requests per pair")
    ap.add_argument("--connect", default=None, help="a running daemon's endpoint (default: start one)")
    ap.add_argument("--prefix", default="placebot", help="its key prefix (with --connect)")
    ap.add_argument(
        "--execute-repeats",
        type=int,
        default=10,
        help="execute requests per pair and top_k against daemon + cell (0: skip)",
    )
    args = ap.parse_args()
    proc = None
    with tempfile.TemporaryDirectory() as tmp:
        if args.connect is None:
            port, prefix = _free_port(), f"bench-{os.getpid()}"
            proc = _start_daemon(port, prefix, Path(tmp))
            endpoint = f"tcp/127.0.0.1:{port}"
        else:
            endpoint, prefix = args.connect, args.prefix
        sess = _session(endpoint)
        rows, raw = [], {}
        try:
            for obj, area in PAIRS:
                req = {"object": obj, "area": area, "top_k": 5, "verify": True, "execute": False}
                cold, cold_rt = _ask(sess, prefix, req)
                samples = {k: [] for k in STAGES}
                for _ in range(args.repeats):
                    r, rt = _ask(sess, prefix, req)
                    assert r["ranking"]["cached"]
                    for k in STAGES[:-1]:
                        samples[k].append(r["timings_s"][k])
                    samples["round_trip_s"].append(rt)
                stats = {
                    k: {"median": float(np.median(v)), "p99": float(np.percentile(v, 99))} for k, v in samples.items()
                }
                rows.append(
                    {
                        "pair": f"{obj}:{area}",
                        "num_candidates": cold["ranking"]["num_candidates"],
                        "cold_rank_s": cold["timings_s"]["rank_s"],
                        "cold_round_trip_s": cold_rt,
                        "warm": stats,
                    }
                )
                raw[f"{obj}:{area}"] = samples
        finally:
            sess.close()
            if proc is not None:
                proc.terminate()
                proc.wait(timeout=30)
        execute = None
        if args.execute_repeats > 0:
            execute = {
                "cache_off": _execute_bench(args.execute_repeats, Path(tmp), cache=False),
                "cache_on": _execute_bench(args.execute_repeats, Path(tmp), cache=True),
            }
    all_tp = np.concatenate([raw[p]["to_planning_s"] for p in raw])
    result = {
        "machine": {
            "platform": platform.platform(),
            "processor": platform.processor() or platform.machine(),
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
        },
        "date": time.strftime("%Y-%m-%d"),
        "repeats": args.repeats,
        "top_k": 5,
        "pairs": rows,
        "to_planning_all_pairs_s": {"median": float(np.median(all_tp)), "p99": float(np.percentile(all_tp, 99))},
        "exit_code": None if proc is None else proc.returncode,
        "execute": execute,
        "execute_repeats": args.execute_repeats,
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    write_json_atomic(OUT, result)

    def ms(v: float) -> str:
        return f"{1000 * v:.1f}"

    print("| pair | candidates | cold rank ms | rank ms (median / p99) | verify ms | to planning ms | round trip ms |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        w = r["warm"]
        print(
            f"| {r['pair']} | {r['num_candidates']} | {ms(r['cold_rank_s'])} | {ms(w['rank_s']['median'])} / "
            f"{ms(w['rank_s']['p99'])} | {ms(w['verify_s']['median'])} / {ms(w['verify_s']['p99'])} | "
            f"{ms(w['to_planning_s']['median'])} / {ms(w['to_planning_s']['p99'])} | "
            f"{ms(w['round_trip_s']['median'])} / {ms(w['round_trip_s']['p99'])} |"
        )
    tp = result["to_planning_all_pairs_s"]
    print(
        f"\nall pairs, arrival to planning: median {ms(tp['median'])} ms, p99 {ms(tp['p99'])} ms "
        f"({len(all_tp)} requests); saved {OUT}"
    )
    for mode, ex in (execute or {}).items():
        print(
            f"\n| execute requests, verification cache {mode[6:]} | n | rank placed | to first trajectory ms "
            "(median / p99) | rank ms | verify ms | plan ms |"
        )
        print("|---|---:|---:|---:|---:|---:|---:|")
        for key, r in ex.items():
            if key.startswith("all@"):
                continue
            m, p = r["median_s"], r["p99_s"]
            print(
                f"| {key} | {len(r['samples_s']['rank_s'])} | {sorted(set(r['ranks_placed']))} | "
                f"{ms(m['to_first_trajectory_s'])} / {ms(p['to_first_trajectory_s'])} | {ms(m['rank_s'])} | "
                f"{ms(m['verify_s'])} | {ms(m['plan_s'])} |"
            )
        for top_k in EXEC_TOP_K:
            a = ex[f"all@top_k={top_k}"]["to_first_trajectory_s"]
            print(
                f"all pairs, top_k {top_k}, cache {mode[6:]}: to first trajectory median {ms(a['median'])} ms, "
                f"p99 {ms(a['p99'])} ms ({a['n']} requests)"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
