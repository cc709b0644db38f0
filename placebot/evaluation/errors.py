"""Errors of the study: unknown scenarios, methods or pairs, and rankings that cannot be scored."""

from placebot.errors import PlacebotError


class EvaluationError(PlacebotError):
    """A study request is malformed (unknown scenario, method, pair) or a ranking cannot be scored."""
