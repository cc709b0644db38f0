"""Plan: the place motion of the best eligible placement, falling back to the next one when
the planner cannot reach it."""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np

from placebot.motion.errors import MotionError
from placebot.ranking import RankedPlacement
from placebot.service.errors import PlanningFailedError
from placebot.service.planner import PlaceMotion, Planner
from placebot.shapes.base import Grasp, Shape

log = logging.getLogger(__name__)


def plan_stage(
    planner: Planner,
    q_current_rad: np.ndarray,
    obj: Shape,
    area: Shape,
    T_base_area: np.ndarray,
    ranked: list[RankedPlacement],
    candidates: list[int],
    max_attempts: int,
    grasps: tuple[Grasp, ...],
    checkpoint: Callable[[], None] = lambda: None,
) -> tuple[int, PlaceMotion, int]:
    """(index into ``ranked`` of the planned one, its motion, attempts made). Tries up to
    ``max_attempts`` of ``candidates`` in order, holding the object in one of ``grasps``;
    raises :class:`PlanningFailedError` (``planning_failed``) listing every attempt's reason.
    ``checkpoint()`` runs before each attempt (it raises to abandon the request)."""
    reasons = []
    for attempt, i in enumerate(candidates[:max_attempts], start=1):
        checkpoint()
        try:
            return i, planner.plan(q_current_rad, obj, area, T_base_area, ranked[i].T_area_object, grasps), attempt
        except MotionError as exc:
            log.info("planning rank %d failed: %s", ranked[i].rank, exc)
            reasons.append(f"rank {ranked[i].rank}: {exc}")
    raise PlanningFailedError(reasons)
