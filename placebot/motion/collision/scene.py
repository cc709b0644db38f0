"""The collision scene of one place motion: the arm, the table, the placing area and the held
(or just released) object in one Pinocchio ``GeometryModel`` checked with coal.

Collision objects (names as they appear in messages):

- the arm's, from the URDF (``base_link_0``, ``link_1_0`` .. ``link_6_0``, ``gripper_base_0``,
  ``finger_left_0``, ``finger_right_0``); the fingers are placed at the gripper's current
  opening (:meth:`CollisionScene.set_opening`);
- ``table``: a box below the plane z = 0 of the base frame (:class:`CellLayout`);
- ``area:<area>:<part>``: the area's convex parts, static, at ``T_base_area``;
- ``held:<object>:<part>``: the object's convex parts on the last joint, at
  ``T_tcp_object = inv(grasp.T_object_tcp)`` from the ``tcp`` frame;
- ``placed:<object>:<part>``: the same parts, static, where the object was released.

Pairs, by category, and the clearance [m] each needs in each mode (``-``: not checked):

============== ======================= ====== ====== ======= =======
category       objects                 free   carry  insert  release
============== ======================= ====== ====== ======= =======
self           arm - arm (non-adjacent) self   self   self    self
robot-table    moving arm - table      clear  clear  clear   clear
robot-area     arm - area              clear  clear  clear   clear
finger-table   fingers - table         clear  clear  finger  finger
finger-area    fingers - area          clear  clear  finger  finger
held-robot     held - arm not on j6    -      self   self    -
held-table     held - table            -      clear  contact -
held-area      held - area             -      clear  contact -
placed-robot   placed - moving arm     -      -      -       release
============== ======================= ====== ====== ======= =======

(``self`` = ``self_clearance_m``, ``clear`` = ``clearance_m``, ``finger`` =
``finger_clearance_m``, ``contact`` =
``contact_clearance_m``, ``release`` = ``release_clearance_m``; see
:class:`CollisionConfig`). ``free``: the arm alone; ``carry``: holding the object away from
the placement (the approach); ``insert``: holding it on the line into the placement, where it
may come within ``contact_clearance_m`` of the area and the table; ``release``: the object
released at the placement, the gripper opening and retreating. Which of the arm's own pairs
are checked: :mod:`placebot.motion.collision.pairs`. Objects that are both static (the base,
the table, the area, the placed object) are not paired; :meth:`CollisionScene.set_area_pose`
checks once that the area neither intersects the robot's base nor sinks into the table.

A scene keeps Pinocchio data; it is not thread-safe. Build it once per area and object and
move the area with :meth:`~CollisionScene.set_area_pose`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from placebot.errors import choices
from placebot.geometry.transforms import invert, validate_pose
from placebot.motion.chain_fk import ChainFK
from placebot.motion.collision.cell import CellLayout
from placebot.motion.collision.config import MAX_PENETRATION_M, CollisionConfig
from placebot.motion.collision.convex import convex_from_part, local_aabb, shape_vertices
from placebot.motion.collision.pairs import self_pairs
from placebot.motion.collision.result import Collision
from placebot.motion.errors import CollisionConfigError, CollisionError
from placebot.motion.robot_model import MAX_GRIPPER_OPENING_M, RobotModel
from placebot.shapes.base import Shape

log = logging.getLogger(__name__)

MODES: tuple[str, ...] = ("free", "carry", "insert", "release")
CATEGORIES: tuple[str, ...] = (
    "self",
    "robot-table",
    "robot-area",
    "finger-table",
    "finger-area",
    "held-robot",
    "held-table",
    "held-area",
    "placed-robot",
)
HOLDING_MODES = ("carry", "insert")
DEFAULT_CELL = CellLayout()


@dataclass(frozen=True)
class ModePairs:
    """The pairs a mode checks: indices into the model's collision pairs ``pair_ids`` (P,),
    their objects ``first``/``second`` (P,) (indices into the collision model) and the
    clearance each needs ``clearance_m`` (P,) [m]."""

    pair_ids: np.ndarray
    first: np.ndarray
    second: np.ndarray
    clearance_m: np.ndarray


@dataclass(frozen=True)
class GeometryTable:
    """Per collision object: its parent joint (G,), its placement in that joint's frame
    (G,4,4), its local bounding box (G,2,3) [m], its bounding box in the parent joint's frame
    as centre and half sizes (G,3) each [m], and whether it is static (on the base)."""

    parent_joint: np.ndarray
    placement: np.ndarray
    local_aabb: np.ndarray
    joint_centre: np.ndarray
    joint_half: np.ndarray
    static: np.ndarray


def _unique(name: str, taken: set[str]) -> str:
    out, k = name, 1
    while out in taken:
        out, k = f"{name}#{k}", k + 1
    taken.add(out)
    return out


class CollisionScene:
    """The arm, the table (``cell``; None: no table), the placing ``area`` and the held object
    ``obj`` (both optional) as one Pinocchio collision model, with the clearances of ``config``.

    Before a check: :meth:`set_area_pose` (with an area), :meth:`set_grasp` (to hold the
    object: modes ``carry`` and ``insert``), :meth:`set_placed_pose` (for ``release``)."""

    def __init__(
        self,
        robot: RobotModel,
        area: Shape | None = None,
        obj: Shape | None = None,
        *,
        config: CollisionConfig | None = None,
        cell: CellLayout | None = DEFAULT_CELL,
    ) -> None:
        if not isinstance(robot, RobotModel):
            raise CollisionConfigError(f"robot must be a RobotModel, got {type(robot).__name__}")
        for shape, kind in ((area, "area"), (obj, "object")):
            if shape is not None and (not isinstance(shape, Shape) or shape.kind != kind):
                got = shape.kind if isinstance(shape, Shape) else type(shape).__name__
                raise CollisionConfigError(f"the {kind} must be a shape of kind {kind!r}, got {got!r}")
        if config is not None and not isinstance(config, CollisionConfig):
            raise CollisionConfigError(f"config must be a CollisionConfig, got {type(config).__name__}")
        if cell is not None and not isinstance(cell, CellLayout):
            raise CollisionConfigError(f"cell must be a CellLayout or None, got {type(cell).__name__}")
        self.robot = robot
        self.area = area
        self.obj = obj
        self.config = config or CollisionConfig()
        self.cell = cell
        self.model = robot.model
        self.data = robot.model.createData()
        self.chain = ChainFK(robot.model)
        self.last_joint = robot.model.njoints - 1
        gm = robot.collision_model.copy()
        self.geometry_model = gm
        taken = {g.name for g in gm.geometryObjects}
        self.robot_ids = list(range(gm.ngeoms))
        self.finger_ids = [i for i in self.robot_ids if gm.geometryObjects[i].name in robot.finger_axes]
        ident = pin.SE3.Identity()

        def add(name: str, joint: int, frame: int, geometry: coal.CollisionGeometry, M: pin.SE3 = ident) -> int:
            return gm.addGeometryObject(pin.GeometryObject(_unique(name, taken), joint, frame, M, geometry))

        self.table_ids: list[int] = []
        if cell is not None:
            box = coal.Box(*(2.0 * cell.half_extents_m))
            self.table_ids.append(add("table", 0, 0, box, pin.SE3(cell.T_base_table)))
        self.area_ids: list[int] = []
        self.held_ids: list[int] = []
        self.placed_ids: list[int] = []
        if area is not None:
            self.area_ids = [
                add(f"area:{area.name}:{p.name or f'part_{k}'}", 0, 0, convex_from_part(p))
                for k, p in enumerate(area.parts)
            ]
        if obj is not None:
            tcp = robot.frame_id("tcp") if "tcp" in robot.frame_names else robot.frame_id("tool0")
            parts = [convex_from_part(p) for p in obj.parts]
            names = [p.name or f"part_{k}" for k, p in enumerate(obj.parts)]
            self.held_ids = [add(f"held:{obj.name}:{n}", self.last_joint, tcp, c) for n, c in zip(names, parts)]
            self.placed_ids = [add(f"placed:{obj.name}:{n}", 0, 0, c) for n, c in zip(names, parts)]
        self.names: tuple[str, ...] = tuple(g.name for g in gm.geometryObjects)
        joints = np.array([g.parentJoint for g in gm.geometryObjects])
        self._static = joints == 0
        self.static_group = np.zeros(gm.ngeoms, dtype=int)
        """(G,) per object: 0 moving, 1 the robot's base, 2 the table, 3 the area, 4 the released object."""
        self.static_group[self._static] = 1
        self.static_group[self.table_ids] = 2
        self.static_group[self.area_ids] = 3
        self.static_group[self.placed_ids] = 4
        # pairs by category
        self.self_pair_table = self_pairs(robot.model, robot.collision_model)
        moving_robot = [i for i in self.robot_ids if not self._static[i]]
        pairs: list[tuple[int, int, str]] = [(p.first, p.second, "self") for p in self.self_pair_table if p.checked]
        fingers = set(self.finger_ids)
        pairs += [
            (i, t, "finger-table" if i in fingers else "robot-table") for i in moving_robot for t in self.table_ids
        ]
        pairs += [(i, a, "finger-area" if i in fingers else "robot-area") for i in moving_robot for a in self.area_ids]
        not_on_last = [i for i in self.robot_ids if joints[i] != self.last_joint]
        pairs += [(i, h, "held-robot") for h in self.held_ids for i in not_on_last]
        pairs += [(h, t, "held-table") for h in self.held_ids for t in self.table_ids]
        pairs += [(h, a, "held-area") for h in self.held_ids for a in self.area_ids]
        pairs += [(i, p, "placed-robot") for p in self.placed_ids for i in moving_robot]
        for a, b, _ in pairs:
            gm.addCollisionPair(pin.CollisionPair(int(a), int(b)))
        self.pair_category: tuple[str, ...] = tuple(c for _, _, c in pairs)
        self._pair_objects = np.array([(a, b) for a, b, _ in pairs], dtype=int).reshape(-1, 2)
        self._datas: dict[str, pin.GeometryData] = {}
        self._mode_pairs: dict[str, ModePairs] = {}
        for mode in MODES:
            gd = gm.createData()
            gd.deactivateAllCollisionPairs()
            requests = gd.collisionRequests
            ids, margins = [], []
            for k, cat in enumerate(self.pair_category):
                m = self._clearance(cat, mode)
                if m is None:
                    continue
                gd.activateCollisionPair(k)
                requests[k].security_margin = m
                ids.append(k)
                margins.append(m)
            ids_a = np.array(ids, dtype=int)
            self._datas[mode] = gd
            self._mode_pairs[mode] = ModePairs(
                ids_a, self._pair_objects[ids_a, 0], self._pair_objects[ids_a, 1], np.array(margins, dtype=float)
            )
        self._local_aabb = np.stack([local_aabb(g.geometry) for g in gm.geometryObjects])
        self._vertices: dict[int, np.ndarray] = {}
        self._table: GeometryTable | None = None
        self._reach: dict[str, np.ndarray] = {}
        self.T_base_area: np.ndarray | None = None
        self.T_object_tcp: np.ndarray | None = None
        self.T_base_placed: np.ndarray | None = None
        self.opening_m = robot.gripper_opening_m
        log.debug("collision scene: %d objects, %d pairs", gm.ngeoms, len(pairs))

    # ------------------------------------------------------------------ set-up
    def _clearance(self, category: str, mode: str) -> float | None:
        c = self.config
        if category == "self":
            return c.self_clearance_m
        if category in ("robot-table", "robot-area"):
            return c.clearance_m
        if category in ("finger-table", "finger-area"):
            return c.finger_clearance_m if mode in ("insert", "release") else c.clearance_m
        if category == "held-robot":
            return c.self_clearance_m if mode in HOLDING_MODES else None
        if category in ("held-table", "held-area"):
            return {"carry": c.clearance_m, "insert": c.contact_clearance_m}.get(mode)
        if category == "placed-robot":
            return c.release_clearance_m if mode == "release" else None
        raise CollisionConfigError(f"unknown pair category {category!r}; valid: {choices(CATEGORIES)}")

    def _changed(self, ids: list[int]) -> None:
        """Objects ``ids`` were moved on their joints: refresh their rows of the geometry table."""
        self._reach.clear()
        if self._table is None:
            return
        tab = self._table
        objs = self.geometry_model.geometryObjects
        for i in ids:
            P = objs[i].placement.homogeneous
            v = self.vertices(i) @ P[:3, :3].T + P[:3, 3]
            lo, hi = v.min(axis=0), v.max(axis=0)
            tab.placement[i] = P
            tab.joint_centre[i] = (lo + hi) / 2.0
            tab.joint_half[i] = (hi - lo) / 2.0

    def set_area_pose(self, T_base_area: object) -> None:
        """Put the area at ``T_base_area`` (4,4) in the base frame. Raises ``PoseError`` for a
        pose that is not a finite rigid transform and :class:`CollisionError` when the area
        intersects the robot's base or sinks more than 1 mm into the table."""
        if self.area is None:
            raise CollisionConfigError("this scene has no placing area")
        T = validate_pose(T_base_area, "T_base_area")
        if self.T_base_area is not None and np.array_equal(T, self.T_base_area):
            return
        gm = self.geometry_model
        for i in self.area_ids:
            gm.geometryObjects[i].placement = pin.SE3(T)
        self.T_base_area = None
        self._changed(self.area_ids)
        base = [i for i in self.robot_ids if self._static[i]]
        for others, floor, what in (
            (base, 0.0, "intersects the robot's base"),
            (self.table_ids, -MAX_PENETRATION_M, "sinks into the table"),
        ):
            for o in others:
                for a in self.area_ids:
                    d = self._static_distance(o, a)
                    if d < floor:
                        raise CollisionError(
                            f"the area at T_base_area {what}: {self.names[a]} and {self.names[o]} are "
                            f"{-d * 1000:.1f} mm into each other; areas stand on the table, its top at z = 0 of the "
                            "base frame, clear of the robot"
                        )
        self.T_base_area = T.copy()

    def _static_distance(self, i: int, j: int) -> float:
        gm = self.geometry_model
        gi, gj = gm.geometryObjects[i], gm.geometryObjects[j]
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        req.enable_signed_distance = True
        coal.distance(
            gi.geometry,
            coal.Transform3s(gi.placement.homogeneous[:3, :3], gi.placement.translation),
            gj.geometry,
            coal.Transform3s(gj.placement.homogeneous[:3, :3], gj.placement.translation),
            req,
            res,
        )
        return float(res.min_distance)

    def set_grasp(self, T_object_tcp: object, width_m: float) -> None:
        """Hold the object at the grasp ``T_object_tcp`` (4,4), the fingers ``width_m`` [m] apart."""
        if self.obj is None:
            raise CollisionConfigError("this scene has no object to hold")
        T = validate_pose(T_object_tcp, "T_object_tcp")
        self.set_opening(width_m)
        frame = self.model.frames[self.geometry_model.geometryObjects[self.held_ids[0]].parentFrame]
        M = frame.placement * pin.SE3(invert(T))  # T_joint_tcp @ T_tcp_object
        if self.T_object_tcp is not None and np.array_equal(T, self.T_object_tcp):
            return
        gm = self.geometry_model
        for i in self.held_ids:
            gm.geometryObjects[i].placement = M
        self.T_object_tcp = None
        self._changed(self.held_ids)
        # the held object is not checked against the bodies it hangs with (same joint); a grasp
        # must not put it inside the gripper's body or the flange (the fingers may touch it)
        body = [
            i
            for i in self.robot_ids
            if gm.geometryObjects[i].parentJoint == self.last_joint and i not in self.finger_ids
        ]
        for b in body:
            for h in self.held_ids:
                d = self._static_distance(b, h)  # both on the last joint: their relative pose is fixed
                if d < 0.0:
                    raise CollisionError(
                        f"the grasp puts the object inside the gripper: {self.names[h]} and {self.names[b]} are "
                        f"{-d * 1000:.1f} mm into each other; a grasp may touch the fingers, not the gripper's body"
                    )
        self.T_object_tcp = T.copy()

    def set_placed_pose(self, T_base_object: object) -> None:
        """Leave the released object at ``T_base_object`` (4,4) (mode ``release``)."""
        if self.obj is None:
            raise CollisionConfigError("this scene has no object")
        T = validate_pose(T_base_object, "T_base_object")
        for i in self.placed_ids:
            self.geometry_model.geometryObjects[i].placement = pin.SE3(T)
        self.T_base_placed = T.copy()
        self._changed(self.placed_ids)

    def set_opening(self, opening_m: float) -> None:
        """Put the fingers ``opening_m`` [m] apart (0 .. 0.05)."""
        ok = isinstance(opening_m, (int, float)) and not isinstance(opening_m, bool) and math.isfinite(opening_m)
        if not (ok and 0.0 <= opening_m <= MAX_GRIPPER_OPENING_M):
            raise CollisionConfigError(
                f"gripper opening must be a number of metres in [0, {MAX_GRIPPER_OPENING_M}], got {opening_m!r}"
            )
        if opening_m == self.opening_m:
            return
        gm = self.geometry_model
        for i in self.finger_ids:
            gm.geometryObjects[i].placement = self.robot.finger_placement(gm.geometryObjects[i].name, float(opening_m))
        self.opening_m = float(opening_m)
        self._changed(self.finger_ids)

    # ------------------------------------------------------------------ queries
    def mode_pairs(self, mode: str) -> ModePairs:
        """The pairs ``mode`` checks (see the module's table); the scene must be ready for it."""
        self._ready(mode)
        return self._mode_pairs[mode]

    def geometry_data(self, mode: str) -> pin.GeometryData:
        """Pinocchio's geometry data of ``mode`` (its pairs active, with their clearances)."""
        self._ready(mode)
        return self._datas[mode]

    def _ready(self, mode: str) -> None:
        if mode not in MODES:
            raise CollisionConfigError(f"unknown collision mode {mode!r}; valid: {choices(MODES)}")
        if self.area is not None and self.T_base_area is None:
            raise CollisionConfigError("set the area's pose (set_area_pose) before checking")
        if mode in HOLDING_MODES and self.obj is not None and self.T_object_tcp is None:
            raise CollisionConfigError(f"mode {mode!r} holds the object: set the grasp (set_grasp) first")
        if mode == "release" and self.obj is not None and self.T_base_placed is None:
            raise CollisionConfigError("mode 'release' needs the released object's pose (set_placed_pose) first")

    def geometry_table(self) -> GeometryTable:
        """Parent joints, placements, local bounds and static flags of all collision objects."""
        if self._table is None:
            objs = self.geometry_model.geometryObjects
            placement = np.stack([g.placement.homogeneous for g in objs])
            lo, hi = np.empty((len(objs), 3)), np.empty((len(objs), 3))
            for i, P in enumerate(placement):
                v = self.vertices(i) @ P[:3, :3].T + P[:3, 3]
                lo[i], hi[i] = v.min(axis=0), v.max(axis=0)
            self._table = GeometryTable(
                parent_joint=np.array([g.parentJoint for g in objs], dtype=int),
                placement=placement,
                local_aabb=self._local_aabb,
                joint_centre=(lo + hi) / 2.0,
                joint_half=(hi - lo) / 2.0,
                static=self._static,
            )
        return self._table

    def vertices(self, index: int) -> np.ndarray:
        """Points (V,3) [m] of collision object ``index`` in its own frame whose hull contains it."""
        v = self._vertices.get(index)
        if v is None:
            v = shape_vertices(self.geometry_model.geometryObjects[index].geometry, self.config.cylinder_sides)
            self._vertices[index] = v
        return v

    def reach_bounds(self, mode: str) -> np.ndarray:
        """Per joint i (6,): a bound [m] on the distance from joint i's origin of any point of the
        objects it moves in ``mode`` (the arm and, when holding, the object), whatever the
        configuration: turning joint i by ``dq`` [rad] moves no point more than ``R_i |dq|``."""
        got = self._reach.get(mode)
        if got is not None:
            return got
        tab = self.geometry_table()
        objs = [i for i in self.robot_ids if not tab.static[i]]
        if mode in HOLDING_MODES:
            objs += self.held_ids
        offsets = np.array(
            [np.linalg.norm(self.model.jointPlacements[k].translation) for k in range(self.model.njoints)]
        )
        # the farthest point of each object's box (in its joint's frame) from the joint's origin
        ext = np.linalg.norm(np.abs(tab.joint_centre[objs]) + tab.joint_half[objs], axis=1)
        R = np.zeros(self.model.njoints - 1)
        for g, e in zip(objs, ext.tolist()):
            j = int(tab.parent_joint[g])
            for i in range(1, j + 1):  # a serial chain: joint i moves every object on joints i .. n
                R[i - 1] = max(R[i - 1], float(offsets[i + 1 : j + 1].sum()) + e)
        self._reach[mode] = R
        return R

    def check(self, q: object, mode: str) -> list[Collision]:
        """Every pair of ``mode`` closer than its clearance at joints ``q`` (6,) [rad] (checked
        against the joint limits), in pair order; empty when the configuration is free.
        Pinocchio's ``computeCollisions`` over the mode's pairs, then ``computeDistance`` of
        the colliding ones for the message."""
        Q = self.robot.check_joints(q)
        gd = self.geometry_data(mode)
        gm = self.geometry_model
        pin.computeCollisions(self.model, self.data, gm, gd, Q, False)
        out = []
        for k in self._mode_pairs[mode].pair_ids.tolist():
            if gd.collisionResults[k].isCollision():
                out.append(self.collision_of(int(k), mode, q=Q))
        return out

    def collision_of(self, pair_id: int, mode: str, **where: object) -> Collision:
        """The :class:`Collision` of pair ``pair_id`` with its distance at the placements last
        computed in ``mode``'s data; ``where`` fills ``index``, ``t_s``, ``s``, ``q``."""
        gd = self._datas[mode]
        d = float(pin.computeDistance(self.geometry_model, gd, pair_id).min_distance)
        a, b = self._pair_objects[pair_id]
        return Collision(self.names[a], self.names[b], d, float(gd.collisionRequests[pair_id].security_margin), **where)  # type: ignore[arg-type]

    def clearances(self, q: object, mode: str) -> list[dict]:
        """The signed distance [m] of every pair of ``mode`` at ``q`` (6,) [rad], with its
        category and clearance, nearest first."""
        Q = self.robot.check_joints(q)
        gd = self.geometry_data(mode)
        pin.computeDistances(self.model, self.data, self.geometry_model, gd, Q)
        rows = []
        for k in self._mode_pairs[mode].pair_ids.tolist():
            a, b = self._pair_objects[k]
            rows.append(
                {
                    "first": self.names[a],
                    "second": self.names[b],
                    "category": self.pair_category[k],
                    "distance_m": float(gd.distanceResults[k].min_distance),
                    "clearance_m": float(gd.collisionRequests[k].security_margin),
                }
            )
        rows.sort(key=lambda r: r["distance_m"])
        return rows
