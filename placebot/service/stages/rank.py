"""Rank: the top k candidates of the pair by the model's score (cached per pair)."""

from __future__ import annotations

import dataclasses

from placebot.ranking import RankedPlacement, ScoredCandidates
from placebot.service.pair_cache import PairCache
from placebot.shapes.base import Shape


def rank_stage(
    cache: PairCache, obj: Shape, area: Shape, area_key: str, top_k: int, exclude: tuple[int, ...] = ()
) -> tuple[ScoredCandidates, list[RankedPlacement], bool]:
    """(all scored candidates, the ``top_k`` best that are not in ``exclude`` (candidate
    indices), ranked 1.. among the rest, whether the pair was cached)."""
    scored, cached = cache.get(obj, area, area_key)
    if not exclude:
        return scored, scored.top(top_k), cached
    skip = set(exclude)
    top = [r for r in scored.top(len(scored)) if r.candidate not in skip][:top_k]
    return scored, [dataclasses.replace(r, rank=k + 1) for k, r in enumerate(top)], cached
