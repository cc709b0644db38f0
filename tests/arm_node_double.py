"""A test double of an arm node (the Viper s850 and its gripper are hardware we do not have):
it serves the arm keys of docs/protocol.md on a real Zenoh session, moving a simulated joint
vector along each accepted trajectory in real time (linear between waypoints)."""

from __future__ import annotations

import threading
import time

import numpy as np
import zenoh

from placebot.devices.arm import JointState
from placebot.devices.arm_protocol import (
    ArmKeys,
    decode_trajectory_request,
    encode_gripper_state,
    encode_joint_state,
    node_error,
)
from placebot.devices.errors import ArmProtocolError, TrajectoryFormatError
from placebot.devices.gripper import GripperState
from placebot.io.json_payload import dumps, loads

JOINTS = tuple(f"joint_{i}" for i in range(1, 7))


class ArmNodeDouble:
    def __init__(self, session, prefix: str, node: str = "arm", rate_hz: float = 200.0) -> None:
        self.keys = ArmKeys(prefix, node)
        self.session = session
        self.q = np.zeros(6)
        self.width_m = 0.05
        self.lock = threading.Lock()
        self.running: str | None = None
        self.stop_event = threading.Event()
        self.publish_state = threading.Event()
        self.publish_state.set()
        self.closed = threading.Event()
        self.stops_received = 0
        self.trajectories: list[str] = []
        self.end_offset_rad = 0.0  # a fault to inject: end this far off the last waypoint
        self.pub_state = session.declare_publisher(self.keys.joint_state)
        self.pub_status = session.declare_publisher(self.keys.trajectory_status)
        self.pub_gripper = session.declare_publisher(self.keys.gripper_state)
        self.decls = [
            session.declare_queryable(self.keys.trajectory, self._on_trajectory),
            session.declare_queryable(self.keys.gripper_command, self._on_gripper),
            session.declare_subscriber(self.keys.stop, self._on_stop),
        ]
        self.token = session.liveliness().declare_token(self.keys.alive)
        self.period_s = 1.0 / rate_hz
        self.thread = threading.Thread(target=self._publish_loop, daemon=True)
        self.thread.start()

    def _publish_loop(self) -> None:
        while not self.closed.wait(self.period_s):
            if self.publish_state.is_set():
                with self.lock:
                    st = JointState(
                        time.time(), JOINTS, self.q.copy(), np.zeros(6), self.running is not None, self.running
                    )
                self.pub_state.put(dumps(encode_joint_state(st)))
                self.pub_gripper.put(dumps(encode_gripper_state(GripperState(time.time(), self.width_m, False, False))))

    def _status(self, tid: str, state: str, progress: float = 0.0, message: str = "") -> None:
        try:
            self.pub_status.put(
                dumps(
                    {
                        "trajectory_id": tid,
                        "state": state,
                        "stamp_s": time.time(),
                        "progress": progress,
                        "message": message,
                    }
                )
            )
        except zenoh.ZError:  # the test closed the session while a motion thread still ran
            pass

    def _on_trajectory(self, query) -> None:
        try:
            tid, traj = decode_trajectory_request(query.payload.to_bytes())
        except (ArmProtocolError, TrajectoryFormatError) as exc:
            query.reply(self.keys.trajectory, dumps({"trajectory_id": None} | node_error("bad_trajectory", str(exc))))
            query.drop()
            return
        with self.lock:
            busy = self.running is not None
            off = float(np.max(np.abs(traj.position_rad[0] - self.q)))
            if not busy and off <= 1e-3:
                self.running = tid
                self.stop_event.clear()
        if busy:
            reply = {"trajectory_id": tid} | node_error("busy", "a trajectory is running")
        elif off > 1e-3:
            reply = {"trajectory_id": tid} | node_error("bad_trajectory", f"starts {off:.4f} rad from the joints")
        else:
            reply = {"trajectory_id": tid, "accepted": True}
            self.trajectories.append(tid)
        query.reply(self.keys.trajectory, dumps(reply))
        query.drop()
        if "accepted" in reply:
            self._status(tid, "accepted")
            threading.Thread(target=self._move, args=(tid, traj), daemon=True).start()

    def _move(self, tid, traj) -> None:
        t0 = time.monotonic()
        self._status(tid, "executing")
        t, Q = traj.time_from_start_s, traj.position_rad
        while True:
            if self.stop_event.is_set():
                with self.lock:
                    self.running = None
                self._status(tid, "stopped", message="stop received")
                return
            el = time.monotonic() - t0
            if el >= traj.duration_s:
                break
            q = np.array([np.interp(el, t, Q[:, j]) for j in range(Q.shape[1])])
            with self.lock:
                self.q = q
            time.sleep(0.002)
        with self.lock:
            self.q = Q[-1] + self.end_offset_rad
            self.running = None
        self._status(tid, "done", progress=1.0)

    def _on_stop(self, sample) -> None:
        self.stops_received += 1
        self.stop_event.set()

    def _on_gripper(self, query) -> None:
        cmd = loads(query.payload.to_bytes())
        w = cmd.get("width_m")
        self.width_m = (0.05 if w is None else w) if cmd["command"] == "open" else (w or 0.0)
        st = GripperState(time.time(), self.width_m, cmd["command"] == "close", False)
        query.reply(self.keys.gripper_command, dumps({"state": encode_gripper_state(st)}))
        query.drop()

    def drop_token(self) -> None:
        self.token.undeclare()
        self.token = None

    def close(self) -> None:
        self.closed.set()
        self.thread.join(timeout=1)
        if self.token is not None:
            self.token.undeclare()
        for d in self.decls:
            d.undeclare()
