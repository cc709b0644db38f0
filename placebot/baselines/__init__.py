"""The paper's heuristic baselines (Experiments): chance, flat-surface upright, lowest placing point.

Each baseline turns a pair file's test candidates into scores (higher ranks first), like a
learned model does, so that the same metrics apply. A registry maps names to baselines.
"""

from placebot.baselines.base import Baseline, CandidateSet
from placebot.baselines.registry import BASELINES, get_baseline

__all__ = ["BASELINES", "Baseline", "CandidateSet", "get_baseline"]
