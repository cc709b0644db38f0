"""The 27 object-area pairs of the study (paper: Table IV) and their parsing."""

from __future__ import annotations

from dataclasses import dataclass

from placebot.dataset.errors import UnknownPairError, UnknownSplitError
from placebot.shapes.registry import OBJECT_NAMES

_BY_AREA: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("rack-1", ("plate", "mug", "martini", "bowl")),
    ("rack-2", ("plate", "mug", "martini", "bowl")),
    ("rack-3", ("plate", "mug", "martini", "bowl")),
    ("flat", ("plate", "mug", "martini", "bowl", "candy-cane", "disc", "spoon", "tuning-fork")),
    ("pen-holder", ("candy-cane", "disc", "spoon", "tuning-fork")),
    ("hook", ("candy-cane", "disc")),
    ("stemware-holder", ("martini",)),
)
SPLITS: tuple[str, ...] = ("train", "test")


@dataclass(frozen=True, order=True)
class Pair:
    """One object-area pair (a learning task)."""

    object: str
    area: str

    @property
    def key(self) -> str:
        """``object:area``, as on the command line."""
        return f"{self.object}:{self.area}"

    @property
    def stem(self) -> str:
        """File-name stem: ``object__area``."""
        return f"{self.object}__{self.area}"


STUDY_PAIRS: tuple[Pair, ...] = tuple(Pair(o, a) for a, objs in _BY_AREA for o in objs)


def parse_pairs(text: str | None) -> tuple[Pair, ...]:
    """Parse ``plate:rack-1,mug:flat`` (or None/"all": every study pair) in the study's order."""
    if text is None or text.strip() in ("", "all"):
        return STUDY_PAIRS
    valid = {p.key: p for p in STUDY_PAIRS}
    chosen = []
    for item in text.split(","):
        key = item.strip()
        if key not in valid:
            raise UnknownPairError(f"unknown pair {key!r}; a pair is OBJECT:AREA, one of: {', '.join(valid)}")
        chosen.append(valid[key])
    return tuple(p for p in STUDY_PAIRS if p in set(chosen))


def library_pairs(areas: str | None = None) -> tuple[Pair, ...]:
    """Every library object (``placebot library list``) against every area, database and
    library (or the comma-separated ``areas``), objects and areas in name order."""
    from placebot.shapes.registry import all_names

    objects = sorted(set(all_names("object")) - set(OBJECT_NAMES))
    valid = all_names("area")
    chosen = valid if areas is None else tuple(a.strip() for a in areas.split(",") if a.strip())
    unknown = [a for a in chosen if a not in valid]
    if unknown:
        raise UnknownPairError(f"unknown area(s) {', '.join(map(repr, unknown))}; valid: {', '.join(map(repr, valid))}")
    if not objects:
        raise UnknownPairError("the library has no objects; add some with 'placebot library add NAME --mesh FILE'")
    return tuple(Pair(o, a) for o in objects for a in chosen)


def parse_splits(text: str) -> tuple[str, ...]:
    """``train``, ``test`` or ``both``."""
    if text == "both":
        return SPLITS
    if text in SPLITS:
        return (text,)
    raise UnknownSplitError(f"unknown split {text!r}; valid: 'train', 'test', 'both'")
