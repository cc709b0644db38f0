"""Jobs as Ray tasks: on a local Ray instance started here (no address), or on an existing
cluster (``address``, e.g. ``ray://head:10001`` or ``auto``). Each task asks for one CPU.

Ray is an optional dependency (``pip install 'placebot[ray]'``). A Ray instance already
running in this process (``ray.is_initialized()``) is used as it is and left running; one
started here is shut down by :meth:`close`. The jobs' environment carries the library
folder (``$PLACEBOT_LIBRARY_DIR``), so library names resolve on every worker that sees the
same folder (a shared file system on a cluster: ``docs/cluster.md``).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Sequence
from typing import Any

from placebot.executors.base import Executor, OnProgress, OnResult
from placebot.executors.errors import ExecutorError
from placebot.executors.process_pool import drain

log = logging.getLogger(__name__)

POLL_S = 0.2
LOCAL_START_ATTEMPTS = 3
"""A local instance's start is retried: on a loaded machine Ray's agent can miss the raylet's
fixed start-up wait, and the raylet then exits."""
ENV_PASSED = ("PLACEBOT_LIBRARY_DIR",)


def _ray() -> Any:
    try:
        import ray
    except ImportError as exc:
        raise ExecutorError(
            "--executor ray needs Ray: pip install 'placebot[ray]' (or pip install ray); "
            "the default executor is 'process'"
        ) from exc
    return ray


class RayExecutor(Executor):
    """Ray tasks, ``workers`` at a time (the cluster's CPUs when 0 or None)."""

    name = "ray"

    def __init__(self, address: str | None = None, workers: int | None = None) -> None:
        ray = _ray()
        self.address = address
        self._started = False
        if not ray.is_initialized():
            env = {k: os.environ[k] for k in ENV_PASSED if k in os.environ}
            kwargs: dict[str, Any] = {
                "runtime_env": {"env_vars": env} if env else None,
                "include_dashboard": False,
                "log_to_driver": False,
                "logging_level": logging.WARNING,
            }
            if address:
                kwargs["address"] = address
            else:
                # a busy machine can take longer than Ray's defaults to bring up a local raylet
                # and its agent (seen here with 20 jobs on 2 cores)
                os.environ.setdefault("RAY_raylet_start_wait_time_s", "300")
                os.environ.setdefault("RAY_agent_register_timeout_ms", "300000")
                if workers:
                    kwargs["num_cpus"] = workers
            for attempt in range(1 if address else LOCAL_START_ATTEMPTS):
                try:
                    ray.init(**kwargs)
                    break
                except Exception as exc:  # Ray raises bare Exception when a local raylet dies at start-up
                    ray.shutdown()
                    where = f"the Ray cluster at {address!r}" if address else "a local Ray instance"
                    if address or attempt == LOCAL_START_ATTEMPTS - 1:
                        raise ExecutorError(f"could not start or reach {where}: {exc}") from exc
                    log.warning("starting %s failed (%s); trying again", where, exc)
            self._started = True
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.workers = min(workers, cpus) if workers else cpus

    def run(
        self, fn: Callable[..., Any], jobs: Sequence[tuple], on_result: OnResult, on_progress: OnProgress | None = None
    ) -> None:
        ray = _ray()
        if not jobs:
            return
        remote = ray.remote(num_cpus=1, max_retries=0)(fn)
        q = None
        extra: tuple = ()
        if on_progress is not None:
            from ray.util.queue import Queue

            from placebot.executors.process_pool import QueueReporter

            q = Queue()
            extra = (QueueReporter(q),)
        waiting = list(enumerate(jobs))[::-1]
        running: dict[Any, int] = {}
        try:
            while waiting or running:
                while waiting and len(running) < self.workers:
                    i, args = waiting.pop()
                    running[remote.remote(*args, *extra)] = i
                done, _ = ray.wait(list(running), num_returns=1, timeout=POLL_S)
                if q is not None and on_progress is not None:
                    drain(q, on_progress)
                for ref in done:
                    i = running.pop(ref)
                    on_result(i, ray.get(ref))
            if q is not None and on_progress is not None:
                drain(q, on_progress)
        except BaseException:
            for ref in running:
                ray.cancel(ref, force=True)
            raise
        finally:
            if q is not None:
                q.shutdown()

    def close(self) -> None:
        if self._started:
            _ray().shutdown()
            self._started = False

    def describe(self) -> str:
        return f"ray ({self.workers} CPUs, {'cluster ' + self.address if self.address else 'local'})"
