"""The Bumblebee2 camera node on the camera keys of placebot.devices.camera_protocol (as the
simulated camera serves them): ``{prefix}/{camera}/stereo`` at ``stream_rate_hz``,
``{prefix}/{camera}/capture`` (one frame captured after the query arrived), and the liveliness
token ``{prefix}/{camera}/alive`` while it streams. Frames are the raw (unrectified) pair,
``rectified: false``, rgb8 for a colour sensor and mono8 for a mono one.

One thread grabs frames from the source, de-interleaves and debayers them
(:func:`drivers.bumblebee2.images.pair_images`), publishes on the schedule and answers the
waiting captures; SIGTERM stops transmission and frees the camera (:meth:`FrameSource.close`).
"""

from __future__ import annotations

import logging
import threading
import time
from typing import Any

from drivers.bumblebee2.config import Bumblebee2Config
from drivers.bumblebee2.images import pair_images
from drivers.bumblebee2.source import CaptureError, FrameSource
from drivers.node_settings import NodeZenoh, open_session
from placebot.devices.camera import StereoIntrinsics
from placebot.devices.camera_protocol import CameraKeys, encode_capture_error, encode_frame, make_header
from placebot.io.shutdown import ShutdownRequest

log = logging.getLogger(__name__)


class Bumblebee2Node:
    """The camera node (module doc) over ``source``: :meth:`start`, then :meth:`run`."""

    def __init__(self, config: Bumblebee2Config, zenoh_settings: NodeZenoh, source: FrameSource) -> None:
        self.config = config
        self.zenoh = zenoh_settings
        self.source = source
        self.keys = CameraKeys(prefix=zenoh_settings.prefix, camera=config.camera)
        self.intrinsics = StereoIntrinsics(config.fx, config.fy, config.cx, config.cy, config.baseline_m)
        self._shutdown = ShutdownRequest()
        self._closing = threading.Event()
        self._lock = threading.Lock()
        self._waiting: list[Any] = []
        self._seq = 0
        self._exit_code = 0
        self.session: Any = None
        self._pub: Any = None
        self._decls: list[Any] = []
        self._token: Any = None
        self._thread = threading.Thread(target=self._loop, name="bumblebee2", daemon=True)

    def start(self) -> Bumblebee2Node:
        """Open the source (raises ``CameraNotFoundError``), then the session, then stream."""
        self.source.open()
        self.session = open_session(self.zenoh)
        self._pub = self.session.declare_publisher(self.keys.stereo)
        self._decls = [self.session.declare_queryable(self.keys.capture, self._on_capture)]
        self._thread.start()
        self._token = self.session.liveliness().declare_token(self.keys.alive)
        log.info(
            "Bumblebee2 node ready on %s, %s at %g Hz", self.keys.base, self.config.source, self.config.stream_rate_hz
        )
        return self

    def _on_capture(self, query: Any) -> None:
        with self._lock:
            self._waiting.append(query)  # answered with the next frame grabbed

    def _frame_payload(self, raw) -> bytes:
        info = self.source.info
        left, right = pair_images(raw.data, info.width, info.height, info.tile, info.first)
        header = make_header(
            left, right, stamp_s=raw.stamp_s, seq=self._seq, intrinsics=self.intrinsics, rectified=False
        )
        self._seq += 1
        return encode_frame(header, left, right)

    def _loop(self) -> None:
        period = 1.0 / self.config.stream_rate_hz
        next_pub = time.monotonic()
        try:
            while not self._closing.is_set():
                raw = self.source.grab(self.config.capture_timeout_s)
                with self._lock:
                    waiting, self._waiting = self._waiting, []
                now = time.monotonic()
                publish = now >= next_pub
                if not (publish or waiting):
                    continue
                payload = self._frame_payload(raw)
                if publish:
                    next_pub = max(next_pub + period, now)
                    self._pub.put(payload)
                for q in waiting:
                    try:
                        q.reply(self.keys.capture, payload)
                    finally:
                        q.drop()
        except CaptureError as exc:
            log.error("capture failed: %s; the node shuts down", exc)
            self._fail_waiting(str(exc))
            self._exit_code = 1
            self._shutdown.request("capture failed")
        except Exception:
            log.exception("the camera node failed")
            self._exit_code = 1
            self._shutdown.request("camera node failed")

    def _fail_waiting(self, message: str) -> None:
        with self._lock:
            waiting, self._waiting = self._waiting, []
        for q in waiting:
            try:
                q.reply_err(encode_capture_error("fault", message))
            finally:
                q.drop()

    def request_shutdown(self, reason: str) -> None:
        self._shutdown.request(reason)

    def run(self) -> int:
        self._shutdown.install_signal_handlers()
        while not self._shutdown.wait(0.1):
            pass
        log.info("shutting down (%s)", self._shutdown.reason)
        self.close()
        return self._exit_code

    def close(self) -> None:
        """Undeclare the token, end the thread, stop transmission and free the camera."""
        if self._closing.is_set():
            return
        if self._token is not None:
            self._token.undeclare()
        self._closing.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)
        self._fail_waiting("the camera node is shutting down")
        for d in self._decls + ([self._pub] if self._pub is not None else []):
            try:
                d.undeclare()
            except Exception as exc:
                log.debug("undeclare: %s", exc)
        if self.session is not None:
            self.session.close()
        self.source.close()
        log.info("Bumblebee2 node stopped")
