"""The study runner: baselines, training jobs (in worker processes), hyper-parameter selection
on training data, and the records of every (pair, scenario, method) with their scores."""

from __future__ import annotations

import hashlib
import logging
import multiprocessing as mp
import os
import time
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from placebot.baselines import get_baseline
from placebot.dataset.pairs import Pair
from placebot.evaluation.config import FEATURE_GROUPS, StudyConfig
from placebot.evaluation.diagnostics import orientation_prior_scores, preferred_tilt, preferred_tilt_oracle_scores
from placebot.evaluation.jobs import BoostedJob, IndependentJob, MultiTaskJob, run_job
from placebot.evaluation.metrics import precision_at, r0
from placebot.evaluation.scenarios import training_pairs
from placebot.evaluation.study_data import cached_split
from placebot.learning.model import vote

log = logging.getLogger(__name__)


@dataclass
class StudyResult:
    """Every record (one per pair, scenario, method and feature set) and the scores behind it."""

    config: StudyConfig
    records: list[dict] = field(default_factory=list)
    scores: dict[str, np.ndarray] = field(default_factory=dict)
    labels: dict[str, np.ndarray] = field(default_factory=dict)
    stable: dict[str, np.ndarray] = field(default_factory=dict)
    """The test splits' stability labels (valid = stable and preferred), for the reading."""
    orientations: dict[str, np.ndarray] = field(default_factory=dict)
    """The test splits' orientation indices (0-17), for the diagnostics."""
    preferred_tilts: dict[str, float] = field(default_factory=dict)
    """Each test pair's preferred tilt [deg], from its training split (the oracle's)."""
    selection: dict[str, dict] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    data_digest: str = ""


def _seed(base: int, *names: str) -> int:
    h = hashlib.sha256(("|".join((str(base),) + names)).encode()).digest()
    return int.from_bytes(h[:4], "little")


def score_key(method: str, scenario: str | None, features: str, pair: str) -> str:
    return f"{method}/{scenario or '-'}/{features}/{pair}"


def _metrics(scores: np.ndarray, valid: np.ndarray) -> tuple[float, float]:
    if scores.ndim == 2:
        vals = [(r0(s, valid), precision_at(s, valid, 5)) for s in scores]
        return float(np.mean([v[0] for v in vals])), float(np.mean([v[1] for v in vals]))
    return float(r0(scores, valid)), precision_at(scores, valid, 5)


def _run_jobs(jobs: list, workers: int, progress: Callable[[str, int], Iterable] | None, label: str) -> dict:
    """Run jobs in ``workers`` spawn processes (largest first); results by job key."""
    out: dict = {}
    if not jobs:
        return out
    jobs = sorted(jobs, key=lambda j: -j.cost)
    bar = progress(label, len(jobs)) if progress else None
    if workers <= 1:
        for j in jobs:
            k, v = run_job(j)
            out[k] = v
            if bar is not None:
                bar.update(1)
    else:
        with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as pool:
            futs = [pool.submit(run_job, j) for j in jobs]
            for f in as_completed(futs):
                k, v = f.result()
                out[k] = v
                if bar is not None:
                    bar.update(1)
    if bar is not None:
        bar.close()
    return out


def _select(
    name: str, grid: list, train_metric: Callable[[object, Pair], tuple[float, float]], pairs: tuple[Pair, ...]
) -> tuple[object, dict]:
    """The grid point with the best mean training-split Pre@5, then R0, then grid order."""
    rows = []
    for g in grid:
        vals = [train_metric(g, t) for t in pairs]
        vals = [v for v in vals if v is not None]
        rows.append(
            {
                "hyper": g,
                "mean_r0_train": float(np.mean([v[0] for v in vals])),
                "mean_pre5_train": float(np.mean([v[1] for v in vals])),
                "held_out": len(vals),
            }
        )
    best = min(range(len(rows)), key=lambda i: (-rows[i]["mean_pre5_train"], rows[i]["mean_r0_train"], i))
    log.info("%s: chose %s", name, rows[best]["hyper"])
    return grid[best], {
        "rule": "leave-one-task-out (NENO) on training splits; best mean Pre@5, then R0",
        "grid": rows,
        "chosen": rows[best]["hyper"],
    }


def run_study(
    data: str | Path, config: StudyConfig, progress: Callable[[str, int], Iterable] | None = None
) -> StudyResult:
    """Run the study on a built dataset at ``data``. ``progress(label, total)`` may return a bar."""
    t_start = time.perf_counter()
    data = str(Path(data))
    cfg = config
    res = StudyResult(config=cfg)
    workers = cfg.workers or (os.cpu_count() or 1)
    pairs = cfg.pairs
    h = hashlib.sha256()
    splits = ("train",) if cfg.selection_only else ("train", "test")
    for p in cfg.pool:  # every file is read: voters and training sets span the pool
        for s in splits:
            h.update(cached_split(data, p, s).digest.encode())
    res.data_digest = h.hexdigest()[:32]
    test = {} if cfg.selection_only else {p.key: cached_split(data, p, "test") for p in pairs}
    train_valid = {p.key: cached_split(data, p, "train").valid for p in cfg.pool}
    for k, d in test.items():
        res.labels[k] = d.valid
        res.stable[k] = d.stable
        res.orientations[k] = d.candidates.orientation_index
    for p in pairs if not cfg.selection_only else ():
        tr = cached_split(data, p, "train")
        res.preferred_tilts[p.key] = preferred_tilt(tr.candidates.orientation_index, tr.valid)

    def record(
        pair: Pair, scenario: str | None, method: str, features: str, scores: np.ndarray | None, **extra
    ) -> None:
        rec = {
            "pair": pair.key,
            "object": pair.object,
            "area": pair.area,
            "scenario": scenario,
            "method": method,
            "features": features,
            "available": scores is not None,
            "candidates": int(len(test[pair.key].valid)),
            "valid": int(test[pair.key].valid.sum()),
        }
        if scores is not None and not test[pair.key].valid.any():
            rec["available"], rec["reason"] = False, "no valid placement in the test split: R0 is undefined"
        elif scores is not None:
            key = score_key(method, scenario, features, pair.key)
            res.scores[key] = np.asarray(scores, dtype=np.float64)
            rec["r0"], rec["pre5"] = _metrics(res.scores[key], test[pair.key].valid)
            rec["scores_key"] = key
        rec.update(extra)
        res.records.append(rec)

    # baselines: no training data
    t0 = time.perf_counter()
    for method in (
        m for m in ("chance", "flat-upright", "lowest-point") if m in cfg.methods and not cfg.selection_only
    ):
        b = get_baseline(method)
        for p in pairs:
            cands = test[p.key].candidates
            if b.random:
                sc = np.stack(
                    [b.scores(cands, _seed(cfg.seed, method, p.key, str(d))) for d in range(cfg.random_draws)]
                )
            else:
                sc = b.scores(cands, 0)
            record(p, None, method, "all", sc, draws=cfg.random_draws if b.random else 1)
    res.timings["baselines_s"] = time.perf_counter() - t0

    neno = {p.key: training_pairs("NENO", p, cfg.pool) for p in pairs}
    # diagnostics (issue 16), never methods: the orientation prior of the NENO training tasks
    if not cfg.selection_only and cfg.diagnostics:
        for p in pairs:
            tr = [cached_split(data, q, "train") for q in neno[p.key]]
            sc = (
                orientation_prior_scores(
                    [d.candidates.orientation_index for d in tr],
                    [d.valid for d in tr],
                    test[p.key].candidates.orientation_index,
                )
                if tr
                else None
            )
            record(p, "NENO", "orientation-prior", "all", sc, train_pairs=[q.key for q in neno[p.key]])

    # phase 1: independent SVMs of every task, and the NENO grids of joint, shared and boosted
    jobs: list = []
    if "independent" in cfg.methods:
        t2_pairs = {p.key for p in pairs} if (cfg.table2 and "SESO" in cfg.scenarios) else set()
        for q in cfg.pool:
            groups = tuple(FEATURE_GROUPS) if q.key in t2_pairs else ("all",)
            jobs.append(IndependentJob(data, q, cfg.pool, cfg.grid_C, groups, cfg.tol, cfg.max_iter, splits))
    if "joint" in cfg.methods:
        jobs += [
            MultiTaskJob(data, "joint", "NENO", p, neno[p.key], (C,), cfg.tol, cfg.max_iter, splits)
            for p in pairs
            for C in cfg.grid_C
            if neno[p.key]
        ]
    if "shared" in cfg.methods:
        jobs += [
            MultiTaskJob(data, "shared", "NENO", p, neno[p.key], tuple(g), cfg.tol, cfg.max_iter, splits)
            for p in pairs
            for g in cfg.grid_shared
            if neno[p.key]
        ]
    if "boosted" in cfg.methods:
        jobs += [
            BoostedJob(data, "NENO", p, neno[p.key], g, cfg.seed, splits)
            for p in pairs
            for g in cfg.grid_boosted
            if neno[p.key]
        ]
    t0 = time.perf_counter()
    out = _run_jobs(jobs, workers, progress, "training (grid)")
    res.timings["training_grid_s"] = time.perf_counter() - t0

    def indep_scores(
        C: float, group: str, voters: tuple[Pair, ...], t: Pair, split: str, voting: str = "standardised"
    ) -> np.ndarray:
        each = [out[("independent", q.key)][(C, group)]["scores"][(t.key, split)] for q in voters]
        return vote(np.stack(each, axis=1), voting)

    def train_metric_indep(C: float, t: Pair):
        if not neno[t.key] or not train_valid[t.key].any():
            return None
        return _metrics(indep_scores(C, "all", neno[t.key], t, "train"), train_valid[t.key])

    def train_metric_multi(method: str):
        def f(g, t: Pair):
            if not neno[t.key] or not train_valid[t.key].any():
                return None
            hk = g if method == "boosted" else tuple(g)
            return _metrics(out[(method, "NENO", t.key, hk)]["scores"]["train"], train_valid[t.key])

        return f

    grids = {
        "independent": (list(cfg.grid_C), train_metric_indep),
        "joint": ([(C,) for C in cfg.grid_C], train_metric_multi("joint")),
        "shared": ([tuple(g) for g in cfg.grid_shared], train_metric_multi("shared")),
        "boosted": (list(cfg.grid_boosted), train_metric_multi("boosted")),
    }
    chosen = {}
    for m in (m for m in grids if m in cfg.methods):
        chosen[m], res.selection[m] = _select(m, grids[m][0], grids[m][1], pairs)
    if cfg.selection_only:
        res.timings["total_s"] = time.perf_counter() - t_start
        return res

    if "independent" in cfg.methods:
        C_ind = chosen["independent"]
        for s in cfg.scenarios:
            for t in pairs:
                voters = training_pairs(s, t, cfg.pool)
                sc = indep_scores(C_ind, "all", voters, t, "test") if voters else None
                record(
                    t,
                    s,
                    "independent",
                    "all",
                    sc,
                    train_pairs=[q.key for q in voters],
                    hyper={"C": C_ind},
                    voting=bool(voters) and t not in voters,
                )
                if voters and t not in voters:  # the paper's literal rule, beside
                    record(
                        t,
                        s,
                        "independent-raw",
                        "all",
                        indep_scores(C_ind, "all", voters, t, "test", "raw"),
                        train_pairs=[q.key for q in voters],
                        hyper={"C": C_ind},
                        voting=True,
                    )
                if s == "NENO" and cfg.diagnostics and voters:
                    oracle = preferred_tilt_oracle_scores(
                        sc,
                        cached_split(data, t, "train").candidates.orientation_index,
                        train_valid[t.key],
                        test[t.key].candidates.orientation_index,
                    )
                    record(t, s, "oracle-tilt", "all", oracle, train_pairs=[q.key for q in voters])
        if cfg.table2 and "SESO" in cfg.scenarios:
            for group in (g for g in FEATURE_GROUPS if g != "all"):
                for t in pairs:
                    record(
                        t,
                        "SESO",
                        "independent",
                        group,
                        indep_scores(C_ind, group, (t,), t, "test"),
                        train_pairs=[t.key],
                        hyper={"C": C_ind},
                    )
        res.timings["independent_cpu_s"] = float(
            sum(v[(C_ind, "all")]["solver"]["time_s"] for k, v in out.items() if k[0] == "independent")
        )
    if "joint" in cfg.methods:
        (C_j,) = chosen["joint"]
        for t in pairs:
            r = out.get(("joint", "NENO", t.key, (C_j,)))
            record(
                t,
                "NENO",
                "joint",
                "all",
                r["scores"]["test"] if r else None,
                train_pairs=[q.key for q in neno[t.key]],
                hyper={"C": C_j},
                solver=r["solver"] if r else None,
            )
        res.timings["joint_neno_cpu_s"] = float(
            sum(out[("joint", "NENO", t.key, (C_j,))]["solver"]["time_s"] for t in pairs if neno[t.key])
        )
    if "shared" in cfg.methods:
        g_s = chosen["shared"]
        res.timings["shared_neno_cpu_s"] = float(
            sum(out[("shared", "NENO", t.key, g_s)]["solver"]["time_s"] for t in pairs if neno[t.key])
        )
        # phase 2: the other scenarios at the chosen hyper-parameters
        jobs2 = [
            MultiTaskJob(data, "shared", s, t, training_pairs(s, t, cfg.pool), g_s, cfg.tol, cfg.max_iter)
            for s in cfg.scenarios
            if s != "NENO"
            for t in pairs
            if training_pairs(s, t, cfg.pool)
        ]
        t0 = time.perf_counter()
        out |= _run_jobs(jobs2, workers, progress, "training (shared, other scenarios)")
        res.timings["training_other_s"] = time.perf_counter() - t0
        hyper = dict(zip(("C", "lam_s", "lam_b"), g_s))
        for s in cfg.scenarios:
            for t in pairs:
                voters = training_pairs(s, t, cfg.pool)
                r = out.get(("shared", s, t.key, g_s)) if voters else None
                record(
                    t,
                    s,
                    "shared",
                    "all",
                    r["scores"]["test"] if r else None,
                    train_pairs=[q.key for q in voters],
                    hyper=hyper,
                    solver=r["solver"] if r else None,
                    voting=bool(voters) and t not in voters,
                )
                if r and "test_raw" in r["scores"]:
                    record(
                        t,
                        s,
                        "shared-raw",
                        "all",
                        r["scores"]["test_raw"],
                        train_pairs=[q.key for q in voters],
                        hyper=hyper,
                        voting=True,
                    )
    if "boosted" in cfg.methods:
        g_b = chosen["boosted"]
        jobs3 = [
            BoostedJob(data, s, t, training_pairs(s, t, cfg.pool), g_b, cfg.seed)
            for s in cfg.scenarios
            if s != "NENO"
            for t in pairs
            if training_pairs(s, t, cfg.pool)
        ]
        t0 = time.perf_counter()
        out |= _run_jobs(jobs3, workers, progress, "training (boosted, other scenarios)")
        res.timings["training_boosted_other_s"] = time.perf_counter() - t0
        res.timings["boosted_neno_cpu_s"] = float(
            sum(out[("boosted", "NENO", t.key, g_b)]["solver"]["time_s"] for t in pairs if neno[t.key])
        )
        for s in cfg.scenarios:
            for t in pairs:
                voters = training_pairs(s, t, cfg.pool)
                r = out.get(("boosted", s, t.key, g_b)) if voters else None
                record(
                    t,
                    s,
                    "boosted",
                    "all",
                    r["scores"]["test"] if r else None,
                    train_pairs=[q.key for q in voters],
                    hyper=g_b.to_json(),
                )
    res.timings["total_s"] = time.perf_counter() - t_start
    return res
