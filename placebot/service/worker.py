"""The request queue and the one worker thread that serves it: one motion at a time.

:meth:`Worker.submit` never blocks: a request that finds ``queue_size`` others waiting is
refused with ``busy``. :meth:`Worker.stop` ends the request in flight (at its next
checkpoint, or at once during motion) and every waiting one with ``stopped``;
:meth:`Worker.shutdown` answers the waiting ones ``shutting_down`` and gives the one in
flight a grace period before answering it so too.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable

from placebot.service.errors import RequestError
from placebot.service.job import Job
from placebot.service.pipeline import PlacePipeline
from placebot.service.protocol import error_reply

log = logging.getLogger(__name__)


class Worker:
    """Serves :class:`Job` s from a bounded queue through ``pipeline`` on its own thread.
    ``on_change()`` is called whenever the queue, the request in flight or its stage changes,
    and ``on_reply(job, reply)`` after every reply."""

    def __init__(
        self,
        pipeline: PlacePipeline,
        queue_size: int,
        on_change: Callable[[], None] = lambda: None,
        on_reply: Callable[[Job, dict], None] = lambda job, reply: None,
    ) -> None:
        self.pipeline = pipeline
        self.queue_size = queue_size
        self._queue: queue.Queue[Job] = queue.Queue(maxsize=queue_size)
        self._on_change, self._on_reply = on_change, on_reply
        self._lock = threading.Lock()
        self._in_flight: Job | None = None
        self._stage: str | None = None
        self._stop_generation = 0
        self._shutting_down = False
        self._closed = threading.Event()
        self._idle = threading.Event()
        self._idle.set()
        self.served = 0
        self._progress_s = time.monotonic()  # the last job start, stage change or reply [s, monotonic]
        self._thread = threading.Thread(target=self._loop, name="placebot-worker", daemon=True)

    # --- state --------------------------------------------------------------------------------
    def start(self) -> Worker:
        self._thread.start()
        return self

    @property
    def stop_generation(self) -> int:
        with self._lock:
            return self._stop_generation

    def snapshot(self) -> tuple[str | None, str | None, int]:
        """(request id in flight, its stage, queue length)."""
        with self._lock:
            rid = self._in_flight.request_id if self._in_flight is not None else None
            return rid, self._stage, self._queue.qsize()

    def stalled(self, limit_s: float) -> bool:
        """The worker thread died, or a request in flight made no progress (a new stage) for
        ``limit_s`` [s]: the systemd watchdog is then no longer fed."""
        with self._lock:
            busy, since = self._in_flight is not None, time.monotonic() - self._progress_s
        return (self._thread.ident is not None and not self._thread.is_alive()) or (busy and since > limit_s)

    def _set_stage(self, stage: str | None) -> None:
        with self._lock:
            self._stage = stage
            self._progress_s = time.monotonic()
        self._on_change()

    def _abort_reason(self, job: Job) -> str | None:
        with self._lock:
            if self._shutting_down:
                return "shutting_down"
            if job.stop_generation != self._stop_generation:
                return "stopped"
        return None

    def _reply(self, job: Job, payload: dict) -> None:
        if job.reply(payload):
            with self._lock:
                self.served += 1
            self._on_reply(job, payload)

    # --- the API ------------------------------------------------------------------------------
    def submit(self, job: Job) -> None:
        """Queue ``job`` or raise ``RequestError`` (``busy``, ``shutting_down``)."""
        with self._lock:
            if self._shutting_down:
                raise RequestError(
                    "shutting_down", "the daemon is shutting down and takes no new requests", job.request_id
                )
            job.stop_generation = self._stop_generation
            try:
                self._queue.put_nowait(job)
            except queue.Full:
                busy = self._in_flight.request_id if self._in_flight is not None else "another request"
                raise RequestError(
                    "busy",
                    f"the queue is full: {self.queue_size} request(s) wait behind {busy}; try again later",
                    job.request_id,
                ) from None
        self._on_change()

    def _drain(self, code: str, message: str) -> int:
        n = 0
        while True:
            try:
                job = self._queue.get_nowait()
            except queue.Empty:
                break
            self._reply(job, error_reply(code, message, job.request_id))
            n += 1
        return n

    def stop(self, reason: str = "stop requested") -> int:
        """End the request in flight and every waiting one with ``stopped``; the number of
        waiting ones answered."""
        with self._lock:
            self._stop_generation += 1
        n = self._drain("stopped", f"a stop arrived before the request started ({reason})")
        self._on_change()
        return n

    def shutdown(self, grace_s: float) -> None:
        """Refuse new requests, answer the waiting ones, give the one in flight ``grace_s``
        [s] to end at a checkpoint, then answer it ``shutting_down`` if it has not been."""
        with self._lock:
            self._shutting_down = True
        self._drain("shutting_down", "the daemon is shutting down; the request was not started")
        if not self._idle.wait(grace_s):
            with self._lock:
                job = self._in_flight
            if job is not None:
                log.warning(
                    "request %s did not end within %.1f s of shutdown; answering it now", job.request_id, grace_s
                )
                self._reply(
                    job,
                    error_reply("shutting_down", "the daemon shut down before the request finished", job.request_id),
                )
        self._closed.set()
        self._thread.join(timeout=1.0)

    # --- the thread ---------------------------------------------------------------------------
    def _loop(self) -> None:
        while not self._closed.is_set():
            try:
                job = self._queue.get(timeout=0.05)
            except queue.Empty:
                continue
            with self._lock:
                self._in_flight = job
                self._idle.clear()
                self._progress_s = time.monotonic()
            self._on_change()
            try:
                self._serve(job)
            finally:
                with self._lock:
                    self._in_flight, self._stage = None, None
                    self._idle.set()
                self._on_change()

    def _serve(self, job: Job) -> None:
        rid = job.request_id
        why = self._abort_reason(job)
        if why is not None:
            self._reply(job, error_reply(why, f"request {rid} ended before it started", rid))
            return
        t0 = time.perf_counter()
        try:
            payload = self.pipeline.run(job.request, job.t_received, lambda: self._abort_reason(job), self._set_stage)
        except RequestError as exc:
            payload = error_reply(exc.code, exc.message, rid, getattr(exc, "timings_s", None))
        except Exception as exc:  # a bug must cost one request, never the daemon
            log.exception("request %s failed", rid)
            payload = error_reply("internal", f"{type(exc).__name__}: {exc}", rid)
        log.info(
            "request %s: %s in %.3f s",
            rid,
            payload.get("outcome") or payload["error"]["code"],
            time.perf_counter() - t0,
        )
        self._reply(job, payload)
