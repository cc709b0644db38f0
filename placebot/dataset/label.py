"""Label one pair and split: candidates -> simulation -> preference rule -> valid."""

from __future__ import annotations

import hashlib
import json
import logging
import time
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from placebot.candidates.config import CandidateConfig
from placebot.candidates.generate import generate_candidates
from placebot.dataset.pairs import Pair
from placebot.features import NUM_FEATURES, FeatureConfig, featurize, point_clouds
from placebot.labels.preferences import preferred, rule_for
from placebot.physics.config import StabilityConfig
from placebot.physics.stability import simulate_placements
from placebot.shapes.registry import get_shape

log = logging.getLogger(__name__)

LABEL_VERSION = 3
"""Bumped whenever candidate drawing, simulation or rules change what a seed produces."""


@dataclass(frozen=True)
class LabelSettings:
    """Everything that decides a pair's labels besides the pair, split and seed."""

    candidates: CandidateConfig = field(default_factory=CandidateConfig)
    stability: StabilityConfig = field(default_factory=StabilityConfig)
    features: FeatureConfig = field(default_factory=FeatureConfig)

    def to_json(self) -> dict[str, Any]:
        return {
            "candidates": self.candidates.to_json(),
            "stability": self.stability.to_json(),
            "features": self.features.to_json(),
        }


def split_seed(seed: int, pair: Pair, split: str) -> int:
    """The seed of one pair and split, derived from the build seed and their names only (so it
    does not depend on which pairs are built or on the number of workers)."""
    ss = np.random.SeedSequence([int(seed) & 0xFFFFFFFF, zlib.crc32(f"{pair.key}|{split}".encode())])
    return int(ss.generate_state(1)[0])


def job_digest(pair: Pair, split: str, seed: int, settings: LabelSettings) -> str:
    """A digest of every input of a pair's labels: a file with the same digest need not be rebuilt."""
    obj, area = get_shape(pair.object, "object"), get_shape(pair.area, "area")
    doc = {
        "version": LABEL_VERSION,
        "pair": pair.key,
        "split": split,
        "seed": int(seed),
        "object_params": obj.params,
        "area_params": area.params,
        "settings": settings.to_json(),
        "rule": rule.describe() if (rule := rule_for(pair.object, pair.area)) else None,
    }
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:32]


def label_pair(
    pair: Pair,
    split: str,
    seed: int,
    settings: LabelSettings | None = None,
    progress: Callable[[str, int], None] | None = None,
) -> tuple[dict[str, np.ndarray], dict[str, Any], dict[str, float]]:
    """Candidates and labels of ``pair`` in ``split``; returns (arrays, statistics, timings [s]).

    Arrays and statistics depend only on the inputs; timings are kept apart.

    ``progress(phase, k)`` reports ``k`` more candidates drawn (phase ``"candidates"``) or
    simulated (phase ``"simulation"``).
    """
    st = settings or LabelSettings()
    obj, area = get_shape(pair.object, "object"), get_shape(pair.area, "area")
    s = split_seed(seed, pair, split)
    t0 = time.perf_counter()
    cands = generate_candidates(
        obj,
        area,
        s,
        st.candidates,
        st.stability.physics,
        progress=(lambda k: progress("candidates", k)) if progress else None,
    )
    t1 = time.perf_counter()
    if progress:
        progress("simulation_total", len(cands.poses))
    res = simulate_placements(
        obj,
        area,
        cands.poses,
        st.stability,
        progress=(lambda k: progress("simulation", k)) if progress else None,
        more_work=(lambda k: progress("simulation_total", k)) if progress else None,
    )
    t2 = time.perf_counter()
    obj_pts, area_pts = point_clouds(obj, area, st.features, s)
    feats = (
        featurize(obj_pts, area_pts, cands.poses, st.features)
        if len(cands.poses)
        else np.zeros((0, NUM_FEATURES), np.float32)
    )
    t3 = time.perf_counter()
    pref = preferred(obj, area, res.rest_poses)
    valid = res.stable & pref
    arrays = {
        "poses": cands.poses.astype(np.float64),
        "rest_poses": res.rest_poses.astype(np.float64),
        "stable": res.stable,
        "preferred": pref,
        "valid": valid,
        "location_index": cands.location_index.astype(np.int32),
        "orientation_index": cands.orientation_index.astype(np.int32),
        "locations": cands.locations,
        "supported": cands.supported,
        "settled": res.settled,
        "stable_at_rest": res.stable_at_rest if res.stable_at_rest is not None else res.stable,
        "features": feats,
        "object_points": obj_pts.astype(np.float32),
        "area_points": area_pts.astype(np.float32),
        "translation_m": res.translation_m,
        "rotation_rad": res.rotation_rad,
    }
    stats = {
        "pair": pair.key,
        "object": pair.object,
        "area": pair.area,
        "split": split,
        "seed": int(s),
        "candidates": int(cands.num_drawn),
        "collision_free": int(cands.collision_free.sum()),
        "stable": int(res.stable.sum()),
        "preferred_and_stable": int(valid.sum()),
        "preferred": int(pref.sum()),
        "valid": int(valid.sum()),
        "rule": rule.describe() if (rule := rule_for(pair.object, pair.area)) else "stable",
    }
    if stats["valid"] == 0:
        if stats["collision_free"] == 0:
            why = "every candidate collides with the area"
        elif stats["stable"] == 0:
            why = "no collision-free candidate is stable in simulation"
        else:
            why = f"{stats['stable']} stable candidates, none preferred ({stats['rule']})"
        stats["failure"] = why
    timings = {
        "candidates_s": t1 - t0,
        "simulation_s": t2 - t1,
        "features_s": t3 - t2,
        "simulated": int(len(cands.poses)),
    }
    return arrays, stats, timings
