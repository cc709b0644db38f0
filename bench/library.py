"""Benchmarks of the object library and the Ray executor (issue 17's goals).

    nice -n 10 .venv/bin/python bench/library.py [--parts add,rank,daemon,ray] [--repeats 5]

- ``add``: ``placebot library add`` of a 50k-triangle mesh (a mug-like cup with a ring handle,
  subdivided), wall and CPU seconds (goal: <= 60 s).
- ``rank``: ``placebot rank --object LIB --area flat`` end to end as a new process (goal
  <= 2 s), beside the same for the database's ``mug``.
- ``daemon``: the daemon and the simulated cell as processes; per repeat a fresh cell, a plan-only
  request with ``"grasp": "any"``, the hand-over, then the executed request; the median
  ``to_first_trajectory_s`` of the executed requests for the library object and for the
  database's ``plate`` on ``flat``, both preloaded (goal: the same).
- ``ray``: a ``--pairs``-pair dataset build with one process, then with Ray on 2 CPUs, the
  files compared byte for byte; throughput = pair files per wall second (goal: Ray >= 1.8x),
  and the 10-machine projection with its arithmetic.

Every part prints its numbers and all go to bench/results/library.json with the machine and date.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

from placebot.io.atomic import write_json_atomic

ROOT = Path(__file__).resolve().parents[1]
PLACEBOT = [sys.executable, "-m", "placebot.cli.main"]


def cup_50k(path: Path) -> int:
    outer = trimesh.creation.cylinder(radius=0.035, height=0.09, sections=96)
    inner = trimesh.creation.cylinder(radius=0.03, height=0.09, sections=96)
    inner.apply_translation((0, 0, 0.006))
    handle = trimesh.creation.torus(0.03, 0.006, major_sections=64, minor_sections=24)
    handle.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    handle.apply_translation((0.037, 0, 0))
    m = trimesh.boolean.union(
        [trimesh.boolean.difference([outer, inner], engine="manifold"), handle], engine="manifold"
    )
    while len(m.faces) < 50_000:
        m = m.subdivide()
    m.export(path)
    return len(m.faces)


def _timed(cmd: list[str], env: dict) -> tuple[float, float, str]:
    t0 = time.perf_counter()
    r0 = os.times()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    r1 = os.times()
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {p.stderr[-2000:]}")
    return (
        time.perf_counter() - t0,
        (r1.children_user - r0.children_user) + (r1.children_system - r0.children_system),
        p.stdout,
    )


def bench_add(lib: Path, tmp: Path, env: dict) -> dict:
    src = tmp / "cup50k.obj"
    tris = cup_50k(src)
    wall, cpu, out = _timed(PLACEBOT + ["library", "add", "cup50k", "--mesh", str(src), "--mass", "0.3", "--json"], env)
    m = json.loads(out)
    row = {
        "triangles": tris,
        "wall_s": wall,
        "cpu_s": cpu,
        "stages_s": m["timings_s"],
        "parts": m["decomposition"]["parts"],
    }
    print(f"add: {tris} triangles in {wall:.1f} s wall, {cpu:.1f} s CPU; stages {m['timings_s']}")
    return row


def bench_rank(repeats: int, env: dict) -> dict:
    out = {}
    for obj in ("cup50k", "mug"):
        walls = []
        for _ in range(repeats):
            w, _, _ = _timed(PLACEBOT + ["rank", "--object", obj, "--area", "flat", "--json"], env)
            walls.append(w)
        out[obj] = {"wall_s": walls, "median_s": statistics.median(walls)}
        print(f"rank {obj}:flat end to end: median {statistics.median(walls):.2f} s over {repeats}")
    return out


def bench_daemon(repeats: int, tmp: Path, env: dict) -> dict:
    from placebot.service.config import ZenohSettings
    from placebot.service.zenoh_session import open_session
    from placebot.system.cell_client import place_handing_over
    from placebot.system.process import PlacebotProcess, wait_token
    from placebot.system.process import free_port as fp

    port, cport, prefix = fp(), fp(), f"bench-lib-{os.getpid()}"
    cfg = tmp / "lib.toml"
    cfg.write_text(
        f'[zenoh]\nlisten = ["tcp/127.0.0.1:{port}"]\nprefix = "{prefix}"\n[arm]\ndriver = "zenoh"\n'
        '[ranking]\npreload = ["cup50k:flat", "plate:flat"]\ndefault_top_k = 10\n[planning]\nmax_attempts = 10\n'
    )
    os.environ.update(env)
    daemon = PlacebotProcess("the daemon", ["serve", "--config", str(cfg)], tmp / "daemon.log")
    sess = open_session(
        ZenohSettings(listen=(f"tcp/127.0.0.1:{cport}",), connect=(f"tcp/127.0.0.1:{port}",), prefix=prefix)
    )
    out: dict = {}
    try:
        wait_token(sess, f"{prefix}/daemon/alive", daemon, 600.0)
        for obj in ("cup50k", "plate"):
            samples = []
            for k in range(repeats):
                sim = PlacebotProcess(
                    "the cell",
                    ["sim", "--config", str(cfg), "--object", obj, "--area", "flat", "--realtime-factor", "0"]
                    + ["--connect", f"tcp/127.0.0.1:{port}"],
                    tmp / "sim.log",
                )
                try:
                    wait_token(sess, f"{prefix}/arm/alive", sim, 120.0)
                    time.sleep(0.5)
                    _, r = place_handing_over(
                        sess,
                        prefix,
                        {"request_id": f"{obj}-{k}", "object": obj, "area": "flat", "execute": True},
                        300,
                        daemon,
                    )
                finally:
                    sim.stop()
                if "error" in r:
                    raise SystemExit(f"{obj}: {r['error']}")
                samples.append(r["timings_s"]["to_first_trajectory_s"])
            out[obj] = {"to_first_trajectory_s": samples, "median_s": statistics.median(samples)}
            print(
                f"daemon {obj}:flat to first trajectory: median {statistics.median(samples) * 1e3:.0f} ms over {repeats}"
            )
    finally:
        sess.close()
        daemon.stop()
    return out


def bench_ray(pairs: str, locations: int) -> dict:
    from placebot.candidates.config import CandidateConfig
    from placebot.dataset.build import build_dataset
    from placebot.dataset.label import LabelSettings
    from placebot.dataset.pairs import parse_pairs
    from placebot.executors.registry import make_executor

    st = LabelSettings(candidates=CandidateConfig(num_locations=locations))
    ps = parse_pairs(pairs)
    out = {}
    with tempfile.TemporaryDirectory() as td:
        a, b = Path(td) / "one", Path(td) / "ray"
        t0 = time.perf_counter()
        build_dataset(a, ps, ("train", "test"), workers=1, settings=st, show_progress=False)
        one = time.perf_counter() - t0
        ex = make_executor("ray", workers=2)
        try:
            t0 = time.perf_counter()
            build_dataset(b, ps, ("train", "test"), settings=st, show_progress=False, executor=ex)
            two = time.perf_counter() - t0
        finally:
            ex.close()
        same = all((a / f.name).read_bytes() == f.read_bytes() for f in b.iterdir() if f.name != "build_log.json")
    files = 2 * len(ps)
    speedup = one / two
    # projection: 10 machines of 2 cores = 20 Ray workers; the jobs are independent, so the time is
    # the longest worker's share plus the cluster overhead measured here (two-worker wall minus half of one)
    overhead = max(two - one / 2.0, 0.0)
    per_file = one / files
    proj_files = 27 * 2
    proj_s = per_file * np.ceil(proj_files / 20) + overhead
    out = {
        "pairs": pairs,
        "files": files,
        "locations": locations,
        "one_worker_s": one,
        "ray_two_workers_s": two,
        "speedup": speedup,
        "same_bytes": same,
        "projection_10_machines": {
            "arithmetic": (
                f"per file {per_file:.1f} s on one worker; the study's 54 files on 20 workers (10 machines x 2 cores): "
                f"ceil(54/20) = {int(np.ceil(proj_files / 20))} rounds x {per_file:.1f} s + {overhead:.1f} s overhead "
                f"= {proj_s:.0f} s, against {per_file * proj_files:.0f} s on one worker ({per_file * proj_files / proj_s:.1f}x)"
            ),
            "seconds": float(proj_s),
        },
    }
    print(f"ray: {files} files, one worker {one:.1f} s, Ray on 2 CPUs {two:.1f} s: {speedup:.2f}x; same bytes: {same}")
    print("projection:", out["projection_10_machines"]["arithmetic"])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--parts", default="add,rank,daemon,ray")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--ray-pairs", default="disc:flat,spoon:flat,mug:flat,plate:flat")
    ap.add_argument("--ray-locations", type=int, default=20)
    args = ap.parse_args()
    parts = set(args.parts.split(","))
    res_path = ROOT / "bench" / "results" / "library.json"
    doc = json.loads(res_path.read_text()) if res_path.is_file() else {}
    doc["machine"] = f"{platform.machine()}, {os.cpu_count()} cores, shared with other developers"
    doc["date_utc"] = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        lib = tmp / "library"
        env = dict(os.environ, PLACEBOT_LIBRARY_DIR=str(lib))
        if parts & {"add", "rank", "daemon"}:
            doc["add"] = bench_add(lib, tmp, env)
        if "rank" in parts:
            doc["rank"] = bench_rank(args.repeats, env)
        if "daemon" in parts:
            doc["daemon"] = bench_daemon(args.repeats, tmp, env)
    if "ray" in parts:
        doc["ray"] = bench_ray(args.ray_pairs, args.ray_locations)
    write_json_atomic(res_path, doc)


if __name__ == "__main__":
    main()
