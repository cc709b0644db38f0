"""The client of an arm node over Zenoh (keys and payloads: :mod:`placebot.devices.arm_protocol`).

It keeps the latest joint state, the status of every trajectory it sent and the node's
liveliness, from subscriptions that run on Zenoh's threads; :meth:`ZenohArm.execute` blocks
the calling thread until the trajectory ends, watching the node all along: a vanished
liveliness token or joint state that stops coming is ``ArmLostError`` (and a stop is sent,
in case the node still listens), a trajectory that overruns its duration by
``trajectory_margin_s`` is stopped and fails.

Trust (docs/protocol.md "Trust"): a trajectory status counts only when it carries the id this
client issued (``{client_id}-{random nonce}-{n}``, a fresh nonce per client) and a ``seq``
higher than the last one counted; with a :class:`~placebot.devices.joint_trust.JointTrust`
every joint state must be plausible (finite, within the limits, continuous, time going
forward), else it is dropped and the arm is untrusted for ``trust.hold_s``: a motion is then
stopped and ends :class:`ArmUntrustedError`, as does reading the joints. A ``done`` whose next
joint state is still moving, or not at the goal, stops the arm too. Who may publish on the
arm's keys at all is Zenoh's access control (:mod:`placebot.security.zenoh_security`).
"""

from __future__ import annotations

import itertools
import logging
import secrets
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import zenoh

from placebot.devices.arm import TERMINAL_STATES, Arm, JointState, TrajectoryOutcome
from placebot.devices.arm_protocol import (
    ArmKeys,
    decode_joint_state,
    decode_trajectory_reply,
    decode_trajectory_status,
    encode_trajectory_request,
)
from placebot.devices.errors import (
    ArmLostError,
    ArmProtocolError,
    ArmUntrustedError,
    DeviceError,
    ExecutionError,
    StoppedError,
)
from placebot.devices.joint_trust import JointTrust
from placebot.devices.registry import register_device
from placebot.devices.trajectory import JointTrajectory
from placebot.io.json_payload import dumps

log = logging.getLogger(__name__)

POLL_S = 0.005


def check_timeouts(owner: str, **values: float) -> None:
    """Raise ``DeviceError`` unless every value is a positive finite number of seconds."""
    for name, v in values.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v <= 0:
            raise DeviceError(f"{owner}.{name} must be a positive number of seconds, got {v!r}")


@register_device("arm", "zenoh")
class ZenohArm(Arm):
    """An arm node's client on an open Zenoh ``session``.

    ``joint_state_timeout_s`` [s]: joint state older than this is a lost arm.
    ``command_timeout_s`` [s]: how long the node may take to accept a trajectory.
    ``trajectory_margin_s`` [s]: how far past its duration a trajectory may run.
    ``goal_tolerance_rad`` [rad]: how far from the last waypoint a finished trajectory may end.
    """

    def __init__(
        self,
        session: Any,
        prefix: str = "placebot",
        node: str = "arm",
        joint_state_timeout_s: float = 0.5,
        command_timeout_s: float = 2.0,
        trajectory_margin_s: float = 5.0,
        goal_tolerance_rad: float = 0.01,
        client_id: str = "placebot",
        trust: JointTrust | None = None,
    ) -> None:
        check_timeouts(
            "ZenohArm",
            joint_state_timeout_s=joint_state_timeout_s,
            command_timeout_s=command_timeout_s,
            trajectory_margin_s=trajectory_margin_s,
        )
        if (
            isinstance(goal_tolerance_rad, bool)
            or not isinstance(goal_tolerance_rad, (int, float))
            or not goal_tolerance_rad > 0
        ):
            raise DeviceError(
                f"ZenohArm.goal_tolerance_rad must be a positive number of radians, got {goal_tolerance_rad!r}"
            )
        self.keys = ArmKeys(prefix, node)
        self._session = session
        self._jst_timeout_s = float(joint_state_timeout_s)
        self._command_timeout_s = float(command_timeout_s)
        self._margin_s = float(trajectory_margin_s)
        self._goal_tol = float(goal_tolerance_rad)
        self._client_id = f"{client_id}-{secrets.token_hex(4)}"
        self._ids = itertools.count(1)
        self._trust = trust
        self._untrusted: tuple[str, float] | None = None  # (why, monotonic time) of the last bad joint state
        self._cond = threading.Condition()
        self._alive = False
        self._state: JointState | None = None
        self._state_rx = -np.inf  # monotonic time the latest joint state arrived [s]
        self._status: dict[str, tuple[str, str, float, int]] = {}  # id -> (state, message, monotonic rx, seq)
        self._warned: set[str] = set()
        self._subs = [
            session.declare_subscriber(self.keys.joint_state, self._on_joint_state),
            session.declare_subscriber(self.keys.trajectory_status, self._on_status),
            session.liveliness().declare_subscriber(self.keys.alive, self._on_liveliness, history=True),
        ]

    # --- subscriptions (Zenoh threads) ---------------------------------------------------
    def _warn_once(self, what: str, exc: Exception) -> None:
        if what not in self._warned:
            self._warned.add(what)
            log.warning("ignoring a malformed %s from %s: %s", what, self.keys.base, exc)

    def _on_joint_state(self, sample: Any) -> None:
        try:
            st = decode_joint_state(sample.payload.to_bytes())
        except ArmProtocolError as exc:
            self._warn_once("joint state", exc)
            return
        now = time.monotonic()
        with self._cond:
            why = None if self._trust is None else self._trust.check(st, self._state)
            if why is None:
                self._state, self._state_rx = st, now
            else:
                if self._untrusted is None or now - self._untrusted[1] > 1.0:
                    log.warning("untrusted joint state from %s: %s", self.keys.base, why)
                self._untrusted = (why, now)
            self._cond.notify_all()

    def _on_status(self, sample: Any) -> None:
        try:
            tid, state, msg, _, seq = decode_trajectory_status(sample.payload.to_bytes())
        except ArmProtocolError as exc:
            self._warn_once("trajectory status", exc)
            return
        with self._cond:
            old = self._status.get(tid)
            if old is None or old[0] in TERMINAL_STATES or seq <= old[3]:
                return  # not ours, already over, or a replay
            self._status[tid] = (state, msg, time.monotonic(), seq)
            self._cond.notify_all()

    def untrusted(self, since_s: float = -np.inf) -> str | None:
        """Why the arm is untrusted (a bad joint state since monotonic ``since_s`` [s] and within
        ``trust.hold_s``), or None."""
        with self._cond:
            u = self._untrusted
        if u is None or u[1] < since_s or self._trust is None or time.monotonic() - u[1] > self._trust.hold_s:
            return None
        return u[0]

    def _on_liveliness(self, sample: Any) -> None:
        alive = sample.kind == zenoh.SampleKind.PUT
        with self._cond:
            if alive != self._alive:
                log.info("arm node %s is %s", self.keys.base, "alive" if alive else "gone")
                # a node that comes (back) is a new session of the arm: its clock starts anew, so
                # continuity is checked from its own first state, not against the one before
                self._state, self._state_rx, self._untrusted = None, -np.inf, None
            self._alive = alive
            self._cond.notify_all()

    # --- the interface --------------------------------------------------------------------
    def is_alive(self) -> bool:
        with self._cond:
            return self._alive

    def wait_alive(self, timeout_s: float) -> bool:
        """Wait up to ``timeout_s`` [s] for the node's token and a fresh joint state."""
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while not (self._alive and time.monotonic() - self._state_rx <= self._jst_timeout_s):
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._cond.wait(min(left, 0.05))
            return True

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.joint_state().joint_names

    def joint_state(self) -> JointState:
        why = self.untrusted()
        if why is not None:
            raise ArmUntrustedError(f"the arm node's joint state on {self.keys.joint_state!r} is not trusted: {why}")
        with self._cond:
            st, age = self._state, time.monotonic() - self._state_rx
        if st is None:
            raise ArmLostError(f"no joint state received from the arm node on {self.keys.joint_state!r}")
        if age > self._jst_timeout_s:
            raise ArmLostError(
                f"the arm node's joint state on {self.keys.joint_state!r} is {age:.2f} s old "
                f"(more than {self._jst_timeout_s} s)"
            )
        return st

    def stop(self, reason: str = "stop requested") -> None:
        try:
            self._session.put(self.keys.stop, dumps({"reason": reason}))
        except Exception as exc:  # a closed session must not turn a stop into a crash
            log.error("could not send stop to %s: %s", self.keys.stop, exc)

    def execute(
        self,
        trajectory: JointTrajectory,
        cancelled: Callable[[], bool] | None = None,
        on_sent: Callable[[str], None] | None = None,
    ) -> TrajectoryOutcome:
        if not self.is_alive():
            raise ArmLostError(
                f"the arm node {self.keys.base!r} is not alive (no liveliness token at {self.keys.alive!r})"
            )
        current = self.joint_state()
        if current.joint_names != trajectory.joint_names:
            raise ExecutionError(
                f"the trajectory's joints {list(trajectory.joint_names)} are not the arm's {list(current.joint_names)}"
            )
        tid = f"{self._client_id}-{next(self._ids)}"
        with self._cond:
            self._status[tid] = ("sent", "", time.monotonic(), -1)
        try:
            return self._run(tid, trajectory, cancelled, on_sent)
        finally:
            with self._cond:
                self._status.pop(tid, None)

    def _run(
        self,
        tid: str,
        trajectory: JointTrajectory,
        cancelled: Callable[[], bool] | None,
        on_sent: Callable[[str], None] | None,
    ) -> TrajectoryOutcome:
        payload = dumps(encode_trajectory_request(tid, trajectory))
        replies = list(self._session.get(self.keys.trajectory, payload=payload, timeout=self._command_timeout_s))
        if not replies:
            err = ArmLostError if not self.is_alive() else ExecutionError
            raise err(
                f"the arm node did not answer trajectory {tid} on {self.keys.trajectory!r} within "
                f"{self._command_timeout_s} s"
            )
        reply = replies[0]
        if reply.ok is None:
            raise ExecutionError(
                f"the arm node answered trajectory {tid} with an error: {reply.err.payload.to_string()}"
            )
        accepted, why = decode_trajectory_reply(reply.ok.payload.to_bytes())
        if not accepted:
            raise ExecutionError(f"the arm node rejected trajectory {tid}: {why}")
        t_start = time.monotonic()
        if on_sent is not None:
            on_sent(tid)
        deadline = t_start + trajectory.duration_s + self._margin_s
        while True:
            with self._cond:
                state, msg, rx, _ = self._status[tid]
                alive, state_age = self._alive, time.monotonic() - self._state_rx
                if state not in TERMINAL_STATES:
                    self._cond.wait(POLL_S)
            if state in TERMINAL_STATES:
                break
            if cancelled is not None and cancelled():
                self.stop(f"trajectory {tid} cancelled")
                raise StoppedError(f"trajectory {tid} was stopped by request")
            if not alive:
                self.stop(f"arm node lost during trajectory {tid}")
                raise ArmLostError(
                    f"the arm node {self.keys.base!r} went away during trajectory {tid} (its liveliness token vanished)"
                )
            bad = self.untrusted(t_start)
            if bad is not None:
                self.stop(f"untrusted joint state during trajectory {tid}")
                raise ArmUntrustedError(f"the arm was stopped during trajectory {tid}: untrusted joint state: {bad}")
            if state_age > self._jst_timeout_s:
                self.stop(f"no joint state during trajectory {tid}")
                raise ArmLostError(
                    f"no joint state from {self.keys.base!r} for {state_age:.2f} s during trajectory "
                    f"{tid} (limit {self._jst_timeout_s} s)"
                )
            if time.monotonic() > deadline:
                self.stop(f"trajectory {tid} overran")
                raise ExecutionError(
                    f"trajectory {tid} did not finish within its {trajectory.duration_s:.2f} s "
                    f"+ {self._margin_s} s margin"
                )
        if state == "failed":
            raise ExecutionError(f"the arm node failed trajectory {tid}: {msg or 'no reason given'}")
        if state == "stopped":
            raise StoppedError(f"trajectory {tid} was stopped on the arm: {msg or 'no reason given'}")
        try:
            self._check_goal(tid, trajectory, rx)
        except (ExecutionError, ArmUntrustedError):
            self.stop(f"trajectory {tid} reported done but the arm is not at rest at its goal")
            raise
        return TrajectoryOutcome(tid, "done", msg, time.monotonic() - t_start)

    def _check_goal(self, tid: str, trajectory: JointTrajectory, done_rx: float) -> None:
        """The first joint state after ``done`` must be at the last waypoint."""
        deadline = time.monotonic() + self._jst_timeout_s
        with self._cond:
            while self._state_rx <= done_rx:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise ArmLostError(f"no joint state from {self.keys.base!r} after trajectory {tid} ended")
                self._cond.wait(min(left, POLL_S))
            st = self._state
        assert st is not None
        if st.moving and st.trajectory_id == tid:
            raise ArmUntrustedError(f"trajectory {tid} was reported done while the arm still moves along it")
        q = st.position_rad
        err = float(np.max(np.abs(q - trajectory.position_rad[-1])))
        if err > self._goal_tol:
            raise ExecutionError(
                f"trajectory {tid} ended {err:.4f} rad from its last waypoint (tolerance {self._goal_tol} rad)"
            )

    def close(self) -> None:
        for s in self._subs:
            try:
                s.undeclare()
            except Exception as exc:  # already closed with the session
                log.debug("undeclare: %s", exc)
        self._subs = []
