"""Errors of the process orchestration layer."""

from placebot.errors import PlacebotError


class CellProcessError(PlacebotError):
    """A daemon or cell process did not start, answer or stop as it should."""
