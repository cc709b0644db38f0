"""The place-request daemon: a Zenoh node with the queryable ``{prefix}/place``, the status
publisher ``{prefix}/status``, the stop subscriber ``{prefix}/stop`` and the liveliness token
``{prefix}/daemon/alive``; one worker thread serves the requests (:mod:`placebot.service.worker`).

Threads: Zenoh's callbacks parse and validate a request and queue it (or answer it at once
with an error); the worker runs the pipeline; the main thread (:meth:`Daemon.run`) turns a
loop that publishes the status every ``service.status_period_s``, feeds the systemd watchdog
through its heartbeat and waits for SIGTERM or SIGINT. Shutdown: STOPPING=1, the arm is
stopped, waiting requests are answered ``shutting_down``, the one in flight gets
``service.shutdown_grace_s``, then the token, the queryable and the session are closed.
A thread of its own puts the heartbeat ``{prefix}/daemon/heartbeat`` every 50 ms: with the
token, the arm node's dead-man's switch (:mod:`placebot.devices.commander_watch`).
"""

from __future__ import annotations

import logging
import threading
import time
from pathlib import Path
from typing import Any

from placebot.devices.arm import Arm
from placebot.devices.commander_watch import Heartbeat
from placebot.devices.gripper import Gripper
from placebot.devices.joint_trust import JointTrust
from placebot.devices.registry import make_device
from placebot.features import FEATURE_VERSION
from placebot.io.json_payload import dumps
from placebot.io.shutdown import ShutdownRequest
from placebot.learning.model import load_model
from placebot.security.config import DAEMON_IDENTITY
from placebot.security.log_limit import LogLimiter
from placebot.security.rate_limit import RateLimiter
from placebot.security.zenoh_security import check_listen, request_identity
from placebot.service.config import DaemonConfig
from placebot.service.errors import RequestError
from placebot.service.job import Job
from placebot.service.keys import ServiceKeys
from placebot.service.pair_cache import PairCache
from placebot.service.pipeline import PlacePipeline
from placebot.service.planner_registry import make_planner
from placebot.service.protocol import error_reply, parse_place_request
from placebot.service.sd_notify import Notifier, WatchdogPinger, watchdog_period_s
from placebot.service.stages.perceive import PerceptionSetup
from placebot.service.worker import Worker
from placebot.service.zenoh_session import open_session
from placebot.shapes.registry import AREA_NAMES

log = logging.getLogger(__name__)

TICK_S = 0.1
WORKER_STALL_S = 120.0
"""A request whose stage has not changed for this long [s] counts as a hung worker."""


def arm_trust() -> JointTrust:
    """The plausibility checks of the Viper s850's joint states (its URDF limits)."""
    from placebot.motion.robot_model import RobotModel

    lim = RobotModel().limits
    return JointTrust(tuple(lim.names), lim.lower, lim.upper, lim.velocity)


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
        self._heartbeat_pub: Heartbeat | None = None
        sec = config.security
        self._rate = RateLimiter(sec.rate_limit_per_s, sec.rate_burst)
        self._logs = LogLimiter()

    # --- start-up -----------------------------------------------------------------------------
    def _perception(self) -> PerceptionSetup:
        """The camera ([camera] driver) and the perception settings; the areas with
        ``pose_source = "camera"`` have their models sampled now."""
        from placebot.perception.models import default_model
        from placebot.perception.stereo import read_calibration

        cfg = self.config
        camera = None
        if cfg.camera.driver != "none":
            camera = make_device(
                "camera", cfg.camera.driver, session=self.session, prefix=cfg.zenoh.prefix, node=cfg.camera.node
            )
        calibration = None
        if cfg.camera.calibration:
            path = Path(cfg.camera.calibration)
            calibration = read_calibration(path if path.is_absolute() or cfg.base_dir is None else cfg.base_dir / path)
        for a in cfg.areas:
            if a.pose_source == "camera" and a.shape in AREA_NAMES:
                self.notifier.status(f"sampling the model of {a.name}")
                default_model(a.shape, cfg.perception.model_points, cfg.perception.seed)
        return PerceptionSetup(camera, cfg.camera, cfg.perception, calibration)

    def start(self) -> Daemon:
        cfg = self.config
        period = watchdog_period_s()
        if period is not None:  # the watchdog runs from the start: loading takes seconds
            self._pinger = WatchdogPinger(self.notifier, period, self.healthy).start()
        exposed = check_listen(cfg.zenoh.listen, cfg.security)  # refuses unless allow_insecure
        if exposed:
            log.warning(
                "security.allow_insecure: listening on %s without TLS and access control; anyone who reaches "
                "these endpoints can move the arm",
                exposed,
            )
        self.notifier.status("loading the model")
        model = load_model(cfg.model_path, FEATURE_VERSION)
        self.session = open_session(cfg.zenoh, cfg.security, DAEMON_IDENTITY, cfg.arm.node)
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
                trust=arm_trust(),
            )
            self.gripper = make_device(
                "gripper",
                a.driver,
                session=self.session,
                prefix=cfg.zenoh.prefix,
                node=a.node,
                command_timeout_s=a.gripper_timeout_s,
            )
        planner = make_planner(cfg.planning.planner, cfg.place_config)
        cache = PairCache(model, cfg.ranking.seed, cfg.ranking.cache_pairs)
        self.pipeline = PlacePipeline(cfg, cache, planner, self.arm, self.gripper, perception=self._perception())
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
            self.session.declare_queryable(f"{self.keys.place}/by/*", self._on_place),
            self.session.declare_subscriber(self.keys.stop, self._on_stop),
        ]
        self._token = self.session.liveliness().declare_token(self.keys.alive)
        self._heartbeat_pub = Heartbeat(self.session, cfg.zenoh.prefix).start()  # the arm's dead-man's switch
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
            query.reply(query.key_expr, dumps(reply))
        except Exception:
            log.exception("could not send the reply to request %s", reply.get("request_id"))
        finally:
            query.drop()

    def _count_reply(self, job: Job | None, reply: dict) -> None:
        with self._status_lock:
            self._replies += 1

    def _client_of(self, query: Any) -> tuple[str | None, str]:
        """(the identity the request's key names, the rate-limit key: that identity, else the
        querier's Zenoh session id, else ``anonymous``)."""
        identity = request_identity(str(query.key_expr), self.config.zenoh.prefix)
        if identity is not None:
            return identity, identity
        info = query.source_info
        return None, str(info.source_id.zid) if info is not None and info.source_id is not None else "anonymous"

    def check_allowed(self, identity: str | None, execute: bool, rid: str | None, what: str = "execute") -> None:
        """With security enforced, only ``security.execute_clients`` asking on their own key may
        execute (or recover); ``RequestError`` ``forbidden`` otherwise."""
        sec = self.config.security
        if not (sec.enforced and execute) or identity in sec.execute_clients:
            return
        who = "an unnamed client" if identity is None else f"client {identity!r}"
        raise RequestError(
            "forbidden",
            f"{who} may not {what}: only {list(sec.execute_clients)} may, each on its own key "
            f"{self.keys.place}/by/NAME (security.execute_clients)",
            rid,
        )

    def _on_place(self, query: Any) -> None:
        t_received = time.perf_counter()
        rid = None
        try:
            assert self.pipeline is not None and self.worker is not None
            identity, client = self._client_of(query)
            if not self._rate.allow(client):
                raise RequestError(
                    "rate_limited",
                    f"client {client} sent more than {self.config.security.rate_burst} requests at once or "
                    f"{self.config.security.rate_limit_per_s:g} per second; try again later",
                )
            payload = query.payload.to_bytes() if query.payload is not None else b""
            req = parse_place_request(payload, self.pipeline.limits)
            rid = req.request_id
            self.check_allowed(identity, req.execute, rid)
            self.pipeline.admit(req)
            job = Job(req, respond=lambda reply, q=query: self._send(q, reply), t_received=t_received)
            self.worker.submit(job)
        except RequestError as exc:
            self._logs.log(
                log, logging.INFO, exc.code, "request %s refused: %s: %s", exc.request_id, exc.code, exc.message[:200]
            )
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
        """The main loop (or the start-up) turned within the last second, and the worker is
        alive and its request in flight (if any) reached a new stage within ``WORKER_STALL_S``."""
        if self._closed or time.monotonic() - self._heartbeat >= max(1.0, 10 * TICK_S):
            return False
        return self.worker is None or not self.worker.stalled(WORKER_STALL_S)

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
        if self._heartbeat_pub is not None:
            self._heartbeat_pub.close()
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
