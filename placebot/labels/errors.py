"""Errors of the labelling layer."""

from placebot.errors import PlacebotError


class LabelError(PlacebotError):
    """A preference rule is malformed or refers to something that does not exist."""
