"""The arm node's Zenoh keys and JSON payloads (docs/protocol.md, "The arm node").

An arm node (the simulated cell, or the Viper s850 driver) serves, under ``{prefix}/{node}``
(default ``placebot/arm``):

- ``joint_state`` (it publishes, >= 100 Hz): :data:`JOINT_STATE_SCHEMA`
- ``trajectory`` (its queryable): a :data:`TRAJECTORY_REQUEST_SCHEMA` request, answered at
  once with :data:`TRAJECTORY_REPLY_SCHEMA` (accepted, or an error)
- ``trajectory/status`` (it publishes on every change and >= 10 Hz while moving):
  :data:`TRAJECTORY_STATUS_SCHEMA`, states ``accepted`` -> ``executing`` -> ``done`` |
  ``failed`` | ``stopped``
- ``stop`` (it subscribes): any put halts motion at once (:data:`STOP_SCHEMA`)
- ``gripper/command`` (its queryable): :data:`GRIPPER_COMMAND_SCHEMA`, answered when the
  motion ends with :data:`GRIPPER_REPLY_SCHEMA`
- ``gripper/state`` (it publishes, >= 10 Hz): :data:`GRIPPER_STATE_SCHEMA`
- ``alive``: its liveliness token, declared once it is ready and held while it can move

and the simulated cell also serves ``{prefix}/sim/ground_truth`` (:data:`GROUND_TRUTH_SCHEMA`)
and ``{prefix}/sim/hold`` (:data:`HOLD_REQUEST_SCHEMA`: an operator hands the object over in
a grasp).
Encoders and decoders here are shared by the client (:mod:`placebot.devices.zenoh_arm`) and
the node side.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from placebot.devices.arm import TERMINAL_STATES, JointState
from placebot.devices.errors import ArmProtocolError
from placebot.devices.gripper import GripperState
from placebot.devices.trajectory import JointTrajectory
from placebot.errors import choices
from placebot.io.json_payload import PayloadError, loads

TRAJECTORY_STATES: tuple[str, ...] = ("accepted", "executing") + TERMINAL_STATES
GRIPPER_COMMANDS: tuple[str, ...] = ("open", "close")
NODE_ERROR_CODES: dict[str, str] = {
    "bad_request": "the request does not follow its schema (the message names the field)",
    "bad_trajectory": "the trajectory is malformed, names other joints, or does not start at the current joints",
    "out_of_limits": "a waypoint or its velocity is outside the joint limits",
    "busy": "a trajectory is already running (send stop first)",
    "fault": "the controller is in a fault state (the message says which)",
}


@dataclass(frozen=True)
class ArmKeys:
    """Key expressions of one arm node: ``{prefix}/{node}/...``."""

    prefix: str = "placebot"
    node: str = "arm"

    @property
    def base(self) -> str:
        return f"{self.prefix}/{self.node}"

    @property
    def joint_state(self) -> str:
        return f"{self.base}/joint_state"

    @property
    def trajectory(self) -> str:
        return f"{self.base}/trajectory"

    @property
    def trajectory_status(self) -> str:
        return f"{self.base}/trajectory/status"

    @property
    def stop(self) -> str:
        return f"{self.base}/stop"

    @property
    def gripper_command(self) -> str:
        return f"{self.base}/gripper/command"

    @property
    def gripper_state(self) -> str:
        return f"{self.base}/gripper/state"

    @property
    def alive(self) -> str:
        return f"{self.base}/alive"

    @property
    def sim_ground_truth(self) -> str:
        return f"{self.prefix}/sim/ground_truth"

    @property
    def sim_hold(self) -> str:
        return f"{self.prefix}/sim/hold"


# --- JSON Schemas (draft 2020-12) --------------------------------------------------------
_NUM = {"type": "number"}
_VEC = {"type": "array", "items": _NUM, "minItems": 1}
_NAMES = {"type": "array", "items": {"type": "string", "minLength": 1}, "minItems": 1}
POSE_SCHEMA: dict[str, Any] = {
    "description": "a 4x4 homogeneous rigid transform, row-major nested lists [m]",
    "type": "array",
    "minItems": 4,
    "maxItems": 4,
    "items": {"type": "array", "minItems": 4, "maxItems": 4, "items": _NUM},
}
_ID = {"type": "string", "minLength": 1, "maxLength": 128}
_ERROR = {
    "type": "object",
    "required": ["code", "message"],
    "additionalProperties": False,
    "properties": {"code": {"type": "string"}, "message": {"type": "string"}},
}

JOINT_STATE_SCHEMA: dict[str, Any] = {
    "title": "arm joint state",
    "type": "object",
    "additionalProperties": False,
    "required": ["stamp_s", "joint_names", "position_rad", "velocity_rad_s", "moving"],
    "properties": {
        "stamp_s": {**_NUM, "description": "the node's clock [s]"},
        "joint_names": _NAMES,
        "position_rad": {**_VEC, "description": "joint positions [rad], in joint_names order"},
        "velocity_rad_s": {**_VEC, "description": "joint velocities [rad/s]"},
        "moving": {"type": "boolean", "description": "a trajectory is running"},
        "trajectory_id": {"type": ["string", "null"], "description": "the running trajectory, if any"},
    },
}
TRAJECTORY_SCHEMA: dict[str, Any] = {
    "type": "object",
    "additionalProperties": False,
    "required": ["joint_names", "time_from_start_s", "position_rad"],
    "properties": {
        "joint_names": _NAMES,
        "time_from_start_s": {**_VEC, "description": "waypoint times [s], >= 0, strictly increasing"},
        "position_rad": {"type": "array", "items": _VEC, "minItems": 1, "description": "waypoints x joints [rad]"},
        "velocity_rad_s": {"type": "array", "items": _VEC, "minItems": 1, "description": "waypoints x joints [rad/s]"},
    },
}
TRAJECTORY_REQUEST_SCHEMA: dict[str, Any] = {
    "title": "trajectory request",
    "type": "object",
    "additionalProperties": False,
    "required": ["trajectory_id", "trajectory"],
    "properties": {"trajectory_id": _ID, "trajectory": TRAJECTORY_SCHEMA},
}
TRAJECTORY_REPLY_SCHEMA: dict[str, Any] = {
    "title": "trajectory reply",
    "type": "object",
    "additionalProperties": False,
    "required": ["trajectory_id"],
    "properties": {"trajectory_id": {"type": ["string", "null"]}, "accepted": {"const": True}, "error": _ERROR},
    "oneOf": [{"required": ["accepted"]}, {"required": ["error"]}],
}
TRAJECTORY_STATUS_SCHEMA: dict[str, Any] = {
    "title": "trajectory status",
    "type": "object",
    "additionalProperties": False,
    "required": ["trajectory_id", "state", "stamp_s"],
    "properties": {
        "trajectory_id": _ID,
        "state": {"enum": list(TRAJECTORY_STATES)},
        "stamp_s": _NUM,
        "progress": {"type": "number", "minimum": 0, "maximum": 1, "description": "fraction of the duration done"},
        "message": {"type": "string", "description": "why it failed or stopped"},
    },
}
STOP_SCHEMA: dict[str, Any] = {
    "title": "stop",
    "type": "object",
    "additionalProperties": False,
    "properties": {"reason": {"type": "string"}},
    "description": "any payload (even empty or not JSON) stops; this is what placebot sends",
}
GRIPPER_COMMAND_SCHEMA: dict[str, Any] = {
    "title": "gripper command",
    "type": "object",
    "additionalProperties": False,
    "required": ["command"],
    "properties": {
        "command": {"enum": list(GRIPPER_COMMANDS)},
        "width_m": {
            "type": ["number", "null"],
            "minimum": 0,
            "description": "target opening [m]; null: fully open / closed",
        },
    },
}
GRIPPER_STATE_SCHEMA: dict[str, Any] = {
    "title": "gripper state",
    "type": "object",
    "additionalProperties": False,
    "required": ["stamp_s", "width_m", "holding", "moving"],
    "properties": {
        "stamp_s": _NUM,
        "width_m": {"type": "number", "minimum": 0},
        "holding": {"type": "boolean"},
        "moving": {"type": "boolean"},
    },
}
GRIPPER_REPLY_SCHEMA: dict[str, Any] = {
    "title": "gripper reply",
    "type": "object",
    "additionalProperties": False,
    "properties": {"state": GRIPPER_STATE_SCHEMA, "error": _ERROR},
    "oneOf": [{"required": ["state"]}, {"required": ["error"]}],
}
GROUND_TRUTH_SCHEMA: dict[str, Any] = {
    "title": "simulated ground truth (sim only)",
    "type": "object",
    "additionalProperties": True,
    "required": ["stamp_s", "T_base_object", "T_base_area"],
    "properties": {
        "stamp_s": _NUM,
        "T_base_object": POSE_SCHEMA,
        "T_base_area": POSE_SCHEMA,
        "object": {"type": "string"},
        "area": {"type": "string"},
    },
}
HOLD_REQUEST_SCHEMA: dict[str, Any] = {
    "title": "hand the object over in a grasp (sim only)",
    "type": "object",
    "additionalProperties": False,
    "required": ["grasp"],
    "properties": {
        "grasp": {
            "type": "string",
            "minLength": 1,
            "description": "one of the object's grasps (placebot shapes grasps OBJECT)",
        }
    },
}
HOLD_REPLY_SCHEMA: dict[str, Any] = {
    "title": "hand-over reply (sim only)",
    "type": "object",
    "additionalProperties": False,
    "oneOf": [{"required": ["grasp", "width_m"]}, {"required": ["error"]}],
    "properties": {
        "grasp": {"type": "string"},
        "width_m": {**_NUM, "description": "the gripper's opening [m]"},
        "error": {
            "type": "object",
            "additionalProperties": False,
            "required": ["code", "message"],
            "properties": {"code": {"enum": ["bad_request", "busy", "fault"]}, "message": {"type": "string"}},
        },
    },
}

ARM_SCHEMAS: dict[str, dict[str, Any]] = {
    "joint_state": JOINT_STATE_SCHEMA,
    "trajectory_request": TRAJECTORY_REQUEST_SCHEMA,
    "trajectory_reply": TRAJECTORY_REPLY_SCHEMA,
    "trajectory_status": TRAJECTORY_STATUS_SCHEMA,
    "stop": STOP_SCHEMA,
    "gripper_command": GRIPPER_COMMAND_SCHEMA,
    "gripper_reply": GRIPPER_REPLY_SCHEMA,
    "gripper_state": GRIPPER_STATE_SCHEMA,
    "ground_truth": GROUND_TRUTH_SCHEMA,
    "hold_request": HOLD_REQUEST_SCHEMA,
    "hold_reply": HOLD_REPLY_SCHEMA,
}


# --- encoders and decoders ---------------------------------------------------------------
def _obj(payload: bytes, what: str) -> dict:
    try:
        d = loads(payload)
    except PayloadError as exc:
        raise ArmProtocolError(f"{what}: {exc}") from exc
    if not isinstance(d, dict):
        raise ArmProtocolError(f"{what} must be a JSON object, got {type(d).__name__}")
    return d


def _field(d: dict, name: str, types: type | tuple[type, ...], what: str) -> Any:
    if name not in d:
        raise ArmProtocolError(f"{what} misses the field {name!r}")
    v = d[name]
    if not isinstance(v, types) or (
        isinstance(v, bool) and bool not in (types if isinstance(types, tuple) else (types,))
    ):
        raise ArmProtocolError(f"{what} field {name!r} has the wrong type {type(v).__name__}")
    return v


def encode_joint_state(state: JointState) -> dict:
    return {
        "stamp_s": state.stamp_s,
        "joint_names": list(state.joint_names),
        "position_rad": np.asarray(state.position_rad, dtype=float).tolist(),
        "velocity_rad_s": np.asarray(state.velocity_rad_s, dtype=float).tolist(),
        "moving": state.moving,
        "trajectory_id": state.trajectory_id,
    }


def decode_joint_state(payload: bytes) -> JointState:
    what = "joint state"
    d = _obj(payload, what)
    names = _field(d, "joint_names", list, what)
    q = np.asarray(_field(d, "position_rad", list, what), dtype=float)
    v = np.asarray(_field(d, "velocity_rad_s", list, what), dtype=float)
    if q.shape != (len(names),) or v.shape != (len(names),):
        raise ArmProtocolError(
            f"{what}: position_rad {q.shape} and velocity_rad_s {v.shape} must match {len(names)} joint names"
        )
    tid = d.get("trajectory_id")
    return JointState(
        stamp_s=float(_field(d, "stamp_s", (int, float), what)),
        joint_names=tuple(names),
        position_rad=q,
        velocity_rad_s=v,
        moving=bool(_field(d, "moving", bool, what)),
        trajectory_id=tid if isinstance(tid, str) else None,
    )


def encode_trajectory_request(trajectory_id: str, trajectory: JointTrajectory) -> dict:
    return {"trajectory_id": trajectory_id, "trajectory": trajectory.to_json()}


def decode_trajectory_request(payload: bytes) -> tuple[str, JointTrajectory]:
    """The node side: the id and the trajectory; raises ``ArmProtocolError`` (code
    ``bad_request``) or ``TrajectoryFormatError`` (code ``bad_trajectory``)."""
    what = "trajectory request"
    d = _obj(payload, what)
    extra = sorted(set(d) - {"trajectory_id", "trajectory"})
    if extra:
        raise ArmProtocolError(f"{what} has unknown fields {choices(extra)}; accepted: 'trajectory_id', 'trajectory'")
    tid = _field(d, "trajectory_id", str, what)
    traj = _field(d, "trajectory", dict, what)
    return tid, JointTrajectory.from_json(traj)


def decode_trajectory_reply(payload: bytes) -> tuple[bool, str]:
    """(accepted, error message): the message is ``"code: message"`` when refused."""
    what = "trajectory reply"
    d = _obj(payload, what)
    if d.get("accepted") is True:
        return True, ""
    err = d.get("error")
    if isinstance(err, dict) and isinstance(err.get("code"), str):
        return False, f"{err['code']}: {err.get('message', '')}"
    raise ArmProtocolError(f"{what} has neither 'accepted': true nor an 'error' object")


def decode_trajectory_status(payload: bytes) -> tuple[str, str, str, float]:
    """(trajectory_id, state, message, progress)."""
    what = "trajectory status"
    d = _obj(payload, what)
    tid = _field(d, "trajectory_id", str, what)
    state = _field(d, "state", str, what)
    if state not in TRAJECTORY_STATES:
        raise ArmProtocolError(f"{what} state {state!r} is unknown; valid: {choices(TRAJECTORY_STATES)}")
    msg = d.get("message", "")
    prog = d.get("progress", 0.0)
    return tid, state, msg if isinstance(msg, str) else "", float(prog) if isinstance(prog, (int, float)) else 0.0


def encode_gripper_state(state: GripperState) -> dict:
    return {"stamp_s": state.stamp_s, "width_m": state.width_m, "holding": state.holding, "moving": state.moving}


def gripper_state_from_json(d: object, what: str = "gripper state") -> GripperState:
    if not isinstance(d, dict):
        raise ArmProtocolError(f"{what} must be a JSON object, got {type(d).__name__}")
    return GripperState(
        stamp_s=float(_field(d, "stamp_s", (int, float), what)),
        width_m=float(_field(d, "width_m", (int, float), what)),
        holding=bool(_field(d, "holding", bool, what)),
        moving=bool(_field(d, "moving", bool, what)),
    )


def decode_gripper_state(payload: bytes) -> GripperState:
    return gripper_state_from_json(_obj(payload, "gripper state"))


def decode_gripper_reply(payload: bytes) -> GripperState:
    """The state after the command; raises ``ArmProtocolError`` carrying the node's error."""
    what = "gripper reply"
    d = _obj(payload, what)
    if "state" in d:
        return gripper_state_from_json(d["state"], what + " state")
    err = d.get("error")
    if isinstance(err, dict):
        raise ArmProtocolError(f"the gripper refused: {err.get('code')}: {err.get('message')}")
    raise ArmProtocolError(f"{what} has neither 'state' nor 'error'")


def node_error(code: str, message: str) -> dict:
    """The node side: the ``error`` object of a refused request (add ``trajectory_id`` to a
    trajectory reply)."""
    if code not in NODE_ERROR_CODES:
        raise ArmProtocolError(f"unknown node error code {code!r}; valid: {choices(NODE_ERROR_CODES)}")
    return {"error": {"code": code, "message": message}}
