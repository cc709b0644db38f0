"""The base of heuristic baselines and the candidate set they rank."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from placebot.errors import PlacebotError


class BaselineError(PlacebotError):
    """Unknown baseline name or malformed candidates."""


@dataclass(frozen=True)
class CandidateSet:
    """What a baseline may look at: the placements and the clouds, never the labels.

    poses: (N,4,4) ``T_area_object`` [m]; orientation_index: (N,) index into the 18
    orientations; object_points: (M,3) [object frame, m]; area_points: (P,3) [area frame, m].
    """

    poses: np.ndarray
    orientation_index: np.ndarray
    object_points: np.ndarray
    area_points: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.poses)
        if np.shape(self.poses) != (n, 4, 4) or n == 0:
            raise BaselineError(f"poses must have shape (N,4,4) with N >= 1, got {np.shape(self.poses)}")
        if np.shape(self.orientation_index) != (n,):
            raise BaselineError(f"orientation_index must have shape ({n},), got {np.shape(self.orientation_index)}")


class Baseline(ABC):
    """A heuristic ranking of candidates. ``random`` ones are averaged over seeded draws."""

    name: str
    random: bool

    @abstractmethod
    def scores(self, cands: CandidateSet, seed: int) -> np.ndarray:
        """Scores (N,) float64, higher first; ``seed`` drives any random choice."""
