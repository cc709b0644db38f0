"""Errors of the geometry layer."""

from placebot.errors import PlacebotError


class GeometryError(PlacebotError):
    """Invalid geometric input."""


class PoseError(GeometryError):
    """A pose is not a finite 4x4 rigid transform."""
