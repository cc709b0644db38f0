"""Rank: the top k candidates of the pair by the model's score (cached per pair)."""

from __future__ import annotations

from placebot.ranking import RankedPlacement, ScoredCandidates
from placebot.service.pair_cache import PairCache
from placebot.shapes.base import Shape


def rank_stage(cache: PairCache, obj: Shape, area: Shape, area_key: str,
               top_k: int) -> tuple[ScoredCandidates, list[RankedPlacement], bool]:
    """(all scored candidates, the ``top_k`` best, whether the pair was cached)."""
    scored, cached = cache.get(obj, area, area_key)
    return scored, scored.top(top_k), cached
