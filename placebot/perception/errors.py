"""Errors of perception: configuration, stereo, segmentation and model completion."""

from __future__ import annotations

from placebot.errors import PlacebotError


class PerceptionError(PlacebotError):
    """Base of every perception error. ``reason`` is a short machine-readable cause
    (``no_frame``, ``no_calibration``, ``no_points``, ``no_segment``, ``poor_fit``, ``bad_frame``)."""

    reason: str = "perception"

    def __init__(self, message: str, reason: str | None = None) -> None:
        super().__init__(message)
        if reason is not None:
            self.reason = reason


class PerceptionConfigError(PerceptionError):
    """The ``[camera]`` or ``[perception]`` configuration is invalid (the message names the key)."""

    reason = "config"


class CalibrationError(PerceptionError):
    """A raw (unrectified) frame arrived and no stereo calibration is configured or readable."""

    reason = "no_calibration"


class NoPointsError(PerceptionError):
    """Stereo gave too few valid 3D points in the workspace."""

    reason = "no_points"


class NoSegmentError(PerceptionError):
    """No segment above the table where one was looked for ("no area", "no object")."""

    reason = "no_segment"


class PoorFitError(PerceptionError):
    """A segment fits no database model well enough; it is unknown and is not forced on one."""

    reason = "poor_fit"
