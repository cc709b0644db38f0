"""The executor interface: run ``fn(*args)`` for every ``args`` of a list, results to the caller."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import Any

OnResult = Callable[[int, Any], None]
"""Called in the caller's process with a job's index in the list and its result."""
OnProgress = Callable[..., None]
"""Called in the caller's process with the arguments a job passed to its ``report``."""


class Executor(ABC):
    """Runs independent jobs; ``workers`` of them at a time."""

    name: str
    workers: int

    @abstractmethod
    def run(
        self,
        fn: Callable[..., Any],
        jobs: Sequence[tuple],
        on_result: OnResult,
        on_progress: OnProgress | None = None,
    ) -> None:
        """Call ``fn(*args)`` for each ``args`` in ``jobs`` (``fn(*args, report)`` when
        ``on_progress`` is given: ``report(*msg)`` in a job reaches ``on_progress(*msg)`` here),
        in any order and place; ``on_result(index, result)`` here as each finishes. The first
        job to raise stops the run and its exception is raised here."""

    def close(self) -> None:
        """Release what the executor holds (nothing for most)."""

    def describe(self) -> str:
        return f"{self.name} ({self.workers} workers)"


def run_inline(
    fn: Callable[..., Any], jobs: Sequence[tuple], on_result: OnResult, on_progress: OnProgress | None
) -> None:
    """Run every job here, one after another (one worker, or a single job)."""
    for i, args in enumerate(jobs):
        on_result(i, fn(*args, on_progress) if on_progress is not None else fn(*args))
