"""Errors of the hardware interfaces (arm, gripper, camera) and their implementations."""

from __future__ import annotations

from placebot.errors import PlacebotError, choices

NODE_ERROR_CODES: dict[str, str] = {  # docs/protocol.md, "Node error codes"
    "bad_request": "the request does not follow its schema (the message names the field)",
    "bad_trajectory": "the trajectory is malformed, names other joints, or does not start at the current joints",
    "out_of_limits": "a waypoint or its velocity is outside the joint limits",
    "busy": "a trajectory is already running (send stop first)",
    "fault": "the controller is in a fault state (the message says which)",
}


class DeviceError(PlacebotError):
    """Base of every device error."""


class UnknownDeviceError(DeviceError):
    """No implementation is registered under that kind and name; the message lists them."""


class TrajectoryFormatError(DeviceError):
    """A joint trajectory is malformed: wrong lengths, non-finite values, times not increasing."""


class ArmError(DeviceError):
    """The arm refused a command or reported a fault."""


class ExecutionError(ArmError):
    """A trajectory was rejected, failed on the arm, overran its time, or ended off target."""


class ArmLostError(ArmError):
    """The arm node is not alive (its liveliness token is gone) or its joint state stopped."""


class StoppedError(ArmError):
    """Motion was halted by a stop before the trajectory finished."""


class GripperError(DeviceError):
    """The gripper refused a command, failed, or did not answer."""


class ArmProtocolError(ArmError):
    """An arm node sent a message that does not follow docs/protocol.md."""


class CommandError(DeviceError):
    """A command an arm node refuses, with its protocol error ``code`` (one of
    :data:`placebot.devices.arm_protocol.NODE_ERROR_CODES`) and a message naming what was
    wrong and what is accepted (raised by the node side: the simulated cell, the drivers)."""

    def __init__(self, code: str, message: str) -> None:
        if code not in NODE_ERROR_CODES:
            raise DeviceError(f"unknown node error code {code!r}; valid: {choices(NODE_ERROR_CODES)}")
        super().__init__(message)
        self.code = code
        self.message = message


class CameraError(DeviceError):
    """The camera gave no frame in time, went away, or refused a capture."""


class CameraProtocolError(CameraError):
    """A camera payload does not follow the frame format of docs/protocol.md (truncated,
    corrupt header, sizes that do not add up)."""
