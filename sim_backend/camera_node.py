"""The simulated Bumblebee2 as a Zenoh camera node, beside the simulated arm node.

Keys (docs/protocol.md, "The camera node"), under ``{prefix}/{camera}``:

- ``capture``: a queryable; each query is answered with a frame rendered after it arrived;
- ``stereo``: frames published at ``[camera.sim] stream_rate_hz`` (0.1 Hz by default, the
  first one period after the start: a frame takes about a second of one core to render);
- ``alive``: the liveliness token;
- ``{prefix}/sim/camera/ground_truth``: the last frame's depth, segmentation and poses
  (:mod:`sim_backend.camera_truth`).

Rendering never holds up the physics: a replica of the cell lives in a child process
(:mod:`sim_backend.render_worker`, started with the node, niced); for each frame the arm's
joints and the object's and area's poses are copied from the stepping cell under its lock
(microseconds) and sent there. Queries that arrive while a frame renders are answered by the
next one. Stream frames are rendered only while someone subscribes to ``stereo``.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from placebot.calibration.held_board import BoardMount
from placebot.devices.camera_protocol import CameraKeys, encode_capture_error, encode_stereo_frame
from placebot.perception.config import CameraConfig
from placebot.physics._pybullet import pb
from sim_backend.calibration_board import board_albedo, is_board
from sim_backend.camera_truth import encode_truth
from sim_backend.cell import SimCell
from sim_backend.stereo_camera import SimStereoCapture

log = logging.getLogger(__name__)


def scene_state(cell: SimCell) -> dict[str, Any]:
    """What a render needs from the stepping cell (call under its lock): every robot joint's
    position [rad], the object's and the area's base poses."""
    cid = cell.client_id
    n = pb.getNumJoints(cell.robot, physicsClientId=cid)
    joints = [pb.getJointState(cell.robot, j, physicsClientId=cid)[0] for j in range(n)]
    poses = {
        name: pb.getBasePositionAndOrientation(uid, physicsClientId=cid)
        for name, uid in (("object", cell.object_body.uid), ("area", cell.area_body.uid))
    }
    return {"joints": joints, "poses": poses, "time_s": cell.time_s, "T_base_object": cell.T_base_object()}


def apply_state(replica: SimCell, state: dict[str, Any]) -> None:
    cid = replica.client_id
    for j, q in enumerate(state["joints"]):
        pb.resetJointState(replica.robot, j, q, 0.0, physicsClientId=cid)
    for name, uid in (("object", replica.object_body.uid), ("area", replica.area_body.uid)):
        pos, quat = state["poses"][name]
        pb.resetBasePositionAndOrientation(uid, pos, quat, physicsClientId=cid)


def painted_bodies(cell: SimCell) -> dict[int, Callable[[np.ndarray, np.ndarray], np.ndarray]]:
    """Bodies with an albedo of their own: the calibration board when the cell holds it."""
    if not is_board(cell.obj.name):
        return {}
    body = cell.object_body
    return {body.uid: board_albedo(BoardMount(), body.T_model_inertial)}


def labels(cell: SimCell) -> dict[str, str]:
    return {
        str(cell.table.uid): "table",
        str(cell.floor_uid): "floor",
        str(cell.area_body.uid): "area",
        str(cell.object_body.uid): "object",
        str(cell.robot): "robot",
    }


class SimCameraNode:
    """Serves the camera keys on ``session`` for ``cell`` (stepped by another thread that holds
    ``lock``); ``make_worker()`` starts the renderer (:class:`~sim_backend.render_worker.RenderWorker`)."""

    def __init__(
        self,
        session: Any,
        prefix: str,
        config: CameraConfig,
        cell: SimCell,
        lock: threading.Lock,
        make_worker: Callable[[], Any],
    ) -> None:
        self.cfg = config
        self.keys = CameraKeys(prefix=prefix, camera=config.node)
        self.session, self.cell, self.lock = session, cell, lock
        self._make_worker = make_worker
        self.worker: Any = None  # started on the camera's thread
        self._pending: list[Any] = []
        self._plock = threading.Lock()
        self._wake = threading.Event()
        self._closing = threading.Event()
        self._seq = 0
        self._truth: bytes | None = None
        self.frames = 0
        self._pub = session.declare_publisher(self.keys.stereo)
        self._decls = [
            session.declare_queryable(self.keys.capture, self._on_capture),
            session.declare_queryable(self.keys.sim_ground_truth, self._on_truth),
        ]
        self._thread = threading.Thread(target=self._loop, name="sim-camera", daemon=True)
        self._thread.start()
        self._token = session.liveliness().declare_token(self.keys.alive)
        log.info(
            "simulated camera on %s: %dx%d, f %.1f px, baseline %.3f m, stream %g Hz",
            self.keys.base,
            config.width_px,
            config.height_px,
            config.fx_px,
            config.baseline_m,
            config.sim.stream_rate_hz,
        )

    # --- Zenoh callbacks --------------------------------------------------------------------
    def _on_capture(self, query: Any) -> None:
        with self._plock:
            if self._closing.is_set():
                self._error(query, "fault", "the camera is shutting down")
                return
            self._pending.append(query)
        self._wake.set()

    def _on_truth(self, query: Any) -> None:
        try:
            if self._truth is None:
                query.reply_err(encode_capture_error("fault", "no frame has been rendered yet"))
            else:
                query.reply(self.keys.sim_ground_truth, self._truth)
        except Exception as exc:
            log.error("camera ground truth reply failed: %s", exc)
        finally:
            query.drop()

    def _error(self, query: Any, code: str, message: str) -> None:
        try:
            query.reply_err(encode_capture_error(code, message))
        except Exception as exc:
            log.debug("capture error reply failed: %s", exc)
        finally:
            query.drop()

    # --- the camera thread ------------------------------------------------------------------
    def render(self) -> tuple[SimStereoCapture, dict[str, Any]]:
        """Render one frame of the cell as it is now (any thread but the stepping one)."""
        if self.worker is None:
            self.worker = self._make_worker()
        with self.lock:
            state = scene_state(self.cell)
        cap: SimStereoCapture = self.worker.render(state, self._seq)
        self._seq += 1
        truth = {
            "seq": cap.frame.seq,
            "stamp_s": cap.frame.stamp_s,
            "T_base_camera": self.cfg.pose().tolist(),
            "T_base_area": self.cell.T_base_area.tolist(),
            "T_base_object": np.asarray(state["T_base_object"]).tolist(),
            "area": self.cell.area_name,
            "object": self.cell.obj.name,
            "labels": self.worker.labels,
            "render_s": cap.render_s,
        }
        return cap, truth

    def _loop(self) -> None:
        try:  # start the renderer now, so that the first capture does not wait for it
            self.worker = self._make_worker()
        except Exception:
            log.exception("the camera's renderer did not start; it is tried again on the first capture")
        rate = self.cfg.sim.stream_rate_hz
        period = 1.0 / rate if rate > 0 else None
        next_pub = time.monotonic() + (period or 0.0)
        while not self._closing.is_set():
            timeout = None if period is None else max(0.0, next_pub - time.monotonic())
            self._wake.wait(timeout)
            self._wake.clear()
            if self._closing.is_set():
                break
            with self._plock:
                queries, self._pending = self._pending, []
            stream = period is not None and time.monotonic() >= next_pub
            if stream and not queries and not self._pub.matching_status.matching:
                next_pub = time.monotonic() + period  # type: ignore[operator]
                continue  # nobody listens: render nothing
            if not queries and not stream:
                continue
            try:
                cap, truth = self.render()
                payload = encode_stereo_frame(cap.frame)
                self._truth = encode_truth(truth, cap.depth_m, cap.uid)
                self.frames += 1
            except Exception as exc:
                log.exception("the simulated camera failed to render")
                for q in queries:
                    self._error(q, "fault", f"render failed: {exc}")
                continue
            for q in queries:
                try:
                    q.reply(self.keys.capture, payload)
                except Exception as exc:
                    log.error("capture reply failed: %s", exc)
                finally:
                    q.drop()
            if stream:
                next_pub = max(next_pub + period, time.monotonic())  # type: ignore[operator]
                try:
                    self._pub.put(payload)
                except Exception as exc:
                    log.debug("frame not published: %s", exc)

    def close(self) -> None:
        """Undeclare the token, answer waiting captures ``fault``, end the thread."""
        if self._token is not None:
            self._token.undeclare()
            self._token = None
        with self._plock:
            self._closing.set()
            queries, self._pending = self._pending, []
        self._wake.set()
        if self.worker is not None:
            self.worker.close()  # a frame being rendered is dropped: the thread returns at once
        self._thread.join(timeout=10.0)
        for q in queries:
            self._error(q, "fault", "the camera shut down before the frame")
        for d in self._decls + [self._pub]:
            try:
                d.undeclare()
            except Exception as exc:
                log.debug("undeclare: %s", exc)
