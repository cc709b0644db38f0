"""Parsing the arm node's requests (docs/protocol.md, "The arm node") into commands, or into a
:class:`CommandError` with the protocol's code: ``bad_request`` when a payload does not follow
its schema (not UTF-8 JSON, NaN or Infinity, a missing, unknown or mistyped field),
``bad_trajectory`` when the trajectory in it is malformed."""

from __future__ import annotations

import math
from typing import Any

from placebot.devices.arm_protocol import GRIPPER_COMMANDS, decode_trajectory_request
from placebot.devices.errors import ArmProtocolError, TrajectoryFormatError
from placebot.devices.trajectory import JointTrajectory
from placebot.errors import choices
from placebot.io.json_payload import PayloadError, loads
from sim_backend.errors import CommandError

MAX_REQUEST_BYTES = 16 * 1024 * 1024
"""The longest request payload [bytes] (a trajectory of 100,000 waypoints fits)."""
MAX_ID_CHARS = 128
GRIPPER_FIELDS: tuple[str, ...] = ("command", "width_m")


def _check_size(payload: bytes, what: str) -> None:
    if len(payload) > MAX_REQUEST_BYTES:
        raise CommandError(
            "bad_request", f"the {what} is {len(payload)} bytes long; at most {MAX_REQUEST_BYTES} are accepted"
        )


def peek_trajectory_id(payload: bytes) -> str | None:
    """The request's ``trajectory_id`` to echo in an error reply, when there is a valid one."""
    if len(payload) > MAX_REQUEST_BYTES:
        return None
    try:
        d = loads(payload, allow_non_finite=True)  # a NaN elsewhere must not hide the id
    except PayloadError:
        return None
    tid = d.get("trajectory_id") if isinstance(d, dict) else None
    return tid if isinstance(tid, str) and 1 <= len(tid) <= MAX_ID_CHARS else None


def parse_trajectory_request(payload: bytes) -> tuple[str, JointTrajectory]:
    """The trajectory's id and the trajectory of a ``{prefix}/{node}/trajectory`` query."""
    _check_size(payload, "trajectory request")
    try:
        tid, traj = decode_trajectory_request(payload)
    except ArmProtocolError as exc:
        raise CommandError("bad_request", str(exc)) from exc
    except TrajectoryFormatError as exc:
        raise CommandError("bad_trajectory", str(exc)) from exc
    if not 1 <= len(tid) <= MAX_ID_CHARS:
        raise CommandError("bad_request", f"trajectory_id must be 1 to {MAX_ID_CHARS} characters, got {len(tid)}")
    return tid, traj


def parse_gripper_command(payload: bytes) -> tuple[str, float | None]:
    """``(command, width_m)`` of a ``{prefix}/{node}/gripper/command`` query; ``width_m``
    [m] or None (fully open, or closed until it grips)."""
    _check_size(payload, "gripper command")
    try:
        d: Any = loads(payload)
    except PayloadError as exc:
        raise CommandError("bad_request", f"gripper command: {exc}") from exc
    if not isinstance(d, dict):
        raise CommandError("bad_request", f"a gripper command must be a JSON object, got {type(d).__name__}")
    unknown = sorted(set(d) - set(GRIPPER_FIELDS))
    if unknown:
        raise CommandError(
            "bad_request", f"gripper command has unknown fields {choices(unknown)}; accepted: {choices(GRIPPER_FIELDS)}"
        )
    cmd = d.get("command")
    if cmd not in GRIPPER_COMMANDS:
        raise CommandError(
            "bad_request", f"gripper command field 'command' must be one of {choices(GRIPPER_COMMANDS)}, got {cmd!r}"
        )
    w = d.get("width_m")
    if w is not None and (isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) or w < 0):
        raise CommandError(
            "bad_request", f"gripper command field 'width_m' must be a number of metres >= 0 or null, got {w!r}"
        )
    return cmd, None if w is None else float(w)


def parse_hold_request(payload: bytes) -> str:
    """The grasp name of a ``{prefix}/sim/hold`` query (``{"grasp": NAME}``)."""
    _check_size(payload, "hold request")
    try:
        d: Any = loads(payload)
    except PayloadError as exc:
        raise CommandError("bad_request", f"hold request: {exc}") from exc
    if not isinstance(d, dict) or set(d) != {"grasp"} or not isinstance(d["grasp"], str) or not d["grasp"]:
        raise CommandError(
            "bad_request", f'a hold request must be {{"grasp": NAME}} with a grasp of the object, got {str(d)[:80]}'
        )
    return d["grasp"]
