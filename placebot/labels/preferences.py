"""Preferred placements as one declarative table, a rule per pair (spec: Labels).

The paper labelled stable-but-unpreferred placements by hand; here that judgement is written
down from the paper's own examples. A rule is a conjunction of conditions evaluated on the
object's rest pose ``T_area_object`` (after simulation):

- :class:`Axis`: the object's principal axis (model z; see ``placebot.shapes.base``) makes at
  most ``max_deg`` with a direction: ``up``, ``down``, ``vertical`` (either way),
  ``horizontal`` (perpendicular to up), or ``x`` (the area's x axis, either way).
- :class:`Inside`: a point of the object lies in a named region of the area
  (``placebot.shapes.regions``): ``com`` (centre of mass) or ``lowest`` (its lowest vertex).

valid = stable and preferred. A pair with no rule (e.g. a user mesh) has preferred = stable.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from placebot.errors import choices
from placebot.labels.errors import LabelError
from placebot.shapes.base import Shape

Direction = Literal["up", "down", "vertical", "horizontal", "x"]
DIRECTIONS: tuple[str, ...] = ("up", "down", "vertical", "horizontal", "x")
POINTS: tuple[str, ...] = ("com", "lowest")


@dataclass(frozen=True)
class Axis:
    """The object's principal axis within ``max_deg`` of ``direction``."""

    direction: Direction
    max_deg: float

    def __post_init__(self) -> None:
        if self.direction not in DIRECTIONS:
            raise LabelError(f"unknown axis direction {self.direction!r}; valid: {choices(DIRECTIONS)}")
        if not 0.0 < self.max_deg <= 90.0:
            raise LabelError(f"Axis.max_deg must be in (0, 90], got {self.max_deg}")

    def holds(self, obj: Shape, area: Shape, T: np.ndarray) -> np.ndarray:
        z = T[:, :3, 2]  # (N,3) the object's model z in the area frame
        up = np.clip(z[:, 2], -1.0, 1.0)
        if self.direction == "up":
            ang = np.degrees(np.arccos(up))
        elif self.direction == "down":
            ang = np.degrees(np.arccos(-up))
        elif self.direction == "vertical":
            ang = np.degrees(np.arccos(np.abs(up)))
        elif self.direction == "horizontal":
            ang = np.degrees(np.arcsin(np.abs(up)))
        else:  # "x"
            ang = np.degrees(np.arccos(np.clip(np.abs(z[:, 0]), 0.0, 1.0)))
        return ang <= self.max_deg

    def describe(self) -> str:
        return f"axis {self.direction} within {self.max_deg:g} deg"


@dataclass(frozen=True)
class Inside:
    """The object's ``point`` (``com`` or ``lowest``) lies in the area's region ``region``."""

    region: str
    point: Literal["com", "lowest"] = "com"

    def __post_init__(self) -> None:
        if self.point not in POINTS:
            raise LabelError(f"unknown object point {self.point!r}; valid: {choices(POINTS)}")

    def holds(self, obj: Shape, area: Shape, T: np.ndarray) -> np.ndarray:
        if self.region not in area.regions:
            raise LabelError(
                f"area {area.name!r} has no region {self.region!r}; it has: {choices(sorted(area.regions))}"
            )
        if self.point == "com":
            p = np.einsum("nij,j->ni", T[:, :3, :3], obj.com_m) + T[:, :3, 3]
        else:
            verts = np.concatenate([part.vertices for part in obj.parts])
            world = np.einsum("nij,vj->nvi", T[:, :3, :3], verts) + T[:, None, :3, 3]
            p = world[np.arange(len(T)), np.argmin(world[:, :, 2], axis=1)]
        return area.regions[self.region].contains(p)

    def describe(self) -> str:
        return f"{self.point} inside {self.region!r}"


Condition = Axis | Inside


@dataclass(frozen=True)
class PreferenceRule:
    """What a preferred placement of ``object`` in ``area`` is: all ``conditions`` hold."""

    object: str
    area: str
    conditions: tuple[Condition, ...]
    why: str

    def evaluate(self, obj: Shape, area: Shape, T_area_object: np.ndarray) -> np.ndarray:
        """Boolean (N,) for the rest poses (N,4,4)."""
        T = np.asarray(T_area_object, dtype=float).reshape(-1, 4, 4)
        ok = np.ones(len(T), dtype=bool)
        for c in self.conditions:
            ok &= c.holds(obj, area, T)
        return ok

    def describe(self) -> str:
        return " and ".join(c.describe() for c in self.conditions)


RACKS = ("rack-1", "rack-2", "rack-3")
LONG_THIN = ("candy-cane", "spoon", "tuning-fork")

_rules: list[PreferenceRule] = []
for _rack in RACKS:
    _rules.append(
        PreferenceRule(
            "plate", _rack, (Axis("horizontal", 20.0), Inside("slots")), "plates stand vertically in the rack's slots"
        )
    )
    for _o in ("mug", "bowl", "martini"):
        _rules.append(
            PreferenceRule(
                _o, _rack, (Axis("down", 60.0),), f"a {_o} goes upside down, or opening-down slanted, in a rack"
            )
        )
# either face, as the paper's "flat on a table" and the disc's rule: a plate lying face-down is
# stable and tidy (spec, Clarifications)
_rules.append(PreferenceRule("plate", "flat", (Axis("vertical", 15.0),), "a plate lies flat on a table, either face"))
for _o in ("mug", "martini", "bowl"):
    _rules.append(PreferenceRule(_o, "flat", (Axis("up", 15.0),), f"a {_o} stands upright on a table"))
for _o in LONG_THIN:
    _rules.append(PreferenceRule(_o, "flat", (Axis("horizontal", 20.0),), f"a {_o} lies on a table"))
    _rules.append(
        PreferenceRule(
            _o, "pen-holder", (Axis("vertical", 45.0), Inside("cup", "lowest")), f"a {_o} stands inside the pen holder"
        )
    )
_rules.append(PreferenceRule("disc", "flat", (Axis("vertical", 15.0),), "a disc lies flat on a table"))
# A 12 cm disc cannot stand in an 8 cm holder: on its edge it dips at most 1.2 cm below the rim
# (the chord that fits the mouth) and tips over. The spec names no preference for this pair;
# the one sensible stable way is lying flat across the mouth, so that is the preferred one.
_rules.append(
    PreferenceRule(
        "disc",
        "pen-holder",
        (Axis("vertical", 15.0), Inside("mouth", "com")),
        "a disc too wide to stand in the holder lies flat across its mouth",
    )
)
_rules.append(
    PreferenceRule(
        "candy-cane", "hook", (Axis("up", 30.0), Inside("below_rod")), "a candy cane hangs on the hook by its crook"
    )
)
_rules.append(
    PreferenceRule(
        "disc", "hook", (Axis("x", 30.0), Inside("rod")), "a disc hangs on the hook with the rod through its hole"
    )
)
_rules.append(
    PreferenceRule(
        "martini",
        "stemware-holder",
        (Axis("down", 20.0), Inside("hanging")),
        "a martini glass hangs upside down from the stemware holder by its foot",
    )
)

PREFERENCE_RULES: dict[tuple[str, str], PreferenceRule] = {(r.object, r.area): r for r in _rules}
"""The table: (object, area) -> rule, one per study pair."""


def rule_for(obj_name: str, area_name: str) -> PreferenceRule | None:
    """The pair's rule, or None when the pair has none (then preferred = stable)."""
    return PREFERENCE_RULES.get((obj_name, area_name))


def preferred(obj: Shape, area: Shape, rest_poses: np.ndarray) -> np.ndarray:
    """Preferred (N,) for rest poses (N,4,4); True everywhere for a pair without a rule."""
    rule = rule_for(obj.name, area.name)
    T = np.asarray(rest_poses, dtype=float).reshape(-1, 4, 4)
    if rule is None:
        return np.ones(len(T), dtype=bool)
    return rule.evaluate(obj, area, T)
