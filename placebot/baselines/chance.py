"""Chance: a random collision-free placement (a uniformly random ranking, seeded)."""

from __future__ import annotations

import numpy as np

from placebot.baselines.base import Baseline, CandidateSet


class Chance(Baseline):
    name = "chance"
    random = True

    def scores(self, cands: CandidateSet, seed: int) -> np.ndarray:
        return np.random.default_rng(seed).random(len(cands.poses))
