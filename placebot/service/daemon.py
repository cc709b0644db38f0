"""The place-request daemon: a Zenoh node with the queryable ``{prefix}/place``, the status
publisher ``{prefix}/status``, the stop subscriber ``{prefix}/stop`` and the liveliness token
``{prefix}/daemon/alive``; one worker thread serves the requests (:mod:`placebot.service.worker`).

Threads: Zenoh's callbacks parse and validate a request and queue it (or answer it at once
with an error); the worker runs the pipeline; the main thread (:meth:`Daemon.run`) turns a
loop that publishes the status every ``service.status_period_s``, feeds the systemd watchdog
through its heartbeat and waits for SIGTERM or SIGINT. Shutdown: STOPPING=1, the arm is
stopped, waiting requests are answered ``shutting_down``, the one in flight gets
``service.shutdown_grace_s``, then the token, the queryable and the session are closed.
"""

from __future__ import annotations

import logging
import threading
import time
from typing import Any

from placebot.devices.arm import Arm
from placebot.devices.gripper import Gripper
from placebot.devices.registry import make_device
from placebot.features import FEATURE_VERSION
from placebot.io.json_payload import dumps
from placebot.io.shutdown import ShutdownRequest
from placebot.learning.model import load_model
from placebot.service.config import DaemonConfig
from placebot.service.errors import RequestError
from placebot.service.job import Job
from placebot.service.keys import ServiceKeys
from placebot.service.pair_cache import PairCache
from placebot.service.pipeline import PlacePipeline
from placebot.service.planner_registry import make_planner
from placebot.service.protocol import error_reply, parse_place_request
from placebot.service.sd_notify import Notifier, WatchdogPinger, watchdog_period_s
from placebot.service.worker import Worker
from placebot.service.zenoh_session import open_session

log = logging.getLogger(__name__)

TICK_S = 0.1


class Daemon:
    """``placebot serve``: :meth:`start`, then :meth:`run` until a signal (or :meth:`request_shutdown`)."""

    def __init__(self, config: DaemonConfig, notifier: Notifier | None = None) -> None:
        self.config = config
        self.keys = ServiceKeys(config.zenoh.prefix)
        self.notifier = notifier or Notifier()
        self._shutdown = ShutdownRequest()
        self._status_lock = threading.Lock()
        self._state = "starting"
        self._heartbeat = time.monotonic()
        self._started = time.monotonic()
        self._replies = 0
        self._closed = False
        self.session: Any = None
        self.arm: Arm | None = None
        self.gripper: Gripper | None = None
        self.worker: Worker | None = None
        self.pipeline: PlacePipeline | None = None
        self._decls: list[Any] = []
        self._token: Any = None
        self._publisher: Any = None
        self._pinger: WatchdogPinger | None = None

    # --- start-up -----------------------------------------------------------------------------
    def start(self) -> Daemon:
        cfg = self.config
        period = watchdog_period_s()
        if period is not None:  # the watchdog runs from the start: loading takes seconds
            self._pinger = WatchdogPinger(self.notifier, period, self.healthy).start()
        self.notifier.status("loading the model")
        model = load_model(cfg.model_path, FEATURE_VERSION)
        self.session = open_session(cfg.zenoh)
        if cfg.arm.driver != "none":
            a = cfg.arm
            self.arm = make_device(
                "arm",
                a.driver,
                session=self.session,
                prefix=cfg.zenoh.prefix,
                node=a.node,
                joint_state_timeout_s=a.joint_state_timeout_s,
                command_timeout_s=a.command_timeout_s,
                trajectory_margin_s=a.trajectory_margin_s,
                goal_tolerance_rad=a.goal_tolerance_rad,
                client_id=f"{cfg.zenoh.prefix}-daemon",
            )
            self.gripper = make_device(
                "gripper",
                a.driver,
                session=self.session,
                prefix=cfg.zenoh.prefix,
                node=a.node,
                command_timeout_s=a.gripper_timeout_s,
            )
        planner = make_planner(cfg.planning.planner, cfg)
        cache = PairCache(model, cfg.ranking.seed, cfg.ranking.cache_pairs)
        self.pipeline = PlacePipeline(cfg, cache, planner, self.arm, self.gripper)
        for pair in cfg.ranking.preload:
            self.notifier.status(f"scoring and verifying {pair}")
            self._heartbeat = time.monotonic()
            self.pipeline.preload(pair)
        self.worker = Worker(
            self.pipeline, cfg.service.queue_size, on_change=self.publish_status, on_reply=self._count_reply
        ).start()
        self._publisher = self.session.declare_publisher(self.keys.status)
        self._decls = [
            self.session.declare_queryable(self.keys.place, self._on_place),
            self.session.declare_subscriber(self.keys.stop, self._on_stop),
        ]
        self._token = self.session.liveliness().declare_token(self.keys.alive)
        self._state = "idle"
        self._heartbeat = time.monotonic()
        self.publish_status()
        text = f"serving {self.keys.place} on {', '.join(cfg.zenoh.listen) or 'no listen endpoint'}"
        log.info("placebot daemon ready: %s (config: %s)", text, cfg.source)
        self.notifier.ready(text)
        return self

    # --- Zenoh callbacks ----------------------------------------------------------------------
    def _send(self, query: Any, reply: dict[str, Any]) -> None:
        try:
            query.reply(self.keys.place, dumps(reply))
        except Exception:
            log.exception("could not send the reply to request %s", reply.get("request_id"))
        finally:
            query.drop()

    def _count_reply(self, job: Job | None, reply: dict) -> None:
        with self._status_lock:
            self._replies += 1

    def _on_place(self, query: Any) -> None:
        t_received = time.perf_counter()
        rid = None
        try:
            assert self.pipeline is not None and self.worker is not None
            payload = query.payload.to_bytes() if query.payload is not None else b""
            req = parse_place_request(payload, self.pipeline.limits)
            rid = req.request_id
            self.pipeline.admit(req)
            job = Job(req, respond=lambda reply, q=query: self._send(q, reply), t_received=t_received)
            self.worker.submit(job)
        except RequestError as exc:
            log.info("request %s refused: %s: %s", exc.request_id, exc.code, exc.message)
            self._send(query, error_reply(exc.code, exc.message, exc.request_id))
            self._count_reply(None, {})
            self.publish_status()
        except Exception as exc:  # never let a request go unanswered
            log.exception("request %s: unexpected error while queueing", rid)
            self._send(query, error_reply("internal", f"{type(exc).__name__}: {exc}", rid))
            self._count_reply(None, {})

    def _on_stop(self, sample: Any) -> None:
        reason = "stop on " + self.keys.stop
        log.warning("stop received on %s", self.keys.stop)
        try:
            if self.arm is not None:
                self.arm.stop(reason)
            if self.worker is not None:
                self.worker.stop(reason)
        except Exception:
            log.exception("stop handling failed")

    # --- status and health --------------------------------------------------------------------
    def status(self) -> dict[str, Any]:
        rid, stage, qlen = self.worker.snapshot() if self.worker is not None else (None, None, 0)
        arm = "none" if self.arm is None else ("alive" if self.arm.is_alive() else "lost")
        with self._status_lock:
            state = self._state if self._state != "idle" or rid is None else "working"
            served = self._replies
        return {
            "stamp_s": time.time(),
            "state": state,
            "stage": stage,
            "in_flight": rid,
            "queue_length": qlen,
            "queue_size": self.config.service.queue_size,
            "served": served,
            "arm": arm,
            "uptime_s": time.monotonic() - self._started,
        }

    def publish_status(self) -> None:
        if self._publisher is None:
            return
        try:
            self._publisher.put(dumps(self.status()))
        except Exception as exc:  # the session may be closing
            log.debug("status not published: %s", exc)

    def healthy(self) -> bool:
        """The main loop (or the start-up) turned within the last second or watchdog period."""
        return not self._closed and time.monotonic() - self._heartbeat < max(1.0, 10 * TICK_S)

    # --- the main loop and shutdown -----------------------------------------------------------
    def request_shutdown(self, reason: str) -> None:
        self._shutdown.request(reason)

    def run(self) -> int:
        """Serve until SIGTERM/SIGINT or :meth:`request_shutdown`; then shut down; 0."""
        self._shutdown.install_signal_handlers()
        last_status = 0.0
        while not self._shutdown.wait(TICK_S):
            self._heartbeat = time.monotonic()
            if self._heartbeat - last_status >= self.config.service.status_period_s:
                self.publish_status()
                last_status = self._heartbeat
        log.info("shutting down (%s)", self._shutdown.reason)
        self.close()
        return 0

    def close(self) -> None:
        if self._closed:
            return
        with self._status_lock:
            self._state = "stopping"
        self.notifier.stopping(f"stopping ({self._shutdown.reason or 'closed'})")
        self.publish_status()
        if self.arm is not None:
            self.arm.stop("daemon shutting down")
        if self._token is not None:
            self._token.undeclare()
        if self.worker is not None:
            self.worker.shutdown(self.config.service.shutdown_grace_s)
        self._closed = True
        if self._pinger is not None:
            self._pinger.stop()
        for d in self._decls:
            d.undeclare()
        for dev in (self.arm, self.gripper):
            if dev is not None:
                (dev.close if isinstance(dev, Arm) else dev.close_connection)()
        if self.session is not None:
            self.session.close()
        self.notifier.close()
        log.info("placebot daemon stopped")
