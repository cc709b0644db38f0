"""The root of placebot's error tree.

Every error placebot raises on purpose derives from :class:`PlacebotError`; each subpackage
defines its own specific errors (``placebot.shapes.errors``, ``placebot.physics.errors``, …).
Messages name what was wrong and list what is accepted.
"""

from __future__ import annotations

from collections.abc import Iterable


class PlacebotError(Exception):
    """Base class of all placebot errors."""


def choices(values: Iterable[str]) -> str:
    """Format valid choices for an error message: ``'a', 'b', 'c'``."""
    return ", ".join(repr(v) for v in values)
