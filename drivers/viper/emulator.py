"""An emulator of the SmartController end of the TCP protocol (drivers/viper/README.md): what
``placebot_server.v2`` does on the controller, over a kinematic model (:mod:`drivers.viper.emulator_model`)
with a command latency, a following error, the gripper on digital I/O, and faults to inject:

- :meth:`Emulator.drop_connection` (the socket closes), :meth:`Emulator.go_silent` (a cut
  cable: nothing in or out, the socket stays open);
- :meth:`Emulator.press_estop` / :meth:`Emulator.release_estop` / :meth:`Emulator.power_on`;
- :meth:`Emulator.hit_joint_limit` (the next moving tick faults on that joint);
- :meth:`Emulator.delay_frames` (late packets: outgoing frames held back) and
  :meth:`Emulator.lose_frames` (lost packets: outgoing frames skipped, their sequence numbers
  consumed, so the PC sees a gap).

It is not a mock of the driver: the PC node under test connects to it over TCP and runs
unchanged. Embed it (``Emulator(config).start()``, as the tests and benchmarks do) or run it as a
process: ``python -m drivers.viper.emulator --port 11050``.
"""

from __future__ import annotations

import argparse
import logging
import math
import socket
import threading
import time
from collections.abc import Callable

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from drivers.viper import wire
from drivers.viper.emulator_model import ArmModel, PlatesModel, Playback
from drivers.viper.gripper_config import GripperIOConfig
from placebot.motion.limits import JointLimits
from placebot.motion.robot_model import RobotModel

log = logging.getLogger(__name__)

READY_DEG = (0.0, -90.0, 180.0, 0.0, 90.0, 0.0)


class EmulatorConfig(BaseModel):
    """The emulated controller: where it listens, its periods [s], the command latency [s],
    the joints' lag (following error) [s], their start [deg], its joint limits (the URDF's by
    default, or narrower ones: ``lower_deg`` etc.), the stop's deceleration [deg/s^2] and the
    gripper's I/O."""

    model_config = ConfigDict(extra="forbid")

    host: str = "127.0.0.1"
    port: int = Field(default=11050, ge=0, le=65535)
    period_s: float = Field(default=0.008, gt=0, le=0.1)
    feedback_period_s: float = Field(default=0.008, gt=0, le=0.1)
    latency_s: float = Field(default=0.002, ge=0, le=1)
    lag_s: float = Field(default=0.004, ge=0, le=1)
    initial_deg: tuple[float, ...] = READY_DEG
    lower_deg: tuple[float, ...] | None = None
    upper_deg: tuple[float, ...] | None = None
    velocity_deg_s: tuple[float, ...] | None = None
    decel_deg_s2: tuple[float, ...] = (600.0, 600.0, 600.0, 900.0, 900.0, 1400.0)
    following_limit_deg: float = Field(default=5.0, gt=0)
    settle_deg: float = Field(default=0.01, gt=0)
    max_points: int = Field(default=60000, ge=2, le=65535)
    heartbeat_period_s: float = Field(default=0.02, gt=0)
    gripper: GripperIOConfig = GripperIOConfig()


def urdf_limits_deg() -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    lim: JointLimits = RobotModel().urdf_limits
    return (
        tuple(math.degrees(x) for x in lim.lower),
        tuple(math.degrees(x) for x in lim.upper),
        tuple(math.degrees(x) for x in lim.velocity),
    )


class Emulator:
    """The emulated controller (module doc). Thread-safe; :attr:`port` is the bound port."""

    def __init__(self, config: EmulatorConfig | None = None) -> None:
        self.config = c = config or EmulatorConfig()
        lo, hi, vel = urdf_limits_deg()
        self.lower_deg = np.array(c.lower_deg or lo)
        self.upper_deg = np.array(c.upper_deg or hi)
        self.velocity_deg_s = np.array(c.velocity_deg_s or vel)
        self.arm = ArmModel(np.array(c.initial_deg), c.lag_s, np.array(c.decel_deg_s2))
        g = c.gripper
        self.plates = PlatesModel(g.max_opening_m, g.open_time_s, g.close_time_s)
        self.outputs = 0  # bit i: output i+1
        self._set_output(g.open_output, True)
        self._lock = threading.RLock()
        self._closing = threading.Event()
        self._t0 = time.monotonic()
        self._server = socket.create_server((c.host, c.port))
        self.port = self._server.getsockname()[1]
        self._conn: socket.socket | None = None
        self._send_seq = 0
        self._pc_timeout_s = 0.25
        self._pc_rx = time.monotonic()
        self._pending: list[tuple[float, Callable[[], None]]] = []  # latency: (due monotonic, action)
        # the trajectory being loaded and the fault state
        self._loading: tuple[int, np.ndarray, np.ndarray, float] | None = None  # no, points, filled, period
        self.running: Playback | None = None
        self.power = True
        self.estop = False
        self.fault = wire.FAULT_NONE
        self._limit_joint: int | None = None
        self._stop_reason = 0
        # injected link faults
        self._silent_until = 0.0
        self._delay_until = 0.0
        self._delay_s = 0.0
        self._delayed: list[tuple[float, bytes]] = []
        self._lose = 0
        # records, for tests and benchmarks (monotonic times [s])
        self.stop_rx_s: list[float] = []
        self.halts: list[tuple[float, str]] = []
        self.errors_sent: list[tuple[int, str]] = []
        self.frames_rx: list[int] = []
        self.started: list[int] = []
        self._threads = [
            threading.Thread(target=self._accept_loop, name="emu-accept", daemon=True),
            threading.Thread(target=self._tick_loop, name="emu-tick", daemon=True),
        ]

    # --- life cycle -----------------------------------------------------------------------------
    def start(self) -> Emulator:
        for t in self._threads:
            t.start()
        log.info("controller emulator listening on %s:%d", self.config.host, self.port)
        return self

    def close(self) -> None:
        self._closing.set()
        self._server.close()
        self._drop()
        for t in self._threads:
            t.join(timeout=2.0)

    def now_s(self) -> float:
        """The controller's clock [s]."""
        return time.monotonic() - self._t0

    # --- fault injection -----------------------------------------------------------------------
    def drop_connection(self) -> None:
        """Close the PC's connection now (the controller halts, as eV+ does on a closed socket)."""
        self._drop()
        with self._lock:
            self._halt("the PC connection was dropped", wire.FAULT_PC_LINK)

    def go_silent(self, duration_s: float) -> None:
        """A cut cable for ``duration_s`` [s]: nothing is sent or read (the controller's own
        heartbeat watchdog halts the arm when the PC's heartbeats stop)."""
        with self._lock:
            self._silent_until = time.monotonic() + duration_s

    def press_estop(self) -> None:
        with self._lock:
            self.estop, self.power = True, False
            self._halt("e-stop", wire.FAULT_ESTOP, brake=True)

    def release_estop(self) -> None:
        """The operator pulls the button out; high power stays off until :meth:`power_on`."""
        with self._lock:
            self.estop = False
            if self.fault == wire.FAULT_ESTOP:
                self.fault = wire.FAULT_POWER_OFF

    def power_on(self) -> None:
        """The operator enables high power at the front panel (refused while the e-stop is in)."""
        with self._lock:
            if not self.estop:
                self.power = True
                if self.fault in (wire.FAULT_POWER_OFF, wire.FAULT_ESTOP):
                    self.fault = wire.FAULT_NONE

    def hit_joint_limit(self, joint: int) -> None:
        """Joint ``joint`` (1-6) reaches its hard limit at the next tick that moves the arm."""
        with self._lock:
            self._limit_joint = int(joint)

    def delay_frames(self, delay_s: float, duration_s: float) -> None:
        """Late packets: hold every outgoing frame back by ``delay_s`` [s] for ``duration_s`` [s]."""
        with self._lock:
            self._delay_s, self._delay_until = delay_s, time.monotonic() + duration_s

    def lose_frames(self, count: int) -> None:
        """Lost packets: the next ``count`` outgoing frames are never sent."""
        with self._lock:
            self._lose = int(count)

    def stick_plates(self, stuck: bool = True) -> None:
        """The plates do not move (no air, a jammed finger): gripper commands time out."""
        with self._lock:
            self.plates.stuck = bool(stuck)

    def set_object_width(self, width_m: float | None) -> None:
        """Put an object of ``width_m`` [m] between the plates (None: nothing)."""
        with self._lock:
            self.plates.object_width_m = width_m

    # --- state for tests ------------------------------------------------------------------------
    @property
    def q_deg(self) -> np.ndarray:
        with self._lock:
            return self.arm.q.copy()

    @property
    def connected(self) -> bool:
        return self._conn is not None

    # --- sending ----------------------------------------------------------------------------------
    def _send(self, msg_type: int, body: bytes = b"") -> None:
        with self._lock:
            conn = self._conn
            now = time.monotonic()
            if conn is None or now < self._silent_until:  # a cut cable: nothing is sent, nothing lost
                return
            self._send_seq += 1
            data = wire.encode_frame(msg_type, self._send_seq, body)
            if self._lose > 0:
                self._lose -= 1
                return
            if now < self._delay_until or self._delayed:
                self._delayed.append((now + self._delay_s, data))
                return
            try:
                conn.sendall(data)
            except OSError as exc:
                log.debug("send failed: %s", exc)

    def _flush_delayed(self, now: float) -> None:
        while self._delayed and self._delayed[0][0] <= now and self._conn is not None:
            _, data = self._delayed.pop(0)
            try:
                self._conn.sendall(data)
            except OSError:
                self._delayed.clear()

    def _send_error(self, exc: wire.WireError) -> None:
        log.warning("bad frame from the PC: %s", exc)
        self.errors_sent.append((exc.code, str(exc)))
        self._send(wire.MSG_ERROR, wire.error(exc.code, exc.seq, exc.msg_type, str(exc)))

    # --- connections ----------------------------------------------------------------------------
    def _accept_loop(self) -> None:
        while not self._closing.is_set():
            try:
                conn, addr = self._server.accept()
            except OSError:
                return
            conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            if self._conn is not None:  # one PC at a time: the newest wins, as after a reconnect
                self._drop()
            with self._lock:
                self._conn, self._send_seq = conn, 0
                self._pc_rx = time.monotonic()
                self._silent_until = 0.0
                self._delayed.clear()
            log.info("PC connected from %s:%d", *addr[:2])
            threading.Thread(target=self._read_loop, args=(conn,), name="emu-read", daemon=True).start()

    def _drop(self) -> None:
        with self._lock:
            conn, self._conn = self._conn, None
        if conn is not None:
            try:
                conn.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            conn.close()

    def _read_loop(self, conn: socket.socket) -> None:
        reader = wire.FrameReader(wire.PC_MESSAGES)
        while not self._closing.is_set():
            try:
                data = conn.recv(65536)
            except OSError:
                data = b""
            if not data:
                break
            if time.monotonic() < self._silent_until:
                continue
            reader.feed(data)
            while True:
                try:
                    frame = reader.next_frame()
                except wire.WireError as exc:
                    with self._lock:
                        self._pc_rx = time.monotonic()
                        self._send_error(exc)
                        if exc.code == wire.ERR_SEQUENCE:
                            self._halt(str(exc), wire.FAULT_SEQUENCE)
                        if exc.fatal:
                            self._halt(str(exc), wire.FAULT_PC_LINK)
                    if exc.fatal:
                        self._drop()
                        return
                    continue
                if frame is None:
                    break
                with self._lock:
                    self._pc_rx = time.monotonic()
                    self.frames_rx.append(frame.msg_type)
                    try:
                        self._handle(frame)
                    except wire.WireError as exc:
                        self._send_error(exc)
        with self._lock:
            if self._conn is conn:
                self._conn = None
                self._halt("the PC closed the connection", wire.FAULT_PC_LINK)
        conn.close()

    # --- the messages ---------------------------------------------------------------------------
    def _handle(self, f: wire.Frame) -> None:
        t = f.msg_type
        if t == wire.MSG_HELLO:
            version, timeout = wire.decode_hello(f)
            if version != wire.PROTOCOL_VERSION:
                raise wire.WireError(
                    wire.ERR_STATE, f"protocol version {version} is not {wire.PROTOCOL_VERSION}", f.seq, t
                )
            self._pc_timeout_s = timeout
            c = self.config
            info = wire.ControllerInfo(
                wire.PROTOCOL_VERSION,
                c.period_s,
                c.feedback_period_s,
                tuple(self.lower_deg),
                tuple(self.upper_deg),
                tuple(self.velocity_deg_s),
                c.max_points,
            )
            self._send(wire.MSG_HELLO_ACK, wire.hello_ack(info))
        elif t == wire.MSG_HEARTBEAT:
            wire.empty(f)
        elif t == wire.MSG_STOP:
            reason = wire.decode_stop(f)
            self.stop_rx_s.append(time.monotonic())
            self._send(wire.MSG_ACK, wire.ack(t, f.seq))
            self._later(lambda: self._stop(reason))
        elif t == wire.MSG_TRAJ_BEGIN:
            self._begin(f)
        elif t == wire.MSG_TRAJ_POINTS:
            self._points(f)
        elif t == wire.MSG_TRAJ_START:
            self._start(f)
        elif t == wire.MSG_SET_SIGNALS:
            for s in wire.decode_set_signals(f):
                if not 1 <= abs(s) <= 32:
                    raise wire.WireError(wire.ERR_STATE, f"signal {s} is not an output 1-32", f.seq, t)
            signals = wire.decode_set_signals(f)
            self._send(wire.MSG_ACK, wire.ack(t, f.seq))

            def apply() -> None:
                for s in signals:
                    self._set_output(abs(s), s > 0)

            self._later(apply)
        elif t == wire.MSG_RESET_FAULT:
            wire.empty(f)
            if self.fault not in (wire.FAULT_ESTOP, wire.FAULT_POWER_OFF):
                self.fault = wire.FAULT_NONE
            self._send(wire.MSG_ACK, wire.ack(t, f.seq))

    def _later(self, action: Callable[[], None]) -> None:
        self._pending.append((time.monotonic() + self.config.latency_s, action))

    def _begin(self, f: wire.Frame) -> None:
        no, n, period = wire.decode_traj_begin(f)
        if self.running is not None:
            raise wire.WireError(wire.ERR_STATE, f"trajectory {self.running.traj_no} is running", f.seq, f.msg_type)
        if not 1 <= n <= self.config.max_points:
            raise wire.WireError(
                wire.ERR_TRAJECTORY, f"{n} points: the buffer holds 1 to {self.config.max_points}", f.seq, f.msg_type
            )
        if abs(period - self.config.period_s) > 1e-6:
            raise wire.WireError(
                wire.ERR_TRAJECTORY, f"period {period} s is not the controller's {self.config.period_s} s", f.seq
            )
        self._loading = (no, np.zeros((n, wire.N_JOINTS)), np.zeros(n, bool), period)
        self._send(wire.MSG_ACK, wire.ack(f.msg_type, f.seq))

    def _points(self, f: wire.Frame) -> None:
        no, first, q = wire.decode_traj_points(f)
        ld = self._loading
        if ld is None or ld[0] != no:
            raise wire.WireError(wire.ERR_STATE, f"points for trajectory {no}, which was not begun", f.seq, f.msg_type)
        if first + len(q) > len(ld[1]):
            raise wire.WireError(
                wire.ERR_TRAJECTORY, f"points {first}..{first + len(q) - 1} beyond its {len(ld[1])}", f.seq
            )
        ld[1][first : first + len(q)] = q
        ld[2][first : first + len(q)] = True

    def _start(self, f: wire.Frame) -> None:
        no = wire.decode_traj_start(f)
        ld = self._loading
        if ld is None or ld[0] != no:
            raise wire.WireError(wire.ERR_STATE, f"trajectory {no} was not loaded", f.seq, f.msg_type)
        if not ld[2].all():
            raise wire.WireError(
                wire.ERR_STATE, f"trajectory {no} misses {int((~ld[2]).sum())} of its points", f.seq, f.msg_type
            )
        if self.estop or not self.power or self.fault != wire.FAULT_NONE:
            raise wire.WireError(
                wire.ERR_STATE, f"cannot start trajectory {no}: {wire.fault_text(self._fault_now())}", f.seq
            )
        off = float(np.max(np.abs(ld[1][0] - self.arm.q)))
        if off > 0.1:
            raise wire.WireError(
                wire.ERR_TRAJECTORY, f"trajectory {no} starts {off:.3f} deg from the joints (at most 0.1)", f.seq
            )
        self._loading = None
        self._send(wire.MSG_ACK, wire.ack(f.msg_type, f.seq))
        self._later(lambda: self._begin_playback(no, ld[1], ld[3]))

    def _begin_playback(self, no: int, points: np.ndarray, period: float) -> None:
        if self.fault != wire.FAULT_NONE or self.estop:
            return
        self.running = Playback(no, points, period)
        self.arm.start(self.running)
        self._stop_reason = 0
        self.started.append(no)
        self._send(wire.MSG_TRAJ_EVENT, wire.traj_event(no, wire.EVENT_STARTED, 0))

    def _fault_now(self) -> int:
        if self.estop:
            return wire.FAULT_ESTOP
        if not self.power:
            return wire.FAULT_POWER_OFF
        return self.fault

    def _stop(self, reason: int) -> None:
        self._stop_reason = reason
        self.arm.stop()

    def _halt(self, why: str, fault: int, brake: bool = False) -> None:
        """A fault: the running trajectory is aborted and the arm halts (brakes at once, or
        decelerates along the path); the fault latches until RESET_FAULT (or power on)."""
        if self.fault == wire.FAULT_NONE or fault == wire.FAULT_ESTOP:
            self.fault = fault
        self.halts.append((time.monotonic(), why))
        self._loading = None
        if self.running is not None:
            no, self.running = self.running.traj_no, None
            self._send(wire.MSG_TRAJ_EVENT, wire.traj_event(no, wire.EVENT_ABORTED, fault))
        if brake:
            self.arm.brake()
        else:  # decelerate along the path; the aborted trajectory is not reported again
            self.arm.stop()
        log.warning("controller halt: %s", why)

    def _set_output(self, n: int, on: bool) -> None:
        if on:
            self.outputs |= 1 << (n - 1)
        else:
            self.outputs &= ~(1 << (n - 1))

    def _output(self, n: int) -> bool:
        return bool(self.outputs >> (n - 1) & 1)

    # --- the controller's cycle ---------------------------------------------------------------
    def _tick_loop(self) -> None:
        """Every ``feedback_period_s``: apply the commands whose latency is over, step the
        model by the wall time that passed (a late tick steps further), send FEEDBACK."""
        c = self.config
        next_t = last = time.monotonic()
        next_beat = next_t
        while not self._closing.is_set():
            next_t += c.feedback_period_s  # a late tick is made up for, up to 5 periods
            next_t = max(next_t, time.monotonic() - 5 * c.feedback_period_s)
            now = time.monotonic()
            dt, last = min(1.0, max(1e-4, now - last)), now
            with self._lock:
                due = [a for t, a in self._pending if t <= now]
                self._pending = [(t, a) for t, a in self._pending if t > now]
                for a in due:
                    a()
                self._tick(dt, now)
                if self._conn is not None and now >= next_beat:
                    next_beat = now + c.heartbeat_period_s
                    self._send(wire.MSG_CTRL_HEARTBEAT)
                self._flush_delayed(now)
            self._closing.wait(max(0.0, next_t - time.monotonic()))

    def _tick(self, dt: float, now: float) -> None:
        arm, g = self.arm, self.config.gripper
        if self._conn is not None and self.running is not None and now - self._pc_rx > self._pc_timeout_s:
            self._halt(f"no frame from the PC for {now - self._pc_rx:.3f} s", wire.FAULT_PC_LINK)
        arm.step(dt)
        self.plates.step(dt, self._output(g.open_output), self._output(g.close_output))
        moving = bool(np.max(np.abs(arm.qd)) > 1e-3)
        if self._limit_joint is not None and moving:
            j, self._limit_joint = self._limit_joint, None
            self._halt(f"joint {j} hit its limit", wire.FAULT_JOINT_LIMIT | j, brake=True)
        outside = (arm.q < self.lower_deg - 1e-6) | (arm.q > self.upper_deg + 1e-6)
        if outside.any():
            j = int(np.flatnonzero(outside)[0]) + 1
            arm.q = np.clip(arm.q, self.lower_deg, self.upper_deg)
            self._halt(f"joint {j} hit its limit", wire.FAULT_JOINT_LIMIT | j, brake=True)
        if arm.following_error_deg > self.config.following_limit_deg and self.running is not None:
            self._halt(f"following error {arm.following_error_deg:.2f} deg", wire.FAULT_FOLLOWING, brake=True)
        p = self.running
        if p is not None:
            if p.ramp_per_s > 0 and p.rate <= 0 and not moving:
                self.running = None
                self._send(wire.MSG_TRAJ_EVENT, wire.traj_event(p.traj_no, wire.EVENT_STOPPED, self._stop_reason))
            elif p.tau_s >= p.duration_s and float(np.max(np.abs(arm.q - p.points_deg[-1]))) <= self.config.settle_deg:
                self.running = None
                arm.q = p.points_deg[-1].copy()  # in position (eV+ FINE): the servo holds the point
                arm.qd[:] = 0.0
                self._send(wire.MSG_TRAJ_EVENT, wire.traj_event(p.traj_no, wire.EVENT_DONE, 0))
        if self.running is None and arm.playback is not None and arm.playback.rate <= 0 and not moving:
            arm.playback = None
        if self._conn is not None:
            self._send(wire.MSG_FEEDBACK, wire.feedback(self._feedback(moving)))

    def _feedback(self, moving: bool) -> wire.Feedback:
        status = wire.STATUS_AUTO
        status |= wire.STATUS_POWER if self.power else 0
        status |= wire.STATUS_ESTOP if self.estop else 0
        status |= wire.STATUS_MOVING if (moving or self.running is not None) else 0
        fault = self._fault_now()
        status |= wire.STATUS_FAULT if fault else 0
        g = self.config.gripper
        inputs = 0
        if self.plates.fully_open:
            inputs |= g.input_bit(g.open_input)
        if self.plates.fully_closed:
            inputs |= g.input_bit(g.closed_input)
        p = self.running
        return wire.Feedback(
            self.now_s(),
            status,
            fault,
            p.traj_no if p else 0,
            p.index if p else 0,
            tuple(self.arm.q),
            tuple(self.arm.qd),
            inputs,
            self.outputs,
        )


CONTROL_COMMANDS: tuple[str, ...] = (
    "drop_connection",
    "go_silent",
    "press_estop",
    "release_estop",
    "power_on",
    "hit_joint_limit",
    "delay_frames",
    "lose_frames",
    "set_object_width",
    "stick_plates",
    "state",
)


def control(emu: Emulator, request: dict) -> dict:
    """One control request ``{"cmd": NAME, ...arguments}`` (the fault injections by name, and
    ``state``); the reply ``{"ok": true, ...}`` or ``{"ok": false, "error": ...}``."""
    cmd = request.get("cmd")
    if cmd not in CONTROL_COMMANDS:
        return {"ok": False, "error": f"unknown command {cmd!r}; valid: {', '.join(CONTROL_COMMANDS)}"}
    if cmd == "state":
        with emu._lock:
            return {
                "ok": True,
                "q_deg": emu.arm.q.tolist(),
                "qd_deg_s": emu.arm.qd.tolist(),
                "connected": emu.connected,
                "running": emu.running.traj_no if emu.running else None,
                "fault": emu._fault_now(),
                "stop_rx_s": list(emu.stop_rx_s),
                "halts": [[t, why] for t, why in emu.halts],
                "errors_sent": [[c, m] for c, m in emu.errors_sent],
                "started": list(emu.started),
                "outputs": emu.outputs,
                "width_m": emu.plates.width_m,
            }
    args = {k: v for k, v in request.items() if k != "cmd"}
    try:
        getattr(emu, cmd)(**args)
    except TypeError as exc:
        return {"ok": False, "error": f"{cmd}: {exc}"}
    return {"ok": True}


def serve_control(emu: Emulator, host: str, port: int) -> socket.socket:
    """A control port: newline-delimited JSON requests (:func:`control`), one reply line each."""
    import json

    server = socket.create_server((host, port))

    def client(conn: socket.socket) -> None:
        with conn, conn.makefile("rwb") as f:
            for line in f:
                try:
                    out = control(emu, json.loads(line))
                except (ValueError, AttributeError) as exc:
                    out = {"ok": False, "error": f"not a JSON object: {exc}"}
                f.write(json.dumps(out).encode() + b"\n")
                f.flush()

    def accept() -> None:
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            threading.Thread(target=client, args=(conn,), daemon=True).start()

    threading.Thread(target=accept, name="emu-control", daemon=True).start()
    return server


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m drivers.viper.emulator", description=__doc__.split("\n\n")[0])
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=11050, help="the controller's port (0: any free one)")
    ap.add_argument("--control-port", type=int, default=None, help="serve fault injection here (JSON lines)")
    ap.add_argument("--latency-s", type=float, default=0.002)
    ap.add_argument("--lag-s", type=float, default=0.004)
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    from placebot.io.shutdown import ShutdownRequest

    emu = Emulator(EmulatorConfig(host=args.host, port=args.port, latency_s=args.latency_s, lag_s=args.lag_s))
    ctl = serve_control(emu, args.host, args.control_port) if args.control_port is not None else None
    emu.start()
    print(f"emulator port {emu.port}" + (f" control {ctl.getsockname()[1]}" if ctl else ""), flush=True)
    stop = ShutdownRequest()
    stop.install_signal_handlers()
    while not stop.wait(0.2):
        pass
    if ctl is not None:
        ctl.close()
    emu.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
