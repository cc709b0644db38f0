"""Errors of the executors."""

from placebot.errors import PlacebotError


class ExecutorError(PlacebotError):
    """An executor cannot be made or reached (an unknown name, Ray not installed, no cluster at the address)."""
