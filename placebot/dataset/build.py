"""Build the dataset: one ``.npz`` per pair and split, plus ``summary.json`` and ``summary.md``.

Jobs (pair x split) run in worker processes, all cores by default; each job's result depends
only on the pair, split, seed and settings, never on the number of workers. A file already
built with the same inputs (same digest) is skipped. Every file is written atomically.
"""

from __future__ import annotations

import json
import logging
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from placebot.dataset.errors import DatasetError
from placebot.dataset.label import LabelSettings, job_digest, label_pair
from placebot.dataset.pairs import Pair
from placebot.executors.base import Executor
from placebot.executors.process_pool import ProcessPoolExecutorBackend
from placebot.io.atomic import check_writable_dir, write_json_atomic, write_npz_atomic, write_text_atomic

log = logging.getLogger(__name__)

PAPER_KEPT = (37655, 48600)


@dataclass(frozen=True)
class Job:
    pair: Pair
    split: str

    @property
    def filename(self) -> str:
        return f"{self.pair.stem}__{self.split}.npz"


def read_digest(path: Path) -> str | None:
    """The digest stored in a built file, or None if it is missing or unreadable."""
    try:
        with np.load(path, allow_pickle=False) as z:
            return str(z["digest"])
    except (OSError, KeyError, ValueError, EOFError):
        return None


def read_stats(path: Path) -> dict[str, Any]:
    with np.load(path, allow_pickle=False) as z:
        return json.loads(str(z["stats_json"]))


def _run_job(
    job: Job, seed: int, settings: LabelSettings, out: str, digest: str, report: Callable[[str, int], None] | None
) -> tuple[dict[str, Any], dict[str, float]]:
    arrays, stats, timings = label_pair(job.pair, job.split, seed, settings, report)
    stats["file"] = job.filename
    write_npz_atomic(
        Path(out) / job.filename,
        digest=np.array(digest),
        stats_json=np.array(json.dumps(stats)),
        **arrays,
    )
    return stats, timings


def build_dataset(
    out: str | Path,
    pairs: Sequence[Pair],
    splits: Sequence[str],
    seed: int = 0,
    workers: int | None = None,
    settings: LabelSettings | None = None,
    show_progress: bool = True,
    executor: Executor | None = None,
) -> dict[str, Any]:
    """Build (or complete) the dataset in ``out``; returns the summary. ``executor`` runs the
    pair files' jobs (default: ``workers`` local processes); the files do not depend on it."""
    st = settings or LabelSettings()
    out_dir = check_writable_dir(out)
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise DatasetError(f"workers must be an integer >= 1 (or omitted for all cores), got {workers!r}")
    nworkers = workers or os.cpu_count() or 1
    jobs = [Job(p, s) for p in pairs for s in splits]
    digests = {j: job_digest(j.pair, j.split, seed, st) for j in jobs}
    todo = [j for j in jobs if read_digest(out_dir / j.filename) != digests[j]]
    skipped = len(jobs) - len(todo)
    if skipped:
        log.info("%d of %d pair files already built with the same inputs; skipping them", skipped, len(jobs))
    per_job = st.candidates.num_locations * 18
    bar = tqdm(
        total=len(todo) * per_job,
        unit="placement",
        desc=f"labelling {len(todo)} pair files",
        disable=not show_progress,
        dynamic_ncols=True,
    )
    t0 = time.perf_counter()
    results: dict[Job, dict[str, Any]] = {}
    timings: dict[Job, dict[str, float]] = {}

    def on_progress(phase: str, k: int) -> None:
        if phase == "simulation_total":
            bar.total += k
            bar.refresh()
        else:
            bar.update(k)

    def on_result(i: int, result: tuple[dict[str, Any], dict[str, float]]) -> None:
        j = todo[i]
        results[j], timings[j] = result
        bar.set_postfix_str(f"{j.pair.key} {j.split}")

    ex = executor or ProcessPoolExecutorBackend(nworkers)
    try:
        ex.run(_run_job, [(j, seed, st, str(out_dir), digests[j]) for j in todo], on_result, on_progress)
    finally:
        bar.close()
    wall = time.perf_counter() - t0
    rows = []
    for j in jobs:
        rows.append(results[j] if j in results else read_stats(out_dir / j.filename))
    summary = make_summary(rows, seed, st)
    write_json_atomic(out_dir / "summary.json", summary)
    write_text_atomic(out_dir / "summary.md", summary_markdown(summary))
    simulated = sum(t["simulated"] for t in timings.values())
    sim_s = sum(t["simulation_s"] for t in timings.values())
    run = {
        "wall_s": wall,
        "built": len(todo),
        "skipped": skipped,
        "workers": nworkers if executor is None else executor.workers,
        "executor": ex.describe(),
        "simulated_placements": simulated,
        "simulation_cpu_s": sim_s,
        "placements_per_cpu_s": simulated / sim_s if sim_s > 0 else None,
        "jobs": {f"{j.pair.key}|{j.split}": t for j, t in timings.items()},
    }
    write_json_atomic(out_dir / "build_log.json", run)
    return summary | {"run": run}


def make_summary(rows: list[dict[str, Any]], seed: int, settings: LabelSettings) -> dict[str, Any]:
    """Per-pair counts and totals; depends only on the labels (timings are in build_log.json)."""
    totals = {k: int(sum(r[k] for r in rows)) for k in ("candidates", "collision_free", "stable", "valid")}
    failures = [{"pair": r["pair"], "split": r["split"], "why": r["failure"]} for r in rows if r.get("valid", 0) == 0]
    return {
        "seed": seed,
        "settings": settings.to_json(),
        "totals": totals,
        "paper": {"collision_free": PAPER_KEPT[0], "candidates": PAPER_KEPT[1]},
        "failures": failures,
        "pairs": rows,
    }


def summary_markdown(summary: dict[str, Any]) -> str:
    t = summary["totals"]
    lines = [
        "# Dataset summary",
        "",
        f"Seed {summary['seed']}. Kept {t['collision_free']} collision-free of {t['candidates']} candidates "
        f"(paper: {PAPER_KEPT[0]} of {PAPER_KEPT[1]}); {t['stable']} stable, {t['valid']} valid.",
        "",
        "| pair | split | candidates | collision-free | stable | valid | valid % of free | rule |",
        "|---|---|---:|---:|---:|---:|---:|---|",
    ]
    for r in summary["pairs"]:
        pct = 100.0 * r["valid"] / r["collision_free"] if r["collision_free"] else 0.0
        lines.append(
            f"| {r['pair']} | {r['split']} | {r['candidates']} | {r['collision_free']} | {r['stable']} | "
            f"{r['valid']} | {pct:.1f} | {r['rule']} |"
        )
    if summary["failures"]:
        lines += ["", "## Pairs without a valid placement", ""]
        lines += [f"- {f['pair']} ({f['split']}): {f['why']}" for f in summary["failures"]]
    else:
        lines += ["", "Every pair has at least one valid placement in each split."]
    return "\n".join(lines) + "\n"
