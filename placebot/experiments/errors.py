"""Errors of the robot experiments: a bad experiment configuration or a run that cannot go on."""

from placebot.errors import PlacebotError


class ExperimentError(PlacebotError):
    """An experiment is configured wrongly (unknown pair or model kind, bad count or bound) or
    cannot be run (no dataset for the NENO models)."""
