"""Choosing the grasp for a placement: the first of the object's grasps with which the place
motion can be planned.

For the placement ``T_area_object`` every grasp ``g`` of the set puts the tool at
``T_base_tcp = T_base_area @ T_area_object @ g.T_object_tcp``. The grasps are tried:

1. **within reach only**: the closed-form inverse kinematics of that pose, well under a
   millisecond each, drops the grasps whose tool pose no joint solution within the limits
   reaches (a bowl's rim grasp when the bowl hangs upside down, the tool pointing up from
   below);
2. **tool down first, every tilt early**: the rest grouped by how nearly the tool points down
   at the placement (the approach's z component to 0.01), the groups most nearly down first
   (a tool coming from above keeps the arm clear of the table and the area), taken in turns:
   the first of each group, then the second of each, and so on (within a group, the set's
   order: the object's own grasp first). Grasps turned about a plate's axis point alike and
   tend to fail alike; a different tilt is worth trying before the next turn of the same;
3. **in full**: :meth:`PlacePlanner.plan` with each, up to ``PlaceConfig.max_grasps`` of
   them, until one passes. A grasp that puts the object inside the gripper's body is skipped
   as that grasp's failure.

:class:`PlanningError` when none passes: the first planned grasp's reason, and counts of
the others (``"grasp rim-az090-t+30: descent: collision between ... (and 7 other grasp(s)
failed: descent collision x5, approach unreachable x2; 24 out of reach)"``).
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Sequence

import numpy as np

from placebot.geometry.transforms import validate_pose
from placebot.motion.errors import CollisionError, PlaceConfigError, PlanningError, UnreachableError
from placebot.motion.planning.place import PlacePlanner
from placebot.motion.planning.plan import PlacePlan
from placebot.shapes.base import Grasp, Shape

log = logging.getLogger(__name__)


def grasp_order(T_base_object: np.ndarray, grasps: Sequence[Grasp]) -> list[int]:
    """Indices into ``grasps`` in the order of the module (step 2) for the object at
    ``T_base_object`` (4,4)."""
    groups: dict[float, list[int]] = {}
    for i, g in enumerate(grasps):
        z = float((T_base_object[:3, :3] @ np.asarray(g.T_object_tcp)[:3, 2])[2])
        groups.setdefault(round(z, 2) + 0.0, []).append(i)
    ordered = [groups[k] for k in sorted(groups)]
    out: list[int] = []
    for turn in range(max(len(m) for m in ordered)):
        out += [m[turn] for m in ordered if turn < len(m)]
    return out


def _kind(message: str) -> str:
    """``"descent collision"`` of ``"descent: collision between ..."``."""
    seg, _, rest = message.partition(": ")
    return f"{seg} {rest.split(' between')[0].split(':')[0]}"


def plan_with_any_grasp(
    planner: PlacePlanner,
    q_current: object,
    T_base_area: object,
    area: Shape,
    obj: Shape,
    T_area_object: object,
    grasps: Sequence[Grasp] | None = None,
) -> PlacePlan:
    """The place motion with the first workable grasp of ``grasps`` (default: all of the
    object's), chosen as the module says; its :attr:`PlacePlan.grasp_name` says which.
    Raises :class:`PlanningError` when no grasp works."""
    grasps = tuple(obj.grasps if grasps is None else grasps)
    if not grasps:
        raise PlaceConfigError(f"object {obj.name!r} has no grasps to choose from")
    if not all(isinstance(g, Grasp) for g in grasps):
        raise PlaceConfigError("grasps must be Grasp objects (T_object_tcp, width_m, name)")
    T_ba = validate_pose(T_base_area, "T_base_area")
    T_bo = T_ba @ validate_pose(T_area_object, "T_area_object")
    q0 = planner.robot.check_joints(q_current, "q_current")
    reachable: list[int] = []
    for i in grasp_order(T_bo, grasps):
        try:
            planner.ik.solve_all(T_bo @ grasps[i].T_object_tcp, "tcp", q0, fallback=False)
        except UnreachableError:
            continue
        reachable.append(i)
    out_of_reach = len(grasps) - len(reachable)
    if not reachable:
        raise PlanningError(
            f"descent: unreachable: none of the {len(grasps)} grasp(s) of {obj.name!r} puts the "
            "tool within reach of the placement"
        )
    failures: list[str] = []
    for i in reachable[: planner.config.max_grasps]:
        g = grasps[i]
        try:
            plan = planner.plan(q0, T_ba, area, obj, T_area_object, g)
        except CollisionError as exc:
            failures.append(f"grasp {g.name}: grasp: {exc}")
            continue
        except PlanningError as exc:
            failures.append(f"grasp {g.name}: {exc}")
            continue
        log.info("grasp %s chosen after %d other(s)", g.name, len(failures))
        return plan
    tried = len(failures)
    counts = Counter(_kind(f.split(": ", 1)[1]) for f in failures[1:])
    other = (
        ""
        if tried == 1
        else (
            f" (and {tried - 1} other grasp(s) failed: " + ", ".join(f"{k} x{v}" for k, v in counts.most_common()) + ")"
        )
    )
    rest = len(reachable) - tried
    notes = [f"{out_of_reach} out of reach"] if out_of_reach else []
    if rest:
        notes.append(f"{rest} within reach not tried (max_grasps {planner.config.max_grasps})")
    tail = f"; {', '.join(notes)}" if notes else ""
    raise PlanningError(f"{failures[0]}{other}{tail}")
