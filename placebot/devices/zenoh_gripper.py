"""The client of an arm node's gripper over Zenoh (``{prefix}/{node}/gripper/...``)."""

from __future__ import annotations

import logging
import threading
import time
from typing import Any

from placebot.devices.arm_protocol import ArmKeys, decode_gripper_reply, decode_gripper_state
from placebot.devices.errors import ArmProtocolError, GripperError
from placebot.devices.gripper import Gripper, GripperState
from placebot.devices.registry import register_device
from placebot.devices.zenoh_arm import check_timeouts
from placebot.io.json_payload import dumps

log = logging.getLogger(__name__)


@register_device("gripper", "zenoh")
class ZenohGripper(Gripper):
    """The gripper of the arm node ``{prefix}/{node}``; a command may take up to
    ``command_timeout_s`` [s] (the node answers when the plates stop)."""

    def __init__(
        self,
        session: Any,
        prefix: str = "placebot",
        node: str = "arm",
        command_timeout_s: float = 5.0,
        state_timeout_s: float = 1.0,
    ) -> None:
        check_timeouts("ZenohGripper", command_timeout_s=command_timeout_s, state_timeout_s=state_timeout_s)
        self.keys = ArmKeys(prefix, node)
        self._session = session
        self._timeout_s = float(command_timeout_s)
        self._state_timeout_s = float(state_timeout_s)
        self._lock = threading.Lock()
        self._state: GripperState | None = None
        self._rx = -float("inf")
        self._sub = session.declare_subscriber(self.keys.gripper_state, self._on_state)

    def _on_state(self, sample: Any) -> None:
        try:
            st = decode_gripper_state(sample.payload.to_bytes())
        except ArmProtocolError as exc:
            log.warning("ignoring a malformed gripper state: %s", exc)
            return
        with self._lock:
            self._state, self._rx = st, time.monotonic()

    def _command(self, command: str, width_m: float | None) -> GripperState:
        if width_m is not None and (
            isinstance(width_m, bool) or not isinstance(width_m, (int, float)) or not width_m >= 0
        ):
            raise GripperError(f"gripper width must be a number of metres >= 0, got {width_m!r}")
        payload = dumps({"command": command, "width_m": width_m})
        replies = list(self._session.get(self.keys.gripper_command, payload=payload, timeout=self._timeout_s))
        if not replies:
            raise GripperError(
                f"the gripper did not answer {command!r} on {self.keys.gripper_command!r} within {self._timeout_s} s"
            )
        if replies[0].ok is None:
            raise GripperError(f"the gripper answered {command!r} with an error: {replies[0].err.payload.to_string()}")
        try:
            return decode_gripper_reply(replies[0].ok.payload.to_bytes())
        except ArmProtocolError as exc:
            raise GripperError(str(exc)) from exc

    def open(self, width_m: float | None = None) -> GripperState:
        return self._command("open", width_m)

    def close(self, width_m: float = 0.0) -> GripperState:
        return self._command("close", width_m)

    def state(self) -> GripperState:
        with self._lock:
            st, age = self._state, time.monotonic() - self._rx
        if st is None or age > self._state_timeout_s:
            raise GripperError(f"no gripper state on {self.keys.gripper_state!r} in the last {self._state_timeout_s} s")
        return st

    def close_connection(self) -> None:
        try:
            self._sub.undeclare()
        except Exception as exc:
            log.debug("undeclare: %s", exc)
