"""Errors of the feature layer."""

from placebot.errors import PlacebotError


class FeatureError(PlacebotError):
    """Features cannot be computed from these inputs."""
