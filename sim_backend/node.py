"""The simulated cell as a Zenoh arm node: the keys of docs/protocol.md under
``{prefix}/{node}`` (as the Viper s850 driver serves them), plus ``{prefix}/sim/ground_truth``.

- ``joint_state``: published at ``sim.joint_state_rate_hz`` (wall time), always; ``stamp_s``
  is sim time.
- ``trajectory``: a queryable; the request is parsed and checked in Zenoh's callback and
  answered at once (``accepted``, or an error with a node error code); then
  ``trajectory/status`` carries ``accepted``, ``executing`` (with ``progress``, at
  ``sim.status_rate_hz`` while moving) and one of ``done``, ``failed``, ``stopped``; every
  status carries ``seq``, counting up from 1.
- ``stop``: any put (whatever its payload) halts the running trajectory along its path.
- ``gripper/command``: a queryable answered when the plates stop; ``gripper/state`` published
  at ``sim.gripper_state_rate_hz``.
- ``alive``: the liveliness token, declared once the cell steps and joint state flows,
  undeclared first on shutdown.
- the dead-man's switch (:class:`placebot.devices.commander_watch.CommanderWatch`): once the
  daemon's token ``{prefix}/daemon/alive`` or heartbeat was seen, losing either stops the
  running trajectory along its path (it ends ``stopped``, the message says why).
- ``{prefix}/sim/ground_truth``: a queryable answered with the object's and the area's poses
  and the judgement of a released object (:meth:`sim_backend.cell.SimCell.ground_truth`).
- ``{prefix}/sim/hold``: a queryable (``{"grasp": NAME}``): the object is handed over into the
  still gripper in that grasp (:meth:`sim_backend.cell.SimCell.hold`), as an operator hands a
  real arm the object in the grasp a plan-only request chose; answered ``{"grasp", "width_m"}``
  or an error (``bad_request``, ``busy``).

Threads: one sim thread steps the cell, paced by :class:`sim_backend.pacing.Pacer`, and
publishes; Zenoh's callbacks parse requests and hand them to the cell under one lock; the
main thread (:meth:`SimNode.run`) waits for SIGTERM or SIGINT, then stops the arm,
undeclares the token, closes the session and returns 0. A malformed request gets an error
reply and never stops the node.
"""

from __future__ import annotations

import itertools
import logging
import threading
import time
from typing import Any

from placebot.devices.arm_protocol import (
    ArmKeys,
    encode_gripper_state,
    encode_joint_state,
    node_error,
)
from placebot.devices.commander_watch import CommanderWatch
from placebot.devices.node_requests import (
    parse_gripper_command,
    parse_hold_request,
    parse_trajectory_request,
    peek_trajectory_id,
)
from placebot.devices.node_serving import Every, query_payload, reply, stop_reason
from placebot.io.json_payload import dumps
from placebot.io.shutdown import ShutdownRequest
from placebot.service.config import ZenohSettings
from placebot.service.zenoh_session import open_session
from placebot.shapes.registry import get_shape
from sim_backend.calibration_board import held_shape
from sim_backend.cell import SimCell, TrajectoryEvent
from sim_backend.config import SimSetup
from sim_backend.errors import CommandError, SimError
from sim_backend.pacing import Pacer

log = logging.getLogger(__name__)

TICK_S = 0.1
STOP_WAIT_S = 2.0
"""On shutdown the arm has this long [s, wall] to come to rest before the node closes."""


def build_cell(setup: SimSetup) -> SimCell:
    """The cell of ``setup``: its object held over its configured area."""
    a = setup.area
    return SimCell(setup.sim, held_shape(setup.sim.object), get_shape(a.shape, "area"), a.T_base_area, area_name=a.name)


class SimNode:
    """The arm node of the simulated cell of ``setup``, on a Zenoh session with ``zenoh``'s
    endpoints. :meth:`start`, then :meth:`run` until a signal or :meth:`request_shutdown`."""

    def __init__(self, setup: SimSetup, zenoh: ZenohSettings) -> None:
        self.setup = setup
        self.zenoh = zenoh
        self.keys = ArmKeys(setup.prefix, setup.node)
        self._lock = threading.Lock()
        self._closing = threading.Event()
        self._shutdown = ShutdownRequest()
        self._exit_code = 0
        self._closed = False
        self._refusing = False  # set first on shutdown: no new motion is accepted
        self.cell: SimCell | None = None
        self.camera: Any = None
        self.final_picture: str | None = None
        """A PNG path: the scene is rendered there when the node shuts down."""
        self.session: Any = None
        self._pubs: dict[str, Any] = {}
        self._decls: list[Any] = []
        self._token: Any = None
        self._thread: threading.Thread | None = None
        self._gripper_query: Any = None
        self.watch: CommanderWatch | None = None
        self._status_seq = itertools.count(1)
        self._first_step = threading.Event()
        self.pacer = Pacer(setup.sim.realtime_factor)

    # --- start-up ---------------------------------------------------------------------------
    def start(self) -> SimNode:
        s = self.setup.sim
        self.cell = build_cell(self.setup)
        d = self.setup.daemon
        self.session = open_session(self.zenoh, d.security, self.setup.node, self.setup.node)
        k = self.keys
        self._pubs = {
            "joint_state": self.session.declare_publisher(k.joint_state),
            "status": self.session.declare_publisher(k.trajectory_status),
            "gripper": self.session.declare_publisher(k.gripper_state),
        }
        self._decls = [
            self.session.declare_queryable(k.trajectory, self._on_trajectory),
            self.session.declare_queryable(k.gripper_command, self._on_gripper),
            self.session.declare_queryable(k.sim_ground_truth, self._on_ground_truth),
            self.session.declare_queryable(k.sim_hold, self._on_hold),
            self.session.declare_subscriber(k.stop, self._on_stop),
        ]
        self._thread = threading.Thread(target=self._sim_loop, name="sim-cell", daemon=True)
        self._thread.start()
        self.watch = CommanderWatch(self.session, self.setup.prefix, self._halt)
        if not self._first_step.wait(10.0):
            raise SimError("the simulated cell did not step within 10 s")
        self._token = self.session.liveliness().declare_token(k.alive)
        self._start_camera()
        log.info(
            "simulated cell ready on %s: %s held over %s at %s, realtime factor %g, physics %g Hz",
            k.base,
            s.object,
            self.setup.area.name,
            self.setup.area.T_base_area[:3, 3].round(3).tolist(),
            s.realtime_factor,
            s.physics_rate_hz,
        )
        return self

    def _start_camera(self) -> None:
        """The simulated Bumblebee2 on the camera keys (``[camera.sim] enabled``)."""
        if not self.setup.camera.sim.enabled:
            return
        from sim_backend.camera_node import SimCameraNode
        from sim_backend.render_worker import RenderWorker

        assert self.cell is not None
        self.camera = SimCameraNode(
            self.session, self.setup.prefix, self.setup.camera, self.cell, self._lock, lambda: RenderWorker(self.setup)
        )

    # --- the sim thread -----------------------------------------------------------------------
    def _sim_loop(self) -> None:
        assert self.cell is not None
        cell, s = self.cell, self.setup.sim
        js_due, gr_due = Every(s.joint_state_rate_hz), Every(s.gripper_state_rate_hz)
        st_due = Every(s.status_rate_hz)
        try:
            while not self._closing.is_set():
                with self._lock:
                    ev = cell.step()
                    sim_s, active = cell.time_s, cell.active
                    joint = cell.joint_state()
                    grip = cell.gripper_state()
                    progress = cell.trajectory_progress()
                    gq = None
                    if ev.gripper_arrived and self._gripper_query is not None:
                        gq, self._gripper_query = self._gripper_query, None
                for e in ev.trajectory:
                    self._publish_status(e)
                now = time.monotonic()
                terminal = any(e.state != "executing" for e in ev.trajectory)
                if js_due.due(now) or terminal:
                    self._put("joint_state", encode_joint_state(joint))
                if gr_due.due(now) or ev.gripper_arrived:
                    self._put("gripper", encode_gripper_state(grip))
                if gq is not None:
                    self._reply(gq, self.keys.gripper_command, {"state": encode_gripper_state(grip)})
                if progress is not None and st_due.due(now):
                    self._put(
                        "status",
                        {"trajectory_id": progress[0], "state": "executing", "stamp_s": sim_s, "progress": progress[1]},
                    )
                self._first_step.set()
                wait = self.pacer.delay_s(sim_s, time.monotonic(), active)
                if wait > 0:
                    self._closing.wait(wait)
                else:  # flat out: let Zenoh's callbacks take the lock between steps
                    time.sleep(0)
        except Exception:
            log.exception("the simulated cell failed; the node shuts down")
            self._exit_code = 1
            self.request_shutdown("the simulated cell failed")

    def _put(self, which: str, payload: dict) -> None:
        if which == "status":  # the daemon counts a status only when its seq goes up
            payload["seq"] = next(self._status_seq)
        try:
            self._pubs[which].put(dumps(payload))
        except Exception as exc:  # the session may be closing
            log.debug("%s not published: %s", which, exc)

    def _publish_status(self, e: TrajectoryEvent) -> None:
        msg: dict[str, Any] = {
            "trajectory_id": e.trajectory_id,
            "state": e.state,
            "stamp_s": e.stamp_s,
            "progress": e.progress,
        }
        if e.message:
            msg["message"] = e.message
        self._put("status", msg)

    _reply = staticmethod(reply)

    # --- Zenoh callbacks ----------------------------------------------------------------------
    _payload = staticmethod(query_payload)

    def _on_trajectory(self, query: Any) -> None:
        key = self.keys.trajectory
        payload, tid = b"", None
        try:
            payload = self._payload(query)
            tid, traj = parse_trajectory_request(payload)
            assert self.cell is not None
            with self._lock:  # the status "accepted" goes out before the sim thread's "executing"
                if self._refusing:
                    raise CommandError("fault", "the node is shutting down")
                self.cell.start_trajectory(tid, traj)
                self._reply(query, key, {"trajectory_id": tid, "accepted": True})
                self._put(
                    "status", {"trajectory_id": tid, "state": "accepted", "stamp_s": self.cell.time_s, "progress": 0.0}
                )
            log.info("trajectory %s accepted: %d waypoints, %.3f s", tid, traj.num_waypoints, traj.duration_s)
        except CommandError as exc:
            tid = tid or peek_trajectory_id(payload)
            log.info("trajectory %s refused: %s: %s", tid, exc.code, exc.message)
            self._reply(query, key, {"trajectory_id": tid} | node_error(exc.code, exc.message))
        except Exception as exc:  # never let a request crash the node or go unanswered
            log.exception("trajectory request failed")
            self._reply(query, key, {"trajectory_id": tid} | node_error("fault", f"internal error: {exc}"))

    def _gripper_free(self) -> None:
        """Under the lock: refuse a gripper command or a hand-over while shutting down or while
        the plates move for an earlier command."""
        if self._refusing:
            raise CommandError("fault", "the node is shutting down")
        if self._gripper_query is not None:
            raise CommandError("busy", "the gripper is moving; wait for the reply to its command")

    def _answer(self, query: Any, key: str, what: str, handle: Any) -> None:
        """Run ``handle()``; a :class:`CommandError` becomes its node error reply, anything else a
        ``fault`` reply (logged): the request is answered and the node keeps serving."""
        try:
            handle()
        except CommandError as exc:
            log.info("%s refused: %s: %s", what, exc.code, exc.message)
            self._reply(query, key, node_error(exc.code, exc.message))
        except Exception as exc:
            log.exception("%s failed", what)
            self._reply(query, key, node_error("fault", f"internal error: {exc}"))

    def _on_gripper(self, query: Any) -> None:
        def handle() -> None:
            command, width = parse_gripper_command(self._payload(query))
            assert self.cell is not None
            with self._lock:
                self._gripper_free()
                self.cell.command_gripper(command, width)
                self._gripper_query = query  # answered by the sim thread when the plates stop
            log.info("gripper %s to %s", command, "the end" if width is None else f"{width:.4f} m")

        self._answer(query, self.keys.gripper_command, "gripper command", handle)

    def _on_ground_truth(self, query: Any) -> None:
        try:
            assert self.cell is not None
            with self._lock:
                truth = self.cell.ground_truth()
            self._reply(query, self.keys.sim_ground_truth, truth)
        except Exception:
            log.exception("ground truth failed")
            query.drop()

    def _on_hold(self, query: Any) -> None:
        def handle() -> None:
            name = parse_hold_request(self._payload(query))
            assert self.cell is not None
            with self._lock:
                self._gripper_free()
                g = self.cell.hold(name)
                grip = self.cell.gripper_state()
            self._put("gripper", encode_gripper_state(grip))  # the plates are on the object now
            self._reply(query, self.keys.sim_hold, {"grasp": g.name, "width_m": g.width_m})

        self._answer(query, self.keys.sim_hold, "hold", handle)

    def _halt(self, reason: str) -> None:
        """The dead-man's switch: the commander is gone; stop along the path."""
        assert self.cell is not None
        with self._lock:
            self.cell.stop(reason)

    def _on_stop(self, sample: Any) -> None:
        reason = stop_reason(sample, self.keys.stop)
        try:
            assert self.cell is not None
            with self._lock:
                self.cell.stop(reason)
            log.warning("stop: %s", reason)
        except Exception:
            log.exception("stop handling failed")

    # --- the main loop and shutdown -------------------------------------------------------------
    def request_shutdown(self, reason: str) -> None:
        self._shutdown.request(reason)

    def run(self) -> int:
        """Serve until SIGTERM/SIGINT or :meth:`request_shutdown`; then shut down; the exit code."""
        self._shutdown.install_signal_handlers()
        while not self._shutdown.wait(TICK_S):
            pass
        log.info("shutting down (%s)", self._shutdown.reason)
        self.close()
        return self._exit_code

    def close(self) -> None:
        """Stop the arm, undeclare the token, end the sim thread, close the session."""
        if self._closed:
            return
        self._closed = True
        with self._lock:
            self._refusing = True
        cell = self.cell
        thread_alive = self._thread is not None and self._thread.is_alive()
        if cell is not None and thread_alive:
            with self._lock:
                cell.stop("the node is shutting down")
            deadline = time.monotonic() + STOP_WAIT_S
            while time.monotonic() < deadline and self._thread.is_alive():  # type: ignore[union-attr]
                with self._lock:
                    if not cell.moving:
                        break
                time.sleep(0.005)
        if self._token is not None:
            self._token.undeclare()
            self._token = None
        if self.camera is not None:
            self.camera.close()
        if self.watch is not None:
            self.watch.close()
        self._closing.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        with self._lock:
            gq, self._gripper_query = self._gripper_query, None
        if gq is not None:
            self._reply(
                gq, self.keys.gripper_command, node_error("fault", "the node shut down before the plates stopped")
            )
        for d in self._decls + list(self._pubs.values()):
            try:
                d.undeclare()
            except Exception as exc:
                log.debug("undeclare: %s", exc)
        if self.session is not None:
            self.session.close()
        if cell is not None:
            if self.final_picture is not None:
                from sim_backend.render import save_picture

                try:
                    log.info("final scene: %s", save_picture(cell, self.final_picture))
                except Exception as exc:  # a picture must not turn a clean shutdown into a crash
                    log.error("could not save the final scene to %s: %s", self.final_picture, exc)
            cell.close()
        log.info("simulated cell stopped")
