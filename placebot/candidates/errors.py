"""Errors of candidate generation."""

from placebot.errors import PlacebotError


class CandidateError(PlacebotError):
    """Candidates cannot be generated with these settings."""
