"""Errors of the simulated cell: its configuration, its world, and the commands it refuses."""

from __future__ import annotations

from placebot.devices.errors import CommandError as NodeCommandError
from placebot.errors import PlacebotError


class SimError(PlacebotError):
    """Base of every error of the simulated cell."""


class SimConfigError(SimError):
    """The ``[sim]`` table (or the file holding it) is missing, unreadable or holds a bad value."""


class CellError(SimError):
    """The PyBullet cell could not be built (a shape without a grasp, a held object that does
    not fit the gripper, PyBullet refusing a body)."""


CommandError = NodeCommandError
"""A command the arm node refuses (shared with the drivers: :class:`placebot.devices.errors.CommandError`)."""
