"""Errors of the object and area library."""

from placebot.shapes.errors import ShapeError


class LibraryError(ShapeError):
    """A library operation cannot be done (a name taken or unknown, a folder not writable)."""


class MeshRejectedError(LibraryError):
    """A mesh cannot enter the library: corrupt, empty, non-manifold, open, too large or too small."""
