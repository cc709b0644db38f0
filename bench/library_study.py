"""The larger study on generated meshes (issue 17): meshes the project did not design
(:mod:`placebot.library.procedural`), added to a library, labelled against areas, and the
shipped model's and a library-trained model's transfer to a held-out part reported.

    nice -n 15 .venv/bin/python bench/library_study.py --dir study/ --count 50 --areas flat --locations 10

Steps, each resumable (an entry or pair file already there is kept):

1. ``--count`` meshes (ten kinds in turn) added to ``DIR/library`` with the library's checks;
   CoACD settings from ``--coacd-iterations`` etc. (recorded in each manifest).
2. ``placebot dataset build --library``: every library object against ``--areas``, both splits,
   ``--locations`` candidate locations (x 18 orientations) per pair and split.
3. Held out: the last ten meshes (one of each kind, ``gen-*-04``), never used for any choice.
   The shipped model and a joint SVM trained on the other meshes' train splits rank the held-out
   test splits: R0, Pre@5 (chance beside), and the placement the system would act on (the best
   ranked of the top 10 whose verification, the same simulation as the label, says stable):
   how often one exists and is also preferred.

Writes ``DIR/study.json`` and prints a summary; times in CPU seconds as well as wall seconds
(the machine is shared)."""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from placebot.candidates.config import CandidateConfig
from placebot.dataset.build import build_dataset
from placebot.dataset.label import LabelSettings
from placebot.dataset.pairs import library_pairs
from placebot.evaluation.metrics import precision_at, r0
from placebot.features import FEATURE_VERSION
from placebot.io.atomic import write_json_atomic
from placebot.learning.model import load_model
from placebot.learning.train import train_model
from placebot.library.config import LibraryConfig
from placebot.library.entry import AddRequest
from placebot.library.procedural import KINDS, mesh_set
from placebot.library.store import Library
from placebot.shapes.errors import ShapeError
from placebot.shapes.library_shape import set_library_dir

SHIPPED = Path(__file__).resolve().parents[1] / "placebot" / "models" / "shared_all.npz"
TOP = 10


def add_meshes(lib: Library, count: int, seed: int) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as td:
        for name, mesh in mesh_set(count, seed):
            if name in lib.names():
                m = lib.manifest(name)
                rows.append({"name": name, "status": "kept", "parts": m["decomposition"].get("parts", 1)})
                continue
            src = Path(td) / f"{name}.obj"
            mesh.export(src)
            t0, c0 = time.perf_counter(), time.process_time()
            try:
                m = lib.add(AddRequest(name=name, mesh=src))
                row = {
                    "name": name,
                    "status": "added",
                    "parts": m["decomposition"].get("parts", 1),
                    "grasp_count": m["grasps"]["count"],
                    "triangles": m["source"]["triangles"],
                    "timings_s": m["timings_s"],
                }
            except ShapeError as exc:
                row = {"name": name, "status": "rejected", "why": str(exc)}
            row |= {"wall_s": round(time.perf_counter() - t0, 2), "cpu_s": round(time.process_time() - c0, 2)}
            print(json.dumps(row), flush=True)
            rows.append(row)
    return rows


def _load(data: Path, stem: str, split: str):
    with np.load(data / f"{stem}__{split}.npz") as z:
        return z["features"], z["valid"], z["stable"]


def transfer(data: Path, pairs, held_out: set[str]) -> dict:
    train = [p for p in pairs if p.object not in held_out]
    test = [p for p in pairs if p.object in held_out]
    tasks = {}
    for p in train:
        X, v, _ = _load(data, p.stem, "train")
        if v.any() and len(v):
            tasks[p.key] = (X, v)
    models = {"shipped": load_model(SHIPPED, FEATURE_VERSION)}
    if len(tasks) >= 2:
        models["library-joint"] = train_model(tasks, "joint", FEATURE_VERSION, "library-study", C=1.0)
    out = {"train_pairs": len(train), "train_tasks_with_valid": len(tasks), "held_out_pairs": len(test)}
    rng = np.random.default_rng(0)
    for name, model in models.items():
        rows = []
        for p in test:
            X, v, st = _load(data, p.stem, "test")
            if len(v) == 0:
                rows.append({"pair": p.key, "candidates": 0})
                continue
            s = model.scores(X)
            order = np.argsort(-s, kind="stable")[:TOP]
            acted = next((int(i) for i in order if st[i]), None)
            row = {
                "pair": p.key,
                "candidates": int(len(v)),
                "valid": int(v.sum()),
                "stable": int(st.sum()),
                "acted_on_exists": acted is not None,
                "acted_on_valid": bool(acted is not None and v[acted]),
            }
            if v.any():
                row |= {
                    "r0": r0(s, v),
                    "pre5": precision_at(s, v, 5),
                    "chance_r0": float(np.mean([r0(rng.random(len(v)), v) for _ in range(20)])),
                }
            rows.append(row)
        with_valid = [r for r in rows if "r0" in r]
        with_cands = [r for r in rows if r.get("candidates")]
        out[name] = {
            "pairs": rows,
            "mean_r0": float(np.mean([r["r0"] for r in with_valid])) if with_valid else None,
            "mean_pre5": float(np.mean([r["pre5"] for r in with_valid])) if with_valid else None,
            "mean_chance_r0": float(np.mean([r["chance_r0"] for r in with_valid])) if with_valid else None,
            "acted_on_stable_share": float(np.mean([r["acted_on_exists"] for r in with_cands])) if with_cands else None,
            "acted_on_valid_share": float(np.mean([r["acted_on_valid"] for r in with_cands])) if with_cands else None,
        }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", required=True)
    ap.add_argument("--count", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--areas", default="flat")
    ap.add_argument("--locations", type=int, default=10)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--coacd-iterations", type=int, default=5)
    ap.add_argument("--coacd-nodes", type=int, default=5)
    ap.add_argument("--coacd-resolution", type=int, default=300)
    ap.add_argument("--coacd-max-parts", type=int, default=16)
    args = ap.parse_args()
    root = Path(args.dir)
    cfg = LibraryConfig(
        dir=root / "library",
        coacd_mcts_iterations=args.coacd_iterations,
        coacd_mcts_nodes=args.coacd_nodes,
        coacd_resolution=args.coacd_resolution,
        coacd_max_convex_hull=args.coacd_max_parts,
        preview_px=240,
    )
    set_library_dir(cfg.path)
    t0, c0 = time.perf_counter(), time.process_time()
    added = add_meshes(Library(cfg), args.count, args.seed)
    t1, c1 = time.perf_counter(), time.process_time()
    pairs = library_pairs(args.areas)
    settings = LabelSettings(candidates=CandidateConfig(num_locations=args.locations))
    summary = build_dataset(
        root / "data",
        pairs,
        ("train", "test"),
        seed=args.seed,
        workers=args.workers,
        settings=settings,
        show_progress=False,
    )
    t2, c2 = time.perf_counter(), time.process_time()
    held = {n for n, _ in mesh_set(args.count, args.seed)[-len(KINDS) :]}
    doc = {
        "command": " ".join(
            ["bench/library_study.py"] + [f"--{k.replace('_', '-')} {v}" for k, v in vars(args).items()]
        ),
        "machine": f"{os.cpu_count()} cores, shared",
        "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
        "meshes": added,
        "held_out": sorted(held),
        "pairs": len(pairs),
        "dataset_totals": summary["totals"],
        "dataset_failures": len(summary["failures"]),
        "label_cpu_s": summary["run"]["simulation_cpu_s"],
        "times": {"add_wall_s": t1 - t0, "add_cpu_s": c1 - c0, "build_wall_s": t2 - t1, "build_cpu_s_driver": c2 - c1},
        "transfer": transfer(root / "data", pairs, held),
    }
    write_json_atomic(root / "study.json", doc)
    tr = doc["transfer"]
    for m in ("shipped", "library-joint"):
        if m in tr:
            r = tr[m]
            print(
                f"{m}: held-out R0 {r['mean_r0']} (chance {r['mean_chance_r0']}), Pre@5 {r['mean_pre5']}, "
                f"acted-on stable {r['acted_on_stable_share']}, valid {r['acted_on_valid_share']}"
            )


if __name__ == "__main__":
    main()
