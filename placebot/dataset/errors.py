"""Errors of the dataset layer."""

from placebot.errors import PlacebotError


class DatasetError(PlacebotError):
    """The dataset cannot be built or read."""


class UnknownPairError(DatasetError):
    """An object-area pair is not one of the study's."""


class UnknownSplitError(DatasetError):
    """A split name is not train, test or both."""
