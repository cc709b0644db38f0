"""Jobs in local worker processes (spawned, so each starts clean): the default executor."""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any

from placebot.executors.base import Executor, OnProgress, OnResult, run_inline
from placebot.executors.errors import ExecutorError

POLL_S = 0.2


class QueueReporter:
    """A job's ``report``: puts its arguments on a queue the caller drains."""

    def __init__(self, q: Any) -> None:
        self.q = q

    def __call__(self, *msg: Any) -> None:
        self.q.put(msg)


def drain(q: Any, on_progress: OnProgress) -> None:
    while True:
        try:
            msg = q.get_nowait()
        except queue.Empty:
            return
        on_progress(*msg)


class ProcessPoolExecutorBackend(Executor):
    """``workers`` spawned processes on this machine (all cores when 0 or None)."""

    name = "process"

    def __init__(self, workers: int | None = None) -> None:
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 0):
            raise ExecutorError(f"workers must be an integer >= 1 (or 0 / omitted for all cores), got {workers!r}")
        self.workers = workers or os.cpu_count() or 1

    def run(
        self, fn: Callable[..., Any], jobs: Sequence[tuple], on_result: OnResult, on_progress: OnProgress | None = None
    ) -> None:
        if self.workers == 1 or len(jobs) <= 1:
            run_inline(fn, jobs, on_result, on_progress)
            return
        ctx = mp.get_context("spawn")
        with ctx.Manager() as manager:
            q = manager.Queue()
            report = QueueReporter(q)
            with ProcessPoolExecutor(max_workers=min(self.workers, len(jobs)), mp_context=ctx) as pool:
                futures = {
                    pool.submit(fn, *args, *((report,) if on_progress is not None else ())): i
                    for i, args in enumerate(jobs)
                }
                pending = set(futures)
                while pending:
                    done, pending = wait(pending, timeout=POLL_S, return_when=FIRST_COMPLETED)
                    if on_progress is not None:
                        drain(q, on_progress)
                    for f in done:
                        on_result(futures[f], f.result())
                if on_progress is not None:
                    drain(q, on_progress)
