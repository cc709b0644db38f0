"""Verify: simulate the ranked placements in PyBullet; choose the best that is stable and preferred."""

from __future__ import annotations

import numpy as np

from placebot.physics.config import StabilityConfig
from placebot.ranking import RankedPlacement, Verification, verify_placements
from placebot.shapes.base import Shape


def verify_stage(
    obj: Shape, area: Shape, ranked: list[RankedPlacement], config: StabilityConfig | None = None
) -> list[Verification]:
    """One verification per ranked placement, in the same order."""
    if not ranked:
        return []
    return verify_placements(obj, area, np.stack([r.T_area_object for r in ranked]), config)


def eligible(ranked: list[RankedPlacement], checks: list[Verification] | None) -> list[int]:
    """Indices into ``ranked`` that may be carried out, best first: every one without
    verification, else those stable and preferred."""
    if checks is None:
        return list(range(len(ranked)))
    return [i for i, v in enumerate(checks) if v.valid]
