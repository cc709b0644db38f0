"""Errors of the hardware interfaces (arm, gripper, camera) and their implementations."""

from __future__ import annotations

from placebot.errors import PlacebotError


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


class CameraError(DeviceError):
    """The camera gave no frame in time, went away, or refused a capture."""


class CameraProtocolError(CameraError):
    """A camera payload does not follow the frame format of docs/protocol.md (truncated,
    corrupt header, sizes that do not add up)."""
