"""Ranking placements of an object in an area with a trained model, and checking the best in
simulation: the library behind ``placebot rank`` and the daemon's rank and verify stages.

:func:`score_candidates` does the expensive part once per pair (candidates, point clouds, the
120 features, the scores) and returns a :class:`ScoredCandidates` whose :meth:`~ScoredCandidates.top`
is then a cheap slice, so a caller that ranks the same pair again (the daemon) keeps it.
:func:`verify_placements` simulates placements in PyBullet and judges them stable and
preferred, as the dataset's labels are judged.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from placebot.candidates.generate import generate_candidates
from placebot.features import FeatureConfig, featurize, point_clouds
from placebot.labels.preferences import preferred
from placebot.learning.errors import LearningError
from placebot.learning.model import PlacementModel
from placebot.physics.config import StabilityConfig
from placebot.physics.stability import simulate_placements
from placebot.shapes.base import Shape


@dataclass(frozen=True)
class RankedPlacement:
    """One candidate in rank order: ``rank`` 1 is the best score."""

    rank: int
    candidate: int  # index into the pair's kept candidates
    score: float
    T_area_object: np.ndarray  # (4,4) the object's model frame in the area's model frame

    def to_json(self) -> dict:
        return {
            "rank": self.rank,
            "candidate": self.candidate,
            "score": self.score,
            "T_area_object": self.T_area_object.tolist(),
        }


@dataclass(frozen=True)
class Verification:
    """A placement's outcome in simulation: ``moved_m`` [m] of the centre of mass and
    ``turned_deg`` [deg] between the release and the rest pose."""

    stable: bool
    preferred: bool
    moved_m: float
    turned_deg: float

    @property
    def valid(self) -> bool:
        """Stable and preferred: a placement the daemon may carry out."""
        return self.stable and self.preferred

    def to_json(self) -> dict:
        return {
            "stable": self.stable,
            "preferred": self.preferred,
            "moved_m": self.moved_m,
            "turned_deg": self.turned_deg,
        }


def scored_by(model: PlacementModel, pair: str) -> str:
    """Which of the model's task models scores ``pair`` ("object:area"), in words."""
    if model.method == "joint":
        return "the joint model"
    return "the pair's own model" if pair in model.tasks else "voting over the training tasks"


@dataclass(frozen=True)
class ScoredCandidates:
    """Every kept candidate of one pair with its score; ``order`` sorts them best first
    (stable for ties). ``timings_s`` has ``candidates_s`` and ``features_and_scores_s`` [s]."""

    obj: Shape
    area: Shape
    poses: np.ndarray  # (K,4,4) T_area_object
    scores: np.ndarray  # (K,)
    order: np.ndarray  # (K,) candidate indices, best first
    method: str
    scored_by: str
    seed: int
    timings_s: dict[str, float] = field(default_factory=dict)

    @property
    def pair(self) -> str:
        return f"{self.obj.name}:{self.area.name}"

    def __len__(self) -> int:
        return len(self.poses)

    def top(self, k: int) -> list[RankedPlacement]:
        """The ``k`` best candidates (fewer when the pair has fewer), best first."""
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
            raise LearningError(f"the number of placements to rank must be an integer >= 1, got {k!r}")
        return [
            RankedPlacement(rank=r + 1, candidate=int(i), score=float(self.scores[i]), T_area_object=self.poses[i])
            for r, i in enumerate(self.order[: int(k)])
        ]


def score_candidates(
    obj: Shape,
    area: Shape,
    model: PlacementModel,
    seed: int = 0,
    feature_config: FeatureConfig | None = None,
) -> ScoredCandidates:
    """Draw the pair's candidates (``seed``), featurize them and score them with ``model``
    (the pair's own task model, or voting for a pair it was not trained on)."""
    cfg = feature_config or FeatureConfig()
    t0 = time.perf_counter()
    cands = generate_candidates(obj, area, seed)
    t1 = time.perf_counter()
    pair = f"{obj.name}:{area.name}"
    if len(cands.poses):
        op, ap = point_clouds(obj, area, cfg, seed)
        scores = np.asarray(model.scores(featurize(op, ap, cands.poses, cfg), pair), dtype=float)
    else:
        scores = np.zeros(0)
    order = np.argsort(-scores, kind="stable")
    t2 = time.perf_counter()
    return ScoredCandidates(
        obj=obj,
        area=area,
        poses=cands.poses,
        scores=scores,
        order=order,
        method=model.method,
        scored_by=scored_by(model, pair),
        seed=int(seed),
        timings_s={"candidates_s": t1 - t0, "features_and_scores_s": t2 - t1},
    )


def verify_placements(
    obj: Shape,
    area: Shape,
    T_area_object: np.ndarray,
    config: StabilityConfig | None = None,
) -> list[Verification]:
    """Simulate each placement (N,4,4) in PyBullet and judge it stable and preferred."""
    poses = np.asarray(T_area_object, dtype=float).reshape(-1, 4, 4)
    if len(poses) == 0:
        return []
    res = simulate_placements(obj, area, poses, config)
    pref = preferred(obj, area, res.rest_poses)
    return [
        Verification(stable=bool(st), preferred=bool(pf), moved_m=float(tr), turned_deg=float(np.degrees(ro)))
        for st, pf, tr, ro in zip(res.stable, pref, res.translation_m, res.rotation_rad)
    ]
