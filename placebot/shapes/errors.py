"""Errors of the shape database."""

from placebot.errors import PlacebotError


class ShapeError(PlacebotError):
    """A shape cannot be built, found or loaded."""


class UnknownShapeError(ShapeError):
    """A shape name is not in the database."""


class ShapeParamsError(ShapeError):
    """A shape family's parameters are out of range."""


class MeshLoadError(ShapeError):
    """A mesh file is missing, empty, unreadable or not a solid."""
