"""Scored candidates per (object, area), kept between requests: drawing, featurizing and
scoring a pair's candidates takes about a second, slicing its top k then takes microseconds.
With them, the verifications of the pair's candidates done so far (candidate index ->
:class:`~placebot.ranking.Verification`): a candidate verified once need not be simulated
again (see ``VerifySettings.cache``).

A least-recently-used cache of at most ``capacity`` pairs, safe to share between threads
(a pair being computed is computed once; other pairs wait for the lock, which only the
worker and the start-up preload take).
"""

from __future__ import annotations

import logging
import threading
from collections import OrderedDict

from placebot.features import FeatureConfig
from placebot.learning.model import PlacementModel
from placebot.ranking import ScoredCandidates, Verification, score_candidates
from placebot.service.errors import ServiceError
from placebot.shapes.base import Shape

log = logging.getLogger(__name__)


class PairCache:
    """Scored candidates of up to ``capacity`` pairs, by (object name, area key)."""

    def __init__(
        self, model: PlacementModel, seed: int = 0, capacity: int = 16, feature_config: FeatureConfig | None = None
    ) -> None:
        if isinstance(capacity, bool) or not isinstance(capacity, int) or capacity < 1:
            raise ServiceError(f"PairCache.capacity must be an integer >= 1, got {capacity!r}")
        self.model, self.seed, self.capacity = model, int(seed), capacity
        self._features = feature_config or FeatureConfig()
        self._pairs: OrderedDict[tuple[str, str], ScoredCandidates] = OrderedDict()
        self._verified: dict[tuple[str, str], dict[int, Verification]] = {}
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0

    def get(self, obj: Shape, area: Shape, area_key: str) -> tuple[ScoredCandidates, bool]:
        """The pair's scored candidates and whether they were cached. ``area_key`` names the
        area's geometry (its database name or mesh file), so areas with one shape share."""
        key = (obj.name, area_key)
        with self._lock:
            hit = self._pairs.get(key)
            if hit is not None:
                self._pairs.move_to_end(key)
                self.hits += 1
                return hit, True
            self.misses += 1
            scored = score_candidates(obj, area, self.model, self.seed, self._features)
            self._pairs[key] = scored
            while len(self._pairs) > self.capacity:
                old, _ = self._pairs.popitem(last=False)
                self._verified.pop(old, None)
                log.debug("pair cache evicts %s", old)
            log.info("scored %d candidates of %s in %.2f s", len(scored), scored.pair, sum(scored.timings_s.values()))
            return scored, False

    def verifications(self, obj_name: str, area_key: str) -> dict[int, Verification]:
        """The pair's verifications so far, by candidate index (the dict itself: the worker adds
        to it); empty for a pair not cached."""
        key = (obj_name, area_key)
        with self._lock:
            if key not in self._pairs:
                return {}
            return self._verified.setdefault(key, {})

    def __len__(self) -> int:
        with self._lock:
            return len(self._pairs)

    def __contains__(self, key: tuple[str, str]) -> bool:
        with self._lock:
            return key in self._pairs
