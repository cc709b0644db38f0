"""Errors of the physics layer."""

from placebot.errors import PlacebotError


class PhysicsError(PlacebotError):
    """A simulation could not be set up or run."""


class PhysicsConfigError(PhysicsError):
    """A physics or stability setting is out of range."""
