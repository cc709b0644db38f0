"""The Viper s850 arm node: the keys of docs/protocol.md under ``{prefix}/{node}``, served
from the SmartController over the TCP link of drivers/viper/README.md.

- ``joint_state``: published on every FEEDBACK frame (the eV+ program sends one every 8 ms:
  125 Hz), ``stamp_s`` on the controller's clock; nothing while the link is down.
- ``trajectory``: parsed and checked in Zenoh's callback (the shared parser and checks of
  :mod:`placebot.devices.node_requests` and :mod:`placebot.devices.trajectory_check`, against
  the controller's limits narrowed by the URDF's), resampled at the controller's period
  (:func:`drivers.viper.streaming.resample`), streamed as TRAJ_BEGIN, TRAJ_POINTS and
  TRAJ_START, and answered at once; ``trajectory/status`` carries ``accepted``, ``executing``
  (progress from FEEDBACK's point index, at ``status_rate_hz``) and ``done`` / ``stopped`` /
  ``failed`` from the controller's TRAJ_EVENT.
- ``stop``: any put sends STOP at once (the controller decelerates along the path).
- ``gripper/command`` and ``gripper/state``: the valve's SIGNAL outputs and the plates'
  sensor inputs (:mod:`drivers.viper.gripper_io`).
- ``alive``: declared once HELLO_ACK came (the link is up) and held while it stays up.

Halts: a lost link (the socket closed, nothing from the controller for ``link_timeout_s``)
undeclares the token first (the daemon answers ``arm_lost``), closes the socket (the eV+
program halts on it, and on the PC's silence after ``controller_heartbeat_timeout_s``), fails
the running trajectory and reconnects every ``reconnect_period_s``. The daemon's liveliness
token ``{prefix}/daemon/alive`` going away, or its heartbeat stopping (the dead-man's switch,
:class:`placebot.devices.commander_watch.CommanderWatch`), sends STOP: the trajectory ends
``stopped``. A controller fault (e-stop, a joint limit, a following error) ends it
``failed`` with the fault's text; a bad frame from the controller (malformed, unknown type, a
sequence gap: lost frames) sends STOP and fails it. Nothing moves again until a new request.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from drivers.node_settings import NodeZenoh, open_session
from drivers.viper import wire
from drivers.viper.config import ViperConfig
from drivers.viper.gripper_io import GripperIO
from drivers.viper.link import ControllerLink, LinkError
from drivers.viper.streaming import narrow_limits, resample
from placebot.devices.arm import JointState
from placebot.devices.arm_protocol import ArmKeys, encode_gripper_state, encode_joint_state, node_error
from placebot.devices.commander_watch import CommanderWatch
from placebot.devices.errors import CommandError
from placebot.devices.node_requests import parse_gripper_command, parse_trajectory_request, peek_trajectory_id
from placebot.devices.node_serving import Every, dumps, query_payload, reply, stop_reason
from placebot.devices.trajectory import JointTrajectory
from placebot.devices.trajectory_check import check_trajectory
from placebot.io.shutdown import ShutdownRequest
from placebot.motion.limits import VIPER_S850_JOINT_NAMES, JointLimits
from placebot.motion.robot_model import RobotModel

log = logging.getLogger(__name__)

LOST_STATUS_DELAY_S = 0.5
"""After a lost link the token goes first; the trajectory's ``failed`` follows this late [s]
(from a thread of its own), so that the daemon sees the lost arm (``arm_lost``) first."""
SOFT_FAULTS = frozenset({wire.FAULT_FOLLOWING, wire.FAULT_PC_LINK, wire.FAULT_SEQUENCE, wire.FAULT_UNDERRUN})


@dataclass
class _Active:
    """The trajectory on the controller: the client's id, the controller's number, its points."""

    tid: str
    traj_no: int
    n_points: int
    started: bool = False
    stop_reason: str = ""
    ended: bool = False
    progress: float = 0.0


class ViperNode:
    """The arm node (module doc): :meth:`start`, then :meth:`run` until SIGTERM/SIGINT."""

    def __init__(self, config: ViperConfig, zenoh_settings: NodeZenoh) -> None:
        self.config = config
        self.zenoh = zenoh_settings
        self.keys = ArmKeys(zenoh_settings.prefix, config.node)
        self.commander_key = f"{zenoh_settings.prefix}/daemon/alive"
        self.urdf_limits: JointLimits = RobotModel(config.urdf).urdf_limits if config.urdf else RobotModel().urdf_limits
        self.limits: JointLimits | None = None
        self._lock = threading.RLock()
        self._shutdown = ShutdownRequest()
        self._closing = threading.Event()
        self._refusing = False
        self.session: Any = None
        self._pubs: dict[str, Any] = {}
        self._watch: Any = None
        self._decls: list[Any] = []
        self._token: Any = None
        self.link: ControllerLink | None = None
        self.info: wire.ControllerInfo | None = None
        self._fb: wire.Feedback | None = None
        self._active: _Active | None = None
        self._traj_no = 0
        self.gripper = GripperIO(config.gripper)
        self._gripper_query: Any = None
        self._status_due = Every(config.status_rate_hz)
        self._gripper_due = Every(config.gripper_state_rate_hz)
        self._connector = threading.Thread(target=self._connect_loop, name="viper-connect", daemon=True)
        self._link_up = threading.Event()

    # --- start-up and the link ------------------------------------------------------------------
    def start(self) -> ViperNode:
        k = self.keys
        self.session = open_session(self.zenoh)
        self._pubs = {
            "joint_state": self.session.declare_publisher(k.joint_state),
            "status": self.session.declare_publisher(k.trajectory_status),
            "gripper": self.session.declare_publisher(k.gripper_state),
        }
        self._decls = [
            self.session.declare_queryable(k.trajectory, self._on_trajectory),
            self.session.declare_queryable(k.gripper_command, self._on_gripper),
            self.session.declare_subscriber(k.stop, self._on_stop),
        ]
        self._watch = CommanderWatch(self.session, self.zenoh.prefix, self._on_commander_lost)
        self._connector.start()
        return self

    def wait_link(self, timeout_s: float) -> bool:
        return self._link_up.wait(timeout_s)

    def _connect_loop(self) -> None:
        c = self.config
        warned = False
        while not self._closing.is_set():
            if self.link is None or not self.link.up:
                link = ControllerLink(
                    c.controller_host,
                    c.controller_port,
                    self._on_frame,
                    self._on_bad_frame,
                    self._on_link_lost,
                    connect_timeout_s=c.connect_timeout_s,
                    link_timeout_s=c.link_timeout_s,
                    heartbeat_period_s=c.heartbeat_period_s,
                    controller_heartbeat_timeout_s=c.controller_heartbeat_timeout_s,
                )
                try:
                    info = link.connect()
                except LinkError as exc:
                    if not warned:
                        log.error("%s; retrying every %.1f s", exc, c.reconnect_period_s)
                        warned = True
                else:
                    warned = False
                    self._linked(link, info)
            self._closing.wait(c.reconnect_period_s)

    def _linked(self, link: ControllerLink, info: wire.ControllerInfo) -> None:
        limits = narrow_limits(self.urdf_limits, info.lower_deg, info.upper_deg, info.velocity_deg_s)
        with self._lock:
            self.link, self.info, self.limits, self._fb = link, info, limits, None
        deadline = time.monotonic() + 1.0  # the first FEEDBACK, so that joint state flows first
        while self._fb is None and time.monotonic() < deadline and link.up:
            time.sleep(0.002)
        if not link.up or self._fb is None:
            link.lose("no FEEDBACK within 1 s of HELLO_ACK")
            return
        with self._lock:
            if self._token is None and not self._refusing:
                self._token = self.session.liveliness().declare_token(self.keys.alive)
        self._link_up.set()
        log.info(
            "Viper s850 node ready on %s: controller %s:%d, period %.0f ms, speed scale %g",
            self.keys.base,
            link.host,
            link.port,
            info.period_s * 1000,
            self.config.speed_scale,
        )

    def _on_link_lost(self, reason: str) -> None:
        with self._lock:
            self._link_up.clear()
            token, self._token = self._token, None
            active, self._active = self._active, None
            self._fb = None
            gq, self._gripper_query = self._gripper_query, None
            self.gripper.pending = None
        if token is not None:
            token.undeclare()
        if active is not None and not active.ended:
            threading.Timer(
                LOST_STATUS_DELAY_S, self._status, (active.tid, "failed", f"the controller link was lost: {reason}")
            ).start()
        if gq is not None:
            reply(gq, self.keys.gripper_command, node_error("fault", f"the controller link was lost: {reason}"))

    # --- frames from the controller ---------------------------------------------------------------
    def _on_frame(self, f: wire.Frame) -> None:
        t = f.msg_type
        if t == wire.MSG_FEEDBACK:
            self._on_feedback(wire.decode_feedback(f))
        elif t == wire.MSG_TRAJ_EVENT:
            self._on_event(*wire.decode_traj_event(f))
        elif t == wire.MSG_ERROR:
            code, seq, mtype, text = wire.decode_error(f)
            name = wire.MESSAGE_NAMES.get(mtype, f"0x{mtype:02x}")
            log.error("the controller refused frame %d (%s): %s: %s", seq, name, wire.ERROR_NAMES.get(code, code), text)
            if mtype in (wire.MSG_TRAJ_BEGIN, wire.MSG_TRAJ_POINTS, wire.MSG_TRAJ_START) or code == wire.ERR_SEQUENCE:
                self._fail_active(f"the controller refused {name}: {text}")
        elif t in (wire.MSG_ACK, wire.MSG_CTRL_HEARTBEAT):
            if t == wire.MSG_ACK:
                wire.decode_ack(f)
            else:
                wire.empty(f)
        elif t == wire.MSG_HELLO_ACK:
            log.warning("an unexpected HELLO_ACK (frame %d) ignored", f.seq)

    def _on_bad_frame(self, exc: wire.WireError) -> None:
        """A bad frame from the controller: nothing in it is acted on; motion is stopped."""
        log.error("bad frame from the controller (%s): %s", exc.name, exc)
        self._send_stop(wire.STOP_LINK)
        self._fail_active(f"bad frame from the controller ({exc.name}): {exc}")

    def _on_feedback(self, fb: wire.Feedback) -> None:
        now = time.monotonic()
        with self._lock:
            self._fb = fb
            a = self._active
            state = JointState(
                stamp_s=fb.time_s,
                joint_names=VIPER_S850_JOINT_NAMES,
                position_rad=np.radians(fb.q_deg),
                velocity_rad_s=np.radians(fb.qd_deg_s),
                moving=a is not None,
                trajectory_id=a.tid if a is not None else None,
            )
            done, failure = self.gripper.update(fb.inputs, fb.time_s)
            gq = None
            if done is not None or failure is not None:
                gq, self._gripper_query = self._gripper_query, None
            grip = self.gripper.state()
            progress, tid = None, None
            if a is not None and a.started and a.traj_no == fb.traj_no:
                a.progress = min(1.0, fb.point / max(1, a.n_points - 1))
                progress, tid = (a.progress, a.tid) if self._status_due.due(now) else (None, None)
        self._put("joint_state", encode_joint_state(state))
        if progress is not None and tid is not None:
            self._status(tid, "executing", progress=progress)
        if done is not None or failure is not None or self._gripper_due.due(now):
            self._put("gripper", encode_gripper_state(grip))
        if gq is not None:
            payload = {"state": encode_gripper_state(grip)} if done is not None else node_error("fault", str(failure))
            reply(gq, self.keys.gripper_command, payload)

    def _on_event(self, traj_no: int, event: int, fault: int) -> None:
        with self._lock:
            a = self._active
            if a is None or a.traj_no != traj_no or a.ended:
                return
            if event == wire.EVENT_STARTED:
                a.started = True
            else:
                a.ended = True
                self._active = None
        if event == wire.EVENT_STARTED:
            self._status(a.tid, "executing", progress=0.0)
        elif event == wire.EVENT_DONE:
            self._status(a.tid, "done", progress=1.0)
            log.info("trajectory %s done", a.tid)
        elif event == wire.EVENT_STOPPED:
            self._status(a.tid, "stopped", a.stop_reason or "stopped by the controller", progress=a.progress)
            log.info("trajectory %s stopped: %s", a.tid, a.stop_reason)
        else:
            msg = f"the controller aborted the trajectory: {wire.fault_text(fault)}"
            self._status(a.tid, "failed", msg, progress=a.progress)
            log.error("trajectory %s failed: %s", a.tid, msg)

    def _fail_active(self, message: str) -> None:
        with self._lock:
            a, self._active = self._active, None
        if a is not None and not a.ended:
            a.ended = True
            self._status(a.tid, "failed", message)
            log.error("trajectory %s failed: %s", a.tid, message)

    # --- publishing -------------------------------------------------------------------------------
    def _put(self, which: str, payload: dict) -> None:
        try:
            self._pubs[which].put(dumps(payload))
        except Exception as exc:  # the session may be closing
            log.debug("%s not published: %s", which, exc)

    def _status(self, tid: str, state: str, message: str = "", progress: float | None = None) -> None:
        fb = self._fb
        msg: dict[str, Any] = {"trajectory_id": tid, "state": state, "stamp_s": fb.time_s if fb else 0.0}
        if progress is not None:
            msg["progress"] = progress
        if message:
            msg["message"] = message
        self._put("status", msg)

    def _send_stop(self, reason: int) -> None:
        link = self.link
        if link is not None and link.up:
            try:
                link.send(wire.MSG_STOP, wire.stop(reason))
            except LinkError as exc:
                log.error("stop not sent: %s", exc)

    # --- requests ---------------------------------------------------------------------------------
    def _motion_allowed(self) -> tuple[wire.Feedback, ControllerLink, JointLimits]:
        """Under the lock: the latest feedback, the link and the limits, or :class:`CommandError`."""
        if self._refusing:
            raise CommandError("fault", "the node is shutting down")
        link, fb, limits = self.link, self._fb, self.limits
        if link is None or not link.up or fb is None or limits is None:
            raise CommandError("fault", "the controller link is down; the node is reconnecting")
        if fb.status & wire.STATUS_ESTOP:
            raise CommandError("fault", "the controller reports: the emergency stop is pressed")
        if not fb.status & wire.STATUS_POWER:
            raise CommandError("fault", "the controller reports: high power is off (enable it at the front panel)")
        if self.config.require_commander and not self._watch.commander_present():
            raise CommandError("fault", f"no commander: the daemon's liveliness token {self.commander_key} is absent")
        return fb, link, limits

    def _on_trajectory(self, query: Any) -> None:
        key = self.keys.trajectory
        payload, tid = b"", None
        try:
            payload = query_payload(query)
            tid, traj = parse_trajectory_request(payload)
            with self._lock:
                fb, link, limits = self._motion_allowed()
                if self._active is not None:
                    raise CommandError("busy", f"trajectory {self._active.tid!r} is running; send a stop first")
                check_trajectory(traj, limits, np.radians(fb.q_deg))
                self._traj_no += 1
                a = _Active(tid, self._traj_no, 0)
                a.n_points = self._stream(link, a.traj_no, traj, fb)
                self._active = a
                reply(query, key, {"trajectory_id": tid, "accepted": True})
                self._status(tid, "accepted", progress=0.0)
            log.info(
                "trajectory %s accepted: %d waypoints, %.3f s, %d points",
                tid,
                traj.num_waypoints,
                traj.duration_s,
                a.n_points,
            )
        except CommandError as exc:
            tid = tid or peek_trajectory_id(payload)
            log.info("trajectory %s refused: %s: %s", tid, exc.code, exc.message)
            reply(query, key, {"trajectory_id": tid} | node_error(exc.code, exc.message))
        except Exception as exc:  # never let a request crash the node or go unanswered
            log.exception("trajectory request failed")
            reply(query, key, {"trajectory_id": tid} | node_error("fault", f"internal error: {exc}"))

    def _stream(self, link: ControllerLink, traj_no: int, traj: JointTrajectory, fb: wire.Feedback) -> int:
        """Send the trajectory to the controller; the number of its points."""
        assert self.info is not None
        # speed_scale < 1 plays the trajectory slower along the same path: sampled every
        # period x scale of its time, played one point per period
        pts = np.degrees(resample(traj, self.info.period_s * self.config.speed_scale))
        if len(pts) > self.info.max_points:
            raise CommandError(
                "bad_trajectory",
                f"the trajectory needs {len(pts)} points at {self.info.period_s * 1000:.0f} ms; the controller "
                f"holds {self.info.max_points} ({self.info.max_points * self.info.period_s:.0f} s)",
            )
        try:
            if fb.fault in SOFT_FAULTS or fb.fault & wire.FAULT_JOINT_LIMIT:
                log.info("clearing the controller's latched fault (%s) for a new request", wire.fault_text(fb.fault))
                link.send(wire.MSG_RESET_FAULT)
            link.send(wire.MSG_TRAJ_BEGIN, wire.traj_begin(traj_no, len(pts), self.info.period_s))
            for i in range(0, len(pts), wire.MAX_POINTS_PER_FRAME):
                link.send(wire.MSG_TRAJ_POINTS, wire.traj_points(traj_no, i, pts[i : i + wire.MAX_POINTS_PER_FRAME]))
            link.send(wire.MSG_TRAJ_START, wire.traj_start(traj_no))
        except LinkError as exc:
            raise CommandError("fault", f"the controller link failed: {exc}") from exc
        return len(pts)

    def _on_stop(self, sample: Any) -> None:
        reason = stop_reason(sample, self.keys.stop)
        self._send_stop(wire.STOP_REQUESTED)
        with self._lock:
            if self._active is not None and not self._active.stop_reason:
                self._active.stop_reason = reason
        log.warning("stop: %s", reason)

    def _on_commander_lost(self, reason: str) -> None:
        """The dead-man's switch (:class:`placebot.devices.commander_watch.CommanderWatch`):
        the daemon's token went away or its heartbeat stopped; STOP at once."""
        self._send_stop(wire.STOP_COMMANDER_LOST)
        with self._lock:
            a = self._active
            if a is not None and not a.stop_reason:
                a.stop_reason = f"dead-man's switch: {reason}"
        log.warning("dead-man's switch: %s; halting", reason)

    def _on_gripper(self, query: Any) -> None:
        key = self.keys.gripper_command
        try:
            command, width = parse_gripper_command(query_payload(query))
            with self._lock:
                fb, link, _ = self._motion_allowed()
                signals = self.gripper.signals_for(command, width, fb.time_s)
                self._gripper_query = query  # answered from FEEDBACK when the sensors say so
                try:
                    link.send(wire.MSG_SET_SIGNALS, wire.set_signals(signals))
                except LinkError as exc:
                    self._gripper_query, self.gripper.pending = None, None
                    raise CommandError("fault", f"the controller link failed: {exc}") from exc
            log.info("gripper %s: SIGNAL %s", command, ", ".join(str(s) for s in signals))
        except CommandError as exc:
            log.info("gripper command refused: %s: %s", exc.code, exc.message)
            reply(query, key, node_error(exc.code, exc.message))
        except Exception as exc:
            log.exception("gripper command failed")
            reply(query, key, node_error("fault", f"internal error: {exc}"))

    # --- the main loop and shutdown ----------------------------------------------------------------
    def request_shutdown(self, reason: str) -> None:
        self._shutdown.request(reason)

    def run(self) -> int:
        self._shutdown.install_signal_handlers()
        while not self._shutdown.wait(0.1):
            pass
        log.info("shutting down (%s)", self._shutdown.reason)
        self.close()
        return 0

    def close(self) -> None:
        """Stop the arm and wait for it to rest, undeclare the token, close the link and the session."""
        with self._lock:
            if self._closing.is_set():
                return
            self._refusing = True
            if self._active is not None and not self._active.stop_reason:
                self._active.stop_reason = "the node is shutting down"
        self._send_stop(wire.STOP_SHUTDOWN)
        deadline = time.monotonic() + self.config.stop_wait_s
        while time.monotonic() < deadline:
            with self._lock:
                fb, active = self._fb, self._active
            if active is None and (fb is None or not fb.status & wire.STATUS_MOVING):
                break
            time.sleep(0.005)
        self._closing.set()
        with self._lock:
            token, self._token = self._token, None
            gq, self._gripper_query = self._gripper_query, None
        if token is not None:
            token.undeclare()
        if gq is not None:
            reply(gq, self.keys.gripper_command, node_error("fault", "the node shut down before the plates stopped"))
        if self.link is not None:
            self.link.close()
        self._connector.join(timeout=2.0)
        if self._watch is not None:
            self._watch.close()
        for d in self._decls + list(self._pubs.values()):
            try:
                d.undeclare()
            except Exception as exc:
                log.debug("undeclare: %s", exc)
        if self.session is not None:
            self.session.close()
        log.info("Viper s850 node stopped")
