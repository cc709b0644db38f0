"""Cross-check a built dataset's stability labels in MuJoCo (see ``physics/mujoco_check.py``).

For each pair file a seeded sample of placements, half labelled stable and half unstable
where there are enough of each, is re-simulated in MuJoCo; the report gives the agreement
and the confusion counts per pair.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from placebot.dataset.build import Job
from placebot.dataset.errors import DatasetError
from placebot.dataset.pairs import Pair
from placebot.io.atomic import write_json_atomic, write_text_atomic
from placebot.labels.preferences import preferred
from placebot.physics.config import StabilityConfig
from placebot.physics.mujoco_check import simulate_placements_mujoco
from placebot.shapes.registry import get_shape

log = logging.getLogger(__name__)


def sample_indices(stable: np.ndarray, per_class: int, rng: np.random.Generator) -> np.ndarray:
    """Up to ``per_class`` stable and ``per_class`` unstable indices, sorted."""
    out = []
    for mask in (stable, ~stable):
        idx = np.flatnonzero(mask)
        out.append(rng.choice(idx, size=min(per_class, len(idx)), replace=False) if len(idx) else idx)
    return np.sort(np.concatenate(out))


def _check_file(data: str, job: Job, per_class: int, seed: int, index: int) -> dict[str, Any]:
    with np.load(Path(data) / job.filename) as z:
        poses, stable, valid = z["poses"], z["stable"], z["valid"]
    rng = np.random.default_rng([seed, index])
    idx = sample_indices(stable, per_class, rng)
    obj, area = get_shape(job.pair.object, "object"), get_shape(job.pair.area, "area")
    m = simulate_placements_mujoco(obj, area, poses[idx], StabilityConfig())
    a, b = stable[idx], m.stable
    valid_mj = m.stable & preferred(obj, area, m.rest_poses)
    return {
        "pair": job.pair.key,
        "split": job.split,
        "checked": int(len(idx)),
        "agree": int((a == b).sum()),
        "stable_both": int((a & b).sum()),
        "unstable_both": int((~a & ~b).sum()),
        "stable_pybullet_only": int((a & ~b).sum()),
        "stable_mujoco_only": int((~a & b).sum()),
        "disagreeing_indices": idx[a != b].tolist(),
        "valid_agree": int((valid[idx] == valid_mj).sum()),
    }


def crosscheck(
    data: str | Path,
    pairs: Sequence[Pair],
    splits: Sequence[str],
    per_class: int = 10,
    seed: int = 0,
    show_progress: bool = True,
    workers: int | None = None,
) -> dict[str, Any]:
    """Re-simulate a seeded sample of each pair file in MuJoCo; write and return the report."""
    d = Path(data)
    jobs = [Job(p, s) for p in pairs for s in splits]
    missing = [j.filename for j in jobs if not (d / j.filename).is_file()]
    if missing:
        raise DatasetError(
            f"{str(d)!r} lacks {len(missing)} pair files (e.g. {missing[0]}); build them with 'placebot dataset build'"
        )
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise DatasetError(f"workers must be an integer >= 1 (or omitted for all cores), got {workers!r}")
    n = min(workers or os.cpu_count() or 1, len(jobs))
    rows: list[dict[str, Any]] = [{}] * len(jobs)
    bar = tqdm(total=len(jobs), desc="MuJoCo cross-check", unit="pair file", disable=not show_progress)
    try:
        if n <= 1:
            for k, j in enumerate(jobs):
                rows[k] = _check_file(str(d), j, per_class, seed, k)
                bar.update(1)
        else:
            with ProcessPoolExecutor(max_workers=n, mp_context=mp.get_context("spawn")) as pool:
                futures = {pool.submit(_check_file, str(d), j, per_class, seed, k): k for k, j in enumerate(jobs)}
                for f in as_completed(futures):
                    rows[futures[f]] = f.result()
                    bar.update(1)
    finally:
        bar.close()
    checked = sum(r["checked"] for r in rows)
    agree = sum(r["agree"] for r in rows)
    valid_agree = sum(r["valid_agree"] for r in rows)
    report = {
        "per_class": per_class,
        "seed": seed,
        "checked": checked,
        "agree": agree,
        "agreement": agree / checked if checked else None,
        "valid_agree": valid_agree,
        "valid_agreement": valid_agree / checked if checked else None,
        "pairs": rows,
    }
    write_json_atomic(d / "crosscheck.json", report)
    write_text_atomic(d / "crosscheck.md", crosscheck_markdown(report))
    return report


def crosscheck_markdown(r: dict[str, Any]) -> str:
    pct = 100.0 * r["agreement"] if r["agreement"] is not None else 0.0
    lines = [
        "# Stability labels: PyBullet against MuJoCo",
        "",
        f"{r['agree']} of {r['checked']} sampled placements agree ({pct:.1f} %); "
        f"up to {r['per_class']} stable and {r['per_class']} unstable per pair file, seed {r['seed']}. "
        f"The valid label (stable and preferred, the rule applied to each engine's rest pose) agrees on "
        f"{r['valid_agree']} of {r['checked']}.",
        "",
        "| pair | split | checked | stable agrees | stable both | unstable both | stable only in PyBullet | "
        "stable only in MuJoCo | valid agrees |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for x in r["pairs"]:
        lines.append(
            f"| {x['pair']} | {x['split']} | {x['checked']} | {x['agree']} | {x['stable_both']} | {x['unstable_both']} | "
            f"{x['stable_pybullet_only']} | {x['stable_mujoco_only']} | {x['valid_agree']} |"
        )
    return "\n".join(lines) + "\n"
