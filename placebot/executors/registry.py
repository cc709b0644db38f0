"""Executors by name: ``process`` (the default) and ``ray``."""

from __future__ import annotations

from collections.abc import Callable

from placebot.errors import choices
from placebot.executors.base import Executor
from placebot.executors.errors import ExecutorError


def _process(workers: int | None, address: str | None) -> Executor:
    if address:
        raise ExecutorError("--address is for --executor ray; the process pool runs on this machine")
    from placebot.executors.process_pool import ProcessPoolExecutorBackend

    return ProcessPoolExecutorBackend(workers)


def _ray(workers: int | None, address: str | None) -> Executor:
    from placebot.executors.ray_backend import RayExecutor

    return RayExecutor(address=address, workers=workers)


EXECUTORS: dict[str, Callable[[int | None, str | None], Executor]] = {"process": _process, "ray": _ray}
DEFAULT_EXECUTOR = "process"


def make_executor(name: str = DEFAULT_EXECUTOR, workers: int | None = None, address: str | None = None) -> Executor:
    """The executor called ``name`` with ``workers`` (None or 0: all CPUs) and, for Ray, the
    cluster's ``address`` (None: a local instance)."""
    make = EXECUTORS.get(name)
    if make is None:
        raise ExecutorError(f"unknown executor {name!r}; valid: {choices(EXECUTORS)}")
    return make(workers, address)
