"""The baselines by name."""

from __future__ import annotations

from placebot.baselines.base import Baseline, BaselineError
from placebot.baselines.chance import Chance
from placebot.baselines.flat_upright import FlatUpright
from placebot.baselines.lowest_point import LowestPoint
from placebot.errors import choices

BASELINES: dict[str, Baseline] = {b.name: b for b in (Chance(), FlatUpright(), LowestPoint())}


def get_baseline(name: str) -> Baseline:
    """The baseline called ``name``; :class:`BaselineError` listing the valid names otherwise."""
    if name not in BASELINES:
        raise BaselineError(f"unknown baseline {name!r}; valid: {choices(sorted(BASELINES))}")
    return BASELINES[name]
