"""The paper's four training scenarios (Learning Experiments).

For a test pair (object o, area e), the training tasks are study pairs drawn from their
*training* splits only:

- **SESO** (same environment, same object): the pair ``o:e`` itself.
- **SENO** (same environment, new object): pairs in area ``e`` with another object.
- **NESO** (new environment, same object): pairs of object ``o`` in another area.
- **NENO** (new environment, new object): pairs with neither ``o`` nor ``e``.

"Same" means only that environment (object) is in the training data; "new" means all others
except the test one. A scenario with no training pair for a test pair (e.g. SENO for the
stemware holder, which holds only the martini glass) is *not available*: the paper's "-".
"""

from __future__ import annotations

from collections.abc import Sequence

from placebot.dataset.pairs import STUDY_PAIRS, Pair
from placebot.errors import choices
from placebot.evaluation.errors import EvaluationError

SCENARIOS: tuple[str, ...] = ("SESO", "SENO", "NESO", "NENO")


def training_pairs(scenario: str, test: Pair, pool: Sequence[Pair] = STUDY_PAIRS) -> tuple[Pair, ...]:
    """The training tasks of ``test`` in ``scenario``, in the pool's order (may be empty)."""
    if scenario not in SCENARIOS:
        raise EvaluationError(f"unknown scenario {scenario!r}; valid: {choices(SCENARIOS)}")
    same_o = {"SESO": True, "SENO": False, "NESO": True, "NENO": False}[scenario]
    same_e = {"SESO": True, "SENO": True, "NESO": False, "NENO": False}[scenario]
    return tuple(p for p in pool if (p.object == test.object) == same_o and (p.area == test.area) == same_e)


def parse_scenarios(text: str | None) -> tuple[str, ...]:
    """``SESO,NENO`` (case-insensitive) or None/"all"."""
    if text is None or text.strip().lower() in ("", "all"):
        return SCENARIOS
    out = []
    for item in text.split(","):
        s = item.strip().upper()
        if s not in SCENARIOS:
            raise EvaluationError(f"unknown scenario {item.strip()!r}; valid: {choices(SCENARIOS)}")
        out.append(s)
    return tuple(s for s in SCENARIOS if s in out)
