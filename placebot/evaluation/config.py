"""What a study run does: pairs, scenarios, methods, the hyper-parameter grids, the solver
tolerance, the random draws, workers. Validated on construction."""

from __future__ import annotations

from dataclasses import dataclass, field

from placebot.dataset.pairs import STUDY_PAIRS, Pair
from placebot.errors import choices
from placebot.evaluation.errors import EvaluationError
from placebot.evaluation.scenarios import SCENARIOS
from placebot.learning.boosted import BoostedHyper

BASELINE_METHODS: tuple[str, ...] = ("chance", "flat-upright", "lowest-point")
LEARNED_METHODS: tuple[str, ...] = ("independent", "joint", "shared", "boosted")
METHODS: tuple[str, ...] = BASELINE_METHODS + LEARNED_METHODS

FEATURE_GROUPS: dict[str, slice] = {
    "contact": slice(0, 3),
    "caging": slice(3, 24),
    "signature": slice(24, 120),
    "all": slice(0, 120),
}
"""Table II's feature sets, by index range (see :mod:`placebot.features`)."""


@dataclass(frozen=True)
class StudyConfig:
    """A study run.

    Hyper-parameters are chosen on training data only, by leave-one-task-out under the NENO
    rule: each study pair in turn is held out, a model is trained on the training splits of
    the pairs that share neither its object nor its area, and the held-out pair's *training*
    split is ranked. The grid point with the best mean Pre@5 (then the best mean R0, then the
    first in the grid) is used for every scenario. The test splits are never looked at.
    """

    pairs: tuple[Pair, ...] = STUDY_PAIRS
    """The test pairs."""
    pool: tuple[Pair, ...] = STUDY_PAIRS
    """The pairs that may be training tasks (voters); the test pairs must be among them."""
    scenarios: tuple[str, ...] = SCENARIOS
    methods: tuple[str, ...] = METHODS
    grid_C: tuple[float, ...] = (0.0001, 0.001, 0.01, 0.1, 1.0)
    """C for the independent and joint SVMs (the first study chose the bottom of 0.01-1: widened)."""
    grid_shared: tuple[tuple[float, float, float], ...] = (
        (0.01, 0.1, 1.0),
        (0.1, 0.01, 1.0),
        (0.1, 0.1, 1.0),
        (1.0, 1.0, 1.0),
        (1.0, 1.0, 10.0),
    )
    """(C, lambda_S, lambda_B) for the shared-sparsity SVM (the first study chose (0.1, 0.1, 1), the
    bottom of its C and lambda_S: widened down; its poorest points dropped to keep the run short)."""
    grid_boosted: tuple[BoostedHyper, ...] = (
        BoostedHyper(learning_rate=0.1, max_leaf_nodes=15, max_iter=150, balance="class"),
        BoostedHyper(learning_rate=0.1, max_leaf_nodes=15, max_iter=150, balance="task"),
    )
    """Gradient-boosted trees (``placebot.learning.boosted``)."""
    tol: float = 1e-3
    """Relative duality gap every trained model must certify."""
    max_iter: int = 20000
    random_draws: int = 20
    """Seeded draws averaged for random baselines (chance, flat-upright)."""
    seed: int = 0
    workers: int = 0
    """Processes for training; 0 = one per CPU."""
    pictures: tuple[str, ...] = ("plate:rack-1", "martini:stemware-holder", "spoon:pen-holder")
    """Pairs whose top-5 test placements are rendered (NENO shared, else the best available)."""
    table2: bool = field(default=True)
    diagnostics: bool = True
    """Also rank by the diagnostics (``placebot.evaluation.diagnostics``): the orientation prior
    and the preferred-tilt oracle (NENO). Diagnostics, never methods."""
    selection_only: bool = False
    """Only choose hyper-parameters (on training splits): no test split is read, no record made."""

    def __post_init__(self) -> None:
        if not self.pairs:
            raise EvaluationError("no pairs to evaluate")
        outside = [p.key for p in self.pairs if p not in self.pool]
        if outside:
            raise EvaluationError(
                f"test pairs {', '.join(outside)} are not in the pool ({', '.join(p.key for p in self.pool)})"
            )
        for s in self.scenarios:
            if s not in SCENARIOS:
                raise EvaluationError(f"unknown scenario {s!r}; valid: {choices(SCENARIOS)}")
        for m in self.methods:
            if m not in METHODS:
                raise EvaluationError(f"unknown method {m!r}; valid: {choices(METHODS)}")
        if not self.grid_C or any(not c > 0 for c in self.grid_C):
            raise EvaluationError(f"grid_C must be positive values, got {self.grid_C}")
        for g in self.grid_shared:
            if len(g) != 3 or not g[0] > 0 or g[1] < 0 or g[2] < 0:
                raise EvaluationError(f"grid_shared entries are (C > 0, lambda_S >= 0, lambda_B >= 0), got {g}")
        if not self.grid_boosted or not all(isinstance(g, BoostedHyper) for g in self.grid_boosted):
            raise EvaluationError(f"grid_boosted must be BoostedHyper values, got {self.grid_boosted}")
        if not 0 < self.tol < 1:
            raise EvaluationError(f"tol must be in (0, 1), got {self.tol}")
        if self.random_draws < 1:
            raise EvaluationError(f"random_draws must be at least 1, got {self.random_draws}")
        if self.workers < 0:
            raise EvaluationError(f"workers must be >= 0, got {self.workers}")


def parse_methods(text: str | None) -> tuple[str, ...]:
    """``chance,shared`` or None/"all"."""
    if text is None or text.strip() in ("", "all"):
        return METHODS
    out = [m.strip() for m in text.split(",")]
    for m in out:
        if m not in METHODS:
            raise EvaluationError(f"unknown method {m!r}; valid: {choices(METHODS)}")
    return tuple(m for m in METHODS if m in out)
