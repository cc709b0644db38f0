"""The PC end of the TCP link to the eV+ server program (drivers/viper/README.md).

:class:`ControllerLink` connects, says HELLO and reads the controller's limits from its
HELLO_ACK, then runs two threads: a reader that cuts the stream into frames and hands each to
``on_frame`` (a bad frame from the controller goes to ``on_bad_frame``), and a keeper that sends
a HEARTBEAT every ``heartbeat_period_s`` [s] and declares the link lost when nothing came from
the controller for ``link_timeout_s`` [s] (the controller sends FEEDBACK every 8 ms and a
heartbeat every 20 ms). A lost link (silence, a closed socket, an unframeable stream) closes
the socket, which the eV+ program takes as "halt", and calls ``on_lost(reason)`` once.
"""

from __future__ import annotations

import logging
import socket
import threading
import time
from collections.abc import Callable

from drivers.viper import wire

log = logging.getLogger(__name__)


class LinkError(ConnectionError):
    """The controller cannot be reached, or did not answer HELLO as the protocol says."""


class ControllerLink:
    """One connection to the controller at ``host``:``port`` (module doc)."""

    def __init__(
        self,
        host: str,
        port: int,
        on_frame: Callable[[wire.Frame], None],
        on_bad_frame: Callable[[wire.WireError], None],
        on_lost: Callable[[str], None],
        connect_timeout_s: float = 2.0,
        link_timeout_s: float = 0.1,
        heartbeat_period_s: float = 0.02,
        controller_heartbeat_timeout_s: float = 0.1,
    ) -> None:
        self.host, self.port = host, port
        self._on_frame, self._on_bad, self._on_lost = on_frame, on_bad_frame, on_lost
        self._connect_timeout_s = connect_timeout_s
        self._link_timeout_s = link_timeout_s
        self._heartbeat_period_s = heartbeat_period_s
        self._ctrl_timeout_s = controller_heartbeat_timeout_s
        self._sock: socket.socket | None = None
        self._send_lock = threading.Lock()
        self._seq = 0
        self._rx_s = 0.0
        self._lost = threading.Event()
        self._threads: list[threading.Thread] = []
        self.info: wire.ControllerInfo | None = None

    @property
    def up(self) -> bool:
        return self._sock is not None and not self._lost.is_set()

    def connect(self) -> wire.ControllerInfo:
        """Connect, HELLO, wait for HELLO_ACK; raises :class:`LinkError`."""
        try:
            sock = socket.create_connection((self.host, self.port), timeout=self._connect_timeout_s)
        except OSError as exc:
            raise LinkError(f"cannot connect to the controller at {self.host}:{self.port}: {exc}") from exc
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._sock, self._seq = sock, 0
        reader = wire.FrameReader(wire.CONTROLLER_MESSAGES)
        self.send(wire.MSG_HELLO, wire.hello(self._ctrl_timeout_s))
        deadline = time.monotonic() + self._connect_timeout_s
        info = None
        try:
            while info is None:
                sock.settimeout(max(0.01, deadline - time.monotonic()))
                data = sock.recv(65536)
                if not data:
                    raise LinkError(f"the controller at {self.host}:{self.port} closed the connection after HELLO")
                reader.feed(data)
                while info is None and (f := reader.next_frame()) is not None:
                    if f.msg_type == wire.MSG_HELLO_ACK:
                        info = wire.decode_hello_ack(f)
                    elif f.msg_type == wire.MSG_ERROR:
                        raise LinkError(f"the controller refused HELLO: {wire.decode_error(f)[3]}")
        except (OSError, wire.WireError) as exc:
            sock.close()
            self._sock = None
            raise LinkError(f"no HELLO_ACK from the controller at {self.host}:{self.port}: {exc}") from exc
        if info.version != wire.PROTOCOL_VERSION:
            sock.close()
            self._sock = None
            raise LinkError(f"the controller speaks protocol {info.version}; this node speaks {wire.PROTOCOL_VERSION}")
        sock.settimeout(None)
        self.info = info
        self._rx_s = time.monotonic()
        self._threads = [
            threading.Thread(target=self._read_loop, args=(sock, reader), name="viper-read", daemon=True),
            threading.Thread(target=self._keep_loop, name="viper-keep", daemon=True),
        ]
        for t in self._threads:
            t.start()
        log.info("connected to the controller at %s:%d (protocol %d)", self.host, self.port, info.version)
        return info

    def send(self, msg_type: int, body: bytes = b"") -> int:
        """Send one frame; its sequence number. A failed send loses the link."""
        with self._send_lock:
            sock = self._sock
            if sock is None:
                raise LinkError("the controller link is down")
            self._seq += 1
            try:
                sock.sendall(wire.encode_frame(msg_type, self._seq, body))
            except OSError as exc:
                threading.Thread(target=self.lose, args=(f"sending to the controller failed: {exc}",)).start()
                raise LinkError(f"sending to the controller failed: {exc}") from exc
            return self._seq

    def lose(self, reason: str) -> None:
        """Close the link (the controller halts on a closed socket) and report it once."""
        if self._lost.is_set():
            return
        self._lost.set()
        sock, self._sock = self._sock, None
        if sock is not None:
            try:
                sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            sock.close()
        log.error("controller link lost: %s", reason)
        self._on_lost(reason)

    def close(self) -> None:
        """Close without reporting a loss (shutdown)."""
        self._lost.set()
        sock, self._sock = self._sock, None
        if sock is not None:
            try:
                sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            sock.close()
        for t in self._threads:
            if t is not threading.current_thread():
                t.join(timeout=1.0)

    def _read_loop(self, sock: socket.socket, reader: wire.FrameReader) -> None:
        while not self._lost.is_set():
            try:
                data = sock.recv(65536)
            except OSError as exc:
                self.lose(f"reading from the controller failed: {exc}")
                return
            if not data:
                self.lose("the controller closed the connection")
                return
            self._rx_s = time.monotonic()
            reader.feed(data)
            while True:
                try:
                    f = reader.next_frame()
                except wire.WireError as exc:
                    if exc.fatal:
                        self.lose(f"unframeable stream from the controller: {exc}")
                        return
                    self._on_bad(exc)
                    continue
                if f is None:
                    break
                try:
                    self._on_frame(f)
                except wire.WireError as exc:
                    self._on_bad(exc)
                except Exception:
                    log.exception("handling the controller's %s frame failed", f.name)

    def _keep_loop(self) -> None:
        period = self._heartbeat_period_s
        while not self._lost.wait(min(period, self._link_timeout_s / 4)):
            silent = time.monotonic() - self._rx_s
            if silent > self._link_timeout_s:
                self.lose(
                    f"nothing from the controller for {silent * 1000:.0f} ms (limit {self._link_timeout_s * 1000:.0f} ms)"
                )
                return
            try:
                self.send(wire.MSG_HEARTBEAT)
            except LinkError:
                return
