"""The place motion: from the current joints to the placement and back out, every segment
within the joint limits and collision-free, or a :class:`PlanningError` that says why.

Given the placement ``T_area_object`` of the object in the area at ``T_base_area`` and the
grasp ``T_object_tcp``, the tool's goal is ``T_base_tcp_goal = T_base_area @ T_area_object @
T_object_tcp``. For each insertion direction in turn (:class:`PlaceConfig`: the configured one,
then the fallbacks), the pre-place pose is the goal withdrawn along it
(:mod:`placebot.motion.planning.insertion`), and for each inverse-kinematics solution of the
pre-place pose, nearest to the current joints first:

1. ``descent``: the tool on the straight line from the pre-place pose to the goal, the joints
   tracking it from that solution (:meth:`InverseKinematics.track`, every ``line_step_m``);
   collision mode ``insert``: the flange, the gripper and the held object checked exactly along
   the whole line (their swept volumes, :mod:`placebot.motion.collision.swept`), the other
   links sampled (:func:`placebot.motion.collision.path.check_path`);
2. ``release``: the goal configuration with the fingers opened to the release width, the object
   left at the placement (mode ``release``);
3. ``retreat``: the same line back out, the object left behind (mode ``release``);
4. ``approach``: the jerk-limited, time-optimal joint move (Ruckig) from the current joints to
   the pre-place configuration, sampled at the controller rate and checked holding the object
   (mode ``carry``).

(Checked in that order, the cheap checks first.) Inverse kinematics is the closed form only
(:meth:`InverseKinematics.solve_all` with ``fallback=False``): an unreachable pose is rejected in
well under a millisecond, so that the caller can go through many ranked placements.

The first attempt that passes is timed: the lines within the slowed ``line_limits``, every
sample of every segment checked against the joint position, velocity, acceleration and jerk
limits. When no attempt passes, the
:class:`PlanningError` names the segment and the reason of the first attempt (the configured
direction, the nearest solution), e.g. ``descent: collision between finger_left_0 and
area:rack-1:peg-_02 at t=0.412 s (distance ..., clearance ..., s=... of the line)``,
``descent: unreachable: ...``, ``approach: joint limit: ...``, and counts the other attempts'
failures by segment and kind, so that the caller can try the next placement.
Bad input (a pose that is not rigid, joints of the wrong length or outside the limits, a shape
of the wrong kind) raises the input's own error instead.
"""

from __future__ import annotations

import logging
import math
import time
from collections import Counter

import numpy as np

from placebot.geometry.transforms import validate_pose
from placebot.motion.collision.path import check_path, swept_pair_mask
from placebot.motion.collision.result import Collision
from placebot.motion.collision.scene import CollisionScene
from placebot.motion.collision.swept import check_translation
from placebot.motion.errors import (
    ConfigurationFlipError,
    JointError,
    MotionError,
    PlaceConfigError,
    PlanningError,
    PositionLimitError,
    TrajectoryError,
    UnreachableError,
)
from placebot.motion.ik import InverseKinematics
from placebot.motion.planning.config import PlaceConfig
from placebot.motion.planning.insertion import placed_vertices_area, preplace_pose, withdrawal_distance_m
from placebot.motion.planning.plan import PlacePlan, Segment
from placebot.motion.robot_model import MAX_GRIPPER_OPENING_M, RobotModel
from placebot.motion.trajectory import JointPath, check_samples, joint_trajectory, sample_times, time_path
from placebot.motion.trajectory.base import Trajectory, TrajectorySamples
from placebot.shapes.base import Grasp, Shape

log = logging.getLogger(__name__)

SCENE_CACHE_SIZE = 8


class _Rejected(Exception):
    """One attempt failed: ``segment`` and ``reason`` (``kind: details``)."""

    def __init__(self, segment: str, kind: str, details: str) -> None:
        # a collision's details already say "collision between ..."
        super().__init__(f"{segment}: {details}" if kind == "collision" else f"{segment}: {kind}: {details}")
        self.segment, self.kind = segment, kind


def _reason(exc: MotionError) -> str:
    """The kind of a failed segment, from the error's class."""
    if isinstance(exc, UnreachableError):
        return "unreachable"
    if isinstance(exc, (JointError, PositionLimitError)):
        return "joint limit"
    if isinstance(exc, ConfigurationFlipError):
        return "configuration flip"
    return "trajectory"


def _details(exc: MotionError) -> str:
    """The error's message without the words its kind already says (a joint error's ``detail``)."""
    return exc.detail if isinstance(exc, JointError) else str(exc)


class PlacePlanner:
    """Plans place motions for ``robot`` with ``config``; keeps the collision scenes of the
    last few (area, object) pairs, so planning the next-ranked placement of the same pair
    does not rebuild them. Not thread-safe."""

    def __init__(self, robot: RobotModel, config: PlaceConfig | None = None) -> None:
        if not isinstance(robot, RobotModel):
            raise PlaceConfigError(f"robot must be a RobotModel, got {type(robot).__name__}")
        if config is not None and not isinstance(config, PlaceConfig):
            raise PlaceConfigError(f"config must be a PlaceConfig, got {type(config).__name__}")
        if not robot.has_gripper:
            raise PlaceConfigError(
                f"the robot model {robot.urdf_path.name} has no gripper (no 'tcp' frame) to place with"
            )
        self.robot = robot
        self.config = config or PlaceConfig()
        self.ik = InverseKinematics(robot)
        self._scenes: dict[tuple[int, int], tuple[Shape, Shape, CollisionScene]] = {}

    def scene(self, area: Shape, obj: Shape) -> CollisionScene:
        """The collision scene of ``area`` and ``obj`` (cached)."""
        key = (id(area), id(obj))
        got = self._scenes.get(key)
        if got is not None and got[0] is area and got[1] is obj:
            return got[2]
        scene = CollisionScene(self.robot, area, obj, config=self.config.collision, cell=self.config.cell)
        if len(self._scenes) >= SCENE_CACHE_SIZE:
            self._scenes.pop(next(iter(self._scenes)))
        self._scenes[key] = (area, obj, scene)
        return scene

    def plan(
        self,
        q_current: object,
        T_base_area: object,
        area: Shape,
        obj: Shape,
        T_area_object: object,
        grasp: Grasp | None = None,
    ) -> PlacePlan:
        """The place motion of ``obj`` (held at ``grasp``, by default its own) from joints
        ``q_current`` (6,) [rad] to the placement ``T_area_object`` (4,4) in ``area`` at
        ``T_base_area`` (4,4); see the module. Raises :class:`PlanningError` when no attempt
        passes."""
        t0 = time.perf_counter()
        robot, cfg = self.robot, self.config
        q0 = robot.check_joints(q_current, "q_current")
        for shape, kind in ((area, "area"), (obj, "object")):
            if not isinstance(shape, Shape) or shape.kind != kind:
                got = shape.kind if isinstance(shape, Shape) else type(shape).__name__
                raise PlaceConfigError(f"the {kind} must be a shape of kind {kind!r}, got {got!r}")
        T_ba = validate_pose(T_base_area, "T_base_area")
        T_ao = validate_pose(T_area_object, "T_area_object")
        if grasp is None and obj.grasp is None:
            raise PlaceConfigError(f"object {obj.name!r} has no grasp; pass a Grasp (T_object_tcp, width_m)")
        grasp = obj.grasp if grasp is None else grasp
        if not isinstance(grasp, Grasp):
            raise PlaceConfigError(f"grasp must be a Grasp (T_object_tcp, width_m), got {type(grasp).__name__}")
        T_ot = validate_pose(grasp.T_object_tcp, "grasp.T_object_tcp")
        scene = self.scene(area, obj)
        scene.set_area_pose(T_ba)
        T_bo = T_ba @ T_ao
        T_goal = T_bo @ T_ot
        release_widths = cfg.release_widths_m(grasp.width_m, MAX_GRIPPER_OPENING_M)
        scene.set_grasp(T_ot, grasp.width_m)
        scene.set_placed_pose(T_bo)
        try:  # the placement itself first: nothing else matters if the arm cannot get there
            self.ik.solve_all(T_goal, "tcp", q0, fallback=False)
        except UnreachableError as exc:
            raise PlanningError(f"descent: unreachable: the placement puts the tool out of reach: {exc}") from None
        verts = placed_vertices_area(obj, T_ao)
        rejected: list[_Rejected] = []
        attempts = 0
        for d in cfg.directions:
            dist = withdrawal_distance_m(
                verts, area.bounds, np.array(d), cfg.collision.clearance_m, cfg.approach_m, cfg.max_approach_m
            )
            T_pre = preplace_pose(T_goal, T_ba, np.array(d), dist)
            try:
                sols = self.ik.solve_all(T_pre, "tcp", q0, fallback=False)[: cfg.max_ik_solutions]
            except UnreachableError as exc:
                attempts += 1
                rejected.append(
                    _Rejected(
                        "approach",
                        "unreachable",
                        f"the pre-place pose {dist:.3f} m along {np.round(d, 3).tolist()} (area frame): {exc}",
                    )
                )
                continue
            n = max(1, math.ceil(dist / cfg.line_step_m - 1e-9))
            line = np.repeat(T_pre[None], n + 1, axis=0)
            line[:, :3, 3] = T_pre[:3, 3] + np.linspace(0.0, 1.0, n + 1)[:, None] * (T_goal[:3, 3] - T_pre[:3, 3])
            failed_geometry: dict[tuple[float, ...], _Rejected] = {}
            sweeps: dict[object, _Rejected | None] = {}  # the tool's sweeps are the same for every solution
            for q_pre in sols:
                attempts += 1
                key = tuple(np.round(np.mod(q_pre + math.pi, 2 * math.pi), 6).tolist())
                if key in failed_geometry:  # a 2 pi equivalent of a pre-place pose whose line failed
                    rejected.append(failed_geometry[key])
                    continue
                try:
                    qs, release_w = self._line(
                        scene, line, q_pre, T_goal[:3, 3] - T_pre[:3, 3], release_widths, grasp.width_m, sweeps
                    )
                except _Rejected as r:
                    failed_geometry[key] = r
                    rejected.append(r)
                    continue
                try:
                    approach = self._approach(scene, q0, q_pre, grasp.width_m)
                except _Rejected as r:
                    rejected.append(r)
                    continue
                plan = self._build(approach, qs, q0, T_goal, T_pre, d, dist, grasp, release_w, attempts, t0)
                log.info(
                    "place plan: %d attempt(s), %.3f s of motion, %.1f ms",
                    attempts,
                    plan.duration_s,
                    1e3 * plan.planning_time_s,
                )
                return plan
        raise PlanningError(self._summary(rejected))

    # ------------------------------------------------------------------ the segments
    def _line(
        self,
        scene: CollisionScene,
        line: np.ndarray,
        q_pre: np.ndarray,
        delta: np.ndarray,
        release_widths: tuple[float, ...],
        grasp_w: float,
        sweeps: dict[object, _Rejected | None],
    ) -> tuple[np.ndarray, float]:
        """The descent's joint samples (N+1,6), checked for the descent, and the first release
        opening [m] with which the release and the retreat are clear; :class:`_Rejected` otherwise.
        ``sweeps`` keeps the straight-line sweeps of the tool and the object (the same for every
        joint solution of the line) by mode and opening."""
        cfg = self.config
        tracked: list[np.ndarray] = []

        def joints() -> np.ndarray:
            if not tracked:
                try:
                    tracked.append(self.ik.track(line, q_pre, "tcp", cfg.max_line_joint_step_rad))
                except MotionError as exc:
                    raise _Rejected("descent", _reason(exc), _details(exc)) from None
            return tracked[0]

        def sweep(key: object, segment: str, q_start: np.ndarray, d: np.ndarray, mode: str, back: bool) -> None:
            if key not in sweeps:
                hit = check_translation(scene, q_start, d, mode)
                sweeps[key] = (
                    None
                    if hit is None
                    else _Rejected(
                        segment, "collision", self._where(hit, joints()[::-1] if back else joints(), s_of(joints()))
                    )
                )
            rejected = sweeps[key]
            if rejected is not None:
                raise rejected

        def s_of(qs: np.ndarray) -> np.ndarray:
            return np.linspace(0.0, 1.0, len(qs))

        scene.set_opening(grasp_w)
        sweep("insert", "descent", q_pre, delta, "insert", back=False)
        qs = joints()
        s = s_of(qs)
        hit = check_path(scene, qs, "insert", s, ~swept_pair_mask(scene, "insert"))
        if hit is not None:
            raise _Rejected("descent", "collision", self._where(hit, qs, s))
        first: _Rejected | None = None
        back = qs[::-1]
        try:
            for w in release_widths:
                scene.set_opening(w)
                hit = check_path(scene, qs[-1:], "release")
                if hit is not None:
                    first = first or _Rejected(
                        "release", "collision", f"{hit.describe()} with the fingers {w * 1e3:.1f} mm apart"
                    )
                    continue
                try:
                    sweep(("release", w), "retreat", qs[-1], -delta, "release", back=True)
                except _Rejected as r:
                    first = first or r
                    continue
                hit = check_path(scene, back, "release", s, ~swept_pair_mask(scene, "release"))
                if hit is not None:
                    first = first or _Rejected("retreat", "collision", self._where(hit, back, s))
                    continue
                return qs, w
        finally:
            scene.set_opening(grasp_w)
        assert first is not None
        raise first

    def _where(self, hit: Collision, qs: np.ndarray, s: np.ndarray) -> str:
        """The collision's message with its time on the line's timing (from the path parameter)."""
        s_hit = hit.s if hit.s is not None else hit.t_s  # check_path got s as its "times"
        timing = time_path(JointPath(qs), self.config.line_limits()).timing
        smp = timing.sample(self.config.limits.rate_hz)
        t_hit = float(np.interp(s_hit, smp.q[:, 0], smp.t)) if s_hit is not None else None
        located = Collision(hit.first, hit.second, hit.distance_m, hit.clearance_m, hit.index, t_hit, s_hit, hit.q)
        text = located.describe()
        return text if s_hit is None else f"{text[:-1]}, s={s_hit:.3f} of the line)"

    def _approach(self, scene: CollisionScene, q0: np.ndarray, q_pre: np.ndarray, grasp_w: float) -> Trajectory:
        lim, robot = self.config.limits, self.robot
        try:
            traj = joint_trajectory(q0, q_pre, lim, q_min=robot.limits.lower, q_max=robot.limits.upper)
        except MotionError as exc:
            raise _Rejected("approach", _reason(exc), str(exc)) from None
        smp = traj.sample(lim.rate_hz)
        scene.set_opening(grasp_w)
        hit = check_path(scene, smp.q, "carry", smp.t)
        if hit is not None:
            raise _Rejected("approach", "collision", hit.describe())
        return traj

    def _build(
        self,
        approach: Trajectory,
        qs: np.ndarray,
        q0: np.ndarray,
        T_goal: np.ndarray,
        T_pre: np.ndarray,
        d: tuple[float, ...],
        dist: float,
        grasp: Grasp,
        release_w: float,
        attempts: int,
        t0: float,
    ) -> PlacePlan:
        cfg, robot = self.config, self.robot
        rate = cfg.limits.rate_hz
        line_lim = cfg.line_limits()
        lo, hi = robot.limits.lower, robot.limits.upper
        descent = time_path(JointPath(qs), line_lim)
        retreat = time_path(JointPath(qs[::-1].copy()), line_lim)
        q_goal = qs[-1]
        t_rel = sample_times(cfg.release_dwell_s, rate)
        still = np.zeros((len(t_rel), 6))
        release = TrajectorySamples(t_rel, np.repeat(q_goal[None], len(t_rel), axis=0), still, still, still)
        parts = [
            ("approach", "joint", approach.sample(rate), None),
            ("descent", "cartesian", descent.sample(rate), None),
            ("release", "gripper", release, release_w),
            ("retreat", "cartesian", retreat.sample(rate), None),
        ]
        segments, start = [], 0.0
        for name, kind, smp, width in parts:
            try:
                check_samples(smp, cfg.limits, lo, hi)
            except TrajectoryError as exc:  # a safety net: the timings are within the limits by construction
                raise PlanningError(f"{name}: joint limit: {exc}") from exc
            segments.append(Segment(name, kind, start, smp, width))
            start += float(smp.t[-1])
        return PlacePlan(
            segments=tuple(segments),
            joint_names=robot.joint_names,
            rate_hz=float(rate),
            q_start=q0.copy(),
            q_final=segments[-1].samples.q[-1].copy(),
            T_base_tcp_goal=T_goal,
            T_base_tcp_preplace=T_pre,
            insertion_direction=np.array(d),
            approach_distance_m=float(dist),
            grasp_width_m=float(grasp.width_m),
            release_width_m=float(release_w),
            attempts=attempts,
            planning_time_s=time.perf_counter() - t0,
            grasp_name=grasp.name,
        )

    @staticmethod
    def _summary(rejected: list[_Rejected]) -> str:
        if not rejected:
            return "no place motion: no insertion direction to try"
        first = str(rejected[0])
        if len(rejected) == 1:
            return first
        counts = Counter(f"{r.segment} {r.kind}" for r in rejected[1:])
        other = ", ".join(f"{k} x{v}" for k, v in counts.most_common())
        return f"{first} (and {len(rejected) - 1} other attempt(s) failed: {other})"


def plan_place(
    robot: RobotModel,
    q_current: object,
    T_base_area: object,
    area: Shape,
    obj: Shape,
    T_area_object: object,
    grasp: Grasp | None = None,
    config: PlaceConfig | None = None,
) -> PlacePlan:
    """The place motion of ``obj`` held at ``grasp`` (default: the object's own) from joints
    ``q_current`` (6,) [rad] into the placement ``T_area_object`` of ``area`` at ``T_base_area``
    (the module explains the segments and the checks). Raises :class:`PlanningError` (the
    segment and the reason) when it cannot be planned; bad input raises its own error. For
    many placements of the same pair use one :class:`PlacePlanner`, which keeps the scene."""
    return PlacePlanner(robot, config).plan(q_current, T_base_area, area, obj, T_area_object, grasp)
