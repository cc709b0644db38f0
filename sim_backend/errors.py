"""Errors of the simulated cell: its configuration, its world, and the commands it refuses."""

from __future__ import annotations

from placebot.devices.arm_protocol import NODE_ERROR_CODES
from placebot.errors import PlacebotError, choices


class SimError(PlacebotError):
    """Base of every error of the simulated cell."""


class SimConfigError(SimError):
    """The ``[sim]`` table (or the file holding it) is missing, unreadable or holds a bad value."""


class CellError(SimError):
    """The PyBullet cell could not be built (a shape without a grasp, a held object that does
    not fit the gripper, PyBullet refusing a body)."""


class CommandError(SimError):
    """A command the arm node refuses, with its protocol error ``code`` (one of
    :data:`placebot.devices.arm_protocol.NODE_ERROR_CODES`) and a message naming what was
    wrong and what is accepted."""

    def __init__(self, code: str, message: str) -> None:
        if code not in NODE_ERROR_CODES:
            raise SimError(f"unknown node error code {code!r}; valid: {choices(NODE_ERROR_CODES)}")
        super().__init__(message)
        self.code = code
        self.message = message
