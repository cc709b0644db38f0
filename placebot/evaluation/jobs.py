"""Training jobs of the study, run in worker processes: each trains a model on training splits
and returns the scores it gives to the splits it is judged on (never labels of a test split)."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from placebot.dataset.pairs import Pair
from placebot.evaluation.config import FEATURE_GROUPS
from placebot.evaluation.study_data import cached_split
from placebot.learning.boosted import BoostedHyper, train_boosted
from placebot.learning.train import train_model

SPLITS = ("train", "test")


@dataclass(frozen=True)
class IndependentJob:
    """One task's own SVMs (its training split), for every C and feature group; scored on every
    pair's train and test split, so that any scenario can vote with it."""

    data: str
    pair: Pair
    pool: tuple[Pair, ...]
    grid_C: tuple[float, ...]
    groups: tuple[str, ...]
    tol: float
    max_iter: int
    splits: tuple[str, ...] = SPLITS

    @property
    def key(self) -> tuple:
        return ("independent", self.pair.key)

    @property
    def cost(self) -> float:
        return 1.0


@dataclass(frozen=True)
class MultiTaskJob:
    """A joint or shared-sparsity model on several tasks' training splits, scored on the
    held-out pair's train split (for choosing hyper-parameters) and test split (the report)."""

    data: str
    method: str
    scenario: str
    test: Pair
    train: tuple[Pair, ...]
    hyper: tuple[float, ...]  # (C,) for joint, (C, lambda_S, lambda_B) for shared
    tol: float
    max_iter: int
    splits: tuple[str, ...] = SPLITS

    @property
    def key(self) -> tuple:
        return (self.method, self.scenario, self.test.key, self.hyper)

    @property
    def cost(self) -> float:
        return float(len(self.train)) * (3.0 if self.method == "shared" else 1.0)


@dataclass(frozen=True)
class BoostedJob:
    """Gradient-boosted trees on several tasks' training splits (all pooled), scored on the
    held-out pair's train split (for choosing hyper-parameters) and test split (the report)."""

    data: str
    scenario: str
    test: Pair
    train: tuple[Pair, ...]
    hyper: BoostedHyper
    seed: int = 0
    splits: tuple[str, ...] = SPLITS
    method: str = "boosted"

    @property
    def key(self) -> tuple:
        return ("boosted", self.scenario, self.test.key, self.hyper)

    @property
    def cost(self) -> float:
        return float(len(self.train)) * self.hyper.max_iter / 50.0


def _solver_info(model) -> dict:
    s = model.solver
    return {k: s.get(k) for k in ("status", "iterations", "time_s", "objective", "relative_gap", "duality_gap")}


def run_independent(job: IndependentJob) -> tuple[tuple, dict]:
    tr = cached_split(job.data, job.pair, "train")
    out: dict = {}
    for group in job.groups:
        sl = FEATURE_GROUPS[group]
        for C in job.grid_C:
            t0 = time.perf_counter()
            m = train_model(
                {job.pair.key: (tr.features[:, sl], tr.valid)},
                "independent",
                0,
                tr.digest,
                C=C,
                tol=job.tol,
                max_iter=job.max_iter,
            )
            scores = {
                (q.key, s): m.scores(cached_split(job.data, q, s).features[:, sl], job.pair.key)
                for q in job.pool
                for s in job.splits
            }
            out[(C, group)] = {"scores": scores, "solver": _solver_info(m), "wall_s": time.perf_counter() - t0}
    return job.key, out


def run_multitask(job: MultiTaskJob) -> tuple[tuple, dict]:
    t0 = time.perf_counter()
    tasks = {}
    digests = []
    for q in job.train:
        d = cached_split(job.data, q, "train")
        tasks[q.key] = (d.features, d.valid)
        digests.append(d.digest)
    if job.method == "joint":
        m = train_model(tasks, "joint", 0, "", C=job.hyper[0], tol=job.tol, max_iter=job.max_iter)
    else:
        C, ls, lb = job.hyper
        m = train_model(tasks, "shared", 0, "", C=C, lam_s=ls, lam_b=lb, tol=job.tol, max_iter=job.max_iter)
    scores = {s: m.scores(cached_split(job.data, job.test, s).features, job.test.key) for s in job.splits}
    if job.test.key not in m.tasks:  # the paper's literal raw mean, reported beside the standardised vote
        raw = replace(m, voting="raw")
        scores |= {
            f"{s}_raw": raw.scores(cached_split(job.data, job.test, s).features, job.test.key) for s in job.splits
        }
    extra = {}
    if m.S is not None:
        extra = {
            "shared_features": int(np.count_nonzero(np.abs(m.B).max(axis=0) > 1e-9)),
            "sparse_entries": int(np.count_nonzero(np.abs(m.S) > 1e-9)),
        }
    return job.key, {"scores": scores, "solver": _solver_info(m) | extra, "wall_s": time.perf_counter() - t0}


def run_boosted(job: BoostedJob) -> tuple[tuple, dict]:
    t0 = time.perf_counter()
    tasks = {}
    for q in job.train:
        d = cached_split(job.data, q, "train")
        tasks[q.key] = (d.features, d.valid)
    m = train_boosted(tasks, job.hyper, job.seed)
    scores = {s: m.scores(cached_split(job.data, job.test, s).features) for s in job.splits}
    t = time.perf_counter() - t0
    return job.key, {"scores": scores, "solver": {"status": "fitted", "time_s": t}, "wall_s": t}


def run_job(job) -> tuple[tuple, dict]:
    """Dispatch (a module-level function, so that spawn workers can run it)."""
    if isinstance(job, IndependentJob):
        return run_independent(job)
    if isinstance(job, BoostedJob):
        return run_boosted(job)
    return run_multitask(job)
