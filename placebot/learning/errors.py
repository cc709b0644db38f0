"""Errors of the learning layer (the shared-sparsity SVM of Jiang et al., Eq. 1 and Eq. 2)."""

from placebot.errors import PlacebotError


class LearningError(PlacebotError):
    """Training data or hyper-parameters are malformed, or a solver failed to reach an optimum."""
