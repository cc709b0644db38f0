"""Errors of the calibration tool: bad boards and views, degenerate input, calibration files."""

from __future__ import annotations

from placebot.errors import PlacebotError


class CalibrationError(PlacebotError):
    """Base of every calibration error."""


class BoardError(CalibrationError):
    """A calibration board's definition is invalid (the message says what is accepted)."""


class DegenerateInputError(CalibrationError):
    """The views or poses cannot determine the calibration; the message says what to do."""


class CalibrationFileError(CalibrationError):
    """A calibration file is missing, unreadable, malformed or inconsistent."""


class StaleCalibrationError(CalibrationFileError):
    """A calibration file no longer fits the others or the camera (rerun the calibration)."""
