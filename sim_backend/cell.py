"""The simulated cell: a PyBullet world with the Viper s850 and its gripper, the table it stands
on, one placing area and the held object, stepped at a fixed physics rate.

- **The world** is the robot's base frame (z up, the base at the origin on the table top):
  the arm from ``robot/urdf/viper_s850_gripper.urdf`` with a fixed base; the table, a box
  whose top is z = 0 (``table_size_m``, ``table_center_m``, ``table_height_m``), on a floor
  at ``-table_height_m``; the placing area, a static body at ``T_base_area``; the object, a
  free rigid body with its exact mass and inertia (both built by
  :class:`placebot.physics.world.PhysicsWorld`, as the stability labels are).
- **The arm** is position-controlled: each physics step every joint's motor is asked to be
  where the running trajectory is now and to move at the velocity that reaches the
  trajectory's next point at the end of the step (PyBullet's motor, with the URDF's
  efforts as force limits); idle, the joints hold where they are. A trajectory
  (:class:`sim_backend.follower.TrajectoryFollower`) is ``done`` once every joint is within
  ``goal_tolerance_rad`` of the last waypoint, ``failed`` when a joint lags its target by
  more than ``max_following_error_rad`` (a collision that stalls it) or never reaches the
  goal within ``goal_timeout_s``, ``stopped`` when a stop brought it to rest along its path.
- **The gripper** (:class:`sim_backend.gripper_model.GripperModel`) moves its plates at
  ``gripper_speed_m_s``; the finger joints follow. The object is held by a fixed
  constraint between the tcp and the object, made when the closing plates reach the object
  lying between them at one of its grasps (``Shape.grasps``), and at start-up, where the
  object is in the hand at the configured grasp (``[sim] grasp``, the object's own by
  default); :meth:`SimCell.hold` hands it over again in any of its grasps, as an operator
  would. It is removed when the plates open past its width: then
  the object falls or settles under physics, and :class:`sim_backend.judge.SettleWatcher`
  judges where it came to rest. The plates themselves never touch the object (their
  contacts with it are filtered out); while it is held nothing of the robot does, after the
  release the arm's links (not the gripper) collide with it again.

A :class:`SimCell` is not thread-safe: one thread steps it (the node holds a lock).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from placebot.devices.arm import JointState
from placebot.devices.gripper import GripperState
from placebot.devices.trajectory import JointTrajectory
from placebot.devices.trajectory_check import check_trajectory
from placebot.errors import choices
from placebot.geometry.errors import PoseError
from placebot.geometry.primitives import box_between
from placebot.geometry.transforms import (
    invert,
    make_pose,
    matrix_from_quat,
    quat_from_matrix,
    rotation_angle,
    validate_pose,
)
from placebot.motion.errors import JointError
from placebot.motion.limits import VIPER_S850_JOINT_NAMES, JointLimits
from placebot.motion.limits_config import MotionLimits
from placebot.motion.robot_model import FINGER_JOINTS, default_urdf_path
from placebot.physics._pybullet import pb
from placebot.physics.config import PhysicsConfig
from placebot.physics.world import Body, PhysicsWorld
from placebot.shapes.base import Grasp, Shape
from placebot.shapes.errors import ShapeError
from sim_backend.config import SimConfig
from sim_backend.errors import CellError, CommandError
from sim_backend.follower import StepTarget, TrajectoryFollower
from sim_backend.gripper_model import GripperModel
from sim_backend.judge import Outcome, SettleWatcher

log = logging.getLogger(__name__)

POSITION_GAIN = 0.5
"""The motors' position gain: the share of a position error corrected per step."""
VELOCITY_GAIN = 1.0
CONSTRAINT_MAX_FORCE_N = 2000.0
"""The fixed constraint that holds the object is this strong [N] (the object weighs < 1 kg)."""
GRASP_POSITION_TOL_M = 0.01
GRASP_ROTATION_TOL_DEG = 15.0
"""Closing plates grip the object when it lies within these of one of its grasps relative to the tcp."""
GRIPPER_LINKS: tuple[str, ...] = ("tool0", "gripper_base", "tcp", "finger_left", "finger_right")
TCP_LINK = "tcp"


@dataclass(frozen=True)
class TrajectoryEvent:
    """A change of the running trajectory: ``state`` ``executing`` (it started), ``done``,
    ``failed`` or ``stopped`` (with a ``message``); ``progress`` in [0, 1]; ``stamp_s`` [s,
    sim time]."""

    trajectory_id: str
    state: str
    stamp_s: float
    progress: float
    message: str = ""


@dataclass
class StepEvents:
    """What one step changed: trajectory events, whether the gripper's plates stopped, and
    whether a released object has just settled."""

    trajectory: list[TrajectoryEvent]
    gripper_arrived: bool = False
    object_settled: bool = False


def _pose(pos: Any, quat: Any) -> np.ndarray:
    return make_pose(matrix_from_quat(quat), pos)


def table_shape(size_m: tuple[float, ...], center_m: tuple[float, ...], height_m: float) -> Shape:
    """The table as a static shape: a box whose top is the z = 0 plane [m]."""
    cx, cy = center_m
    sx, sy = size_m
    part = box_between((cx - sx / 2, cy - sy / 2, -height_m), (cx + sx / 2, cy + sy / 2, 0.0), "table")
    return Shape(
        name="table",
        kind="area",
        parts=(part,),
        params={"size_m": list(size_m), "center_m": list(center_m), "height_m": height_m},
        frame="the robot's base frame; the top at z = 0",
        source="sim",
    )


class SimCell:
    """The cell, built from ``config``: ``obj`` held at its grasp, ``area`` at ``T_base_area``
    (4,4). ``area_name`` is the configured name reported in the ground truth (the shape's by
    default)."""

    def __init__(
        self,
        config: SimConfig,
        obj: Shape,
        area: Shape,
        T_base_area: np.ndarray,
        area_name: str | None = None,
        urdf_path: str | None = None,
    ) -> None:
        if obj.kind != "object" or obj.grasp is None:
            raise CellError(
                f"the cell holds an object at its grasp; {obj.kind} {obj.name!r} has no grasp (use a database object)"
            )
        try:
            self.held_grasp: Grasp = obj.grasp_named(config.grasp) if config.grasp else obj.grasp
        except ShapeError as exc:
            raise CellError(str(exc)) from exc
        try:
            self.T_base_area = validate_pose(T_base_area, "T_base_area")
        except PoseError as exc:
            raise CellError(str(exc)) from exc
        self.config = config
        self.obj, self.area = obj, area
        self.area_name = area_name or area.name
        self.dt = config.time_step_s
        self.time_s = 0.0
        self.world = PhysicsWorld(PhysicsConfig(time_step_s=self.dt))
        try:
            self._build(urdf_path)
        except BaseException:
            self.world.close()
            raise

    # --- building ---------------------------------------------------------------------------
    def _build(self, urdf_path: str | None) -> None:
        cid, cfg = self.world.cid, self.config
        self.table = self.world.add_static(table_shape(cfg.table_size_m, cfg.table_center_m, cfg.table_height_m))
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid)
        self.floor_uid = pb.createMultiBody(
            0.0, plane, basePosition=[0.0, 0.0, -cfg.table_height_m], physicsClientId=cid
        )
        self.area_body = self.world.add_static(self.area, self.T_base_area)
        path = str(urdf_path or default_urdf_path())
        self.robot = pb.loadURDF(path, useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
        if self.robot < 0:
            raise CellError(f"PyBullet could not load the robot description {path!r}")
        joints: dict[str, int] = {}
        links: dict[str, int] = {}
        info = {}
        for j in range(pb.getNumJoints(self.robot, physicsClientId=cid)):
            ji = pb.getJointInfo(self.robot, j, physicsClientId=cid)
            joints[ji[1].decode()] = j
            links[ji[12].decode()] = j
            info[ji[1].decode()] = ji
        need = VIPER_S850_JOINT_NAMES + FINGER_JOINTS
        missing = [n for n in need if n not in joints]
        if missing or TCP_LINK not in links:
            raise CellError(
                f"{path!r} lacks {choices(missing + ([] if TCP_LINK in links else [TCP_LINK]))}; the cell "
                f"needs the joints {choices(need)} and the link {TCP_LINK!r}"
            )
        self.joint_names = VIPER_S850_JOINT_NAMES
        self._arm = [joints[n] for n in VIPER_S850_JOINT_NAMES]
        self._fingers = [joints[n] for n in FINGER_JOINTS]
        self._arm_forces = [float(info[n][10]) for n in VIPER_S850_JOINT_NAMES]
        self._finger_forces = [float(info[n][10]) for n in FINGER_JOINTS]
        self._tcp = links[TCP_LINK]
        self._gripper_links = [links[n] for n in GRIPPER_LINKS if n in links]
        self._arm_links = [-1] + [j for n, j in links.items() if n not in GRIPPER_LINKS]
        self._all_links = [-1] + list(links.values())
        self.limits = JointLimits(
            VIPER_S850_JOINT_NAMES,
            tuple(info[n][8] for n in VIPER_S850_JOINT_NAMES),
            tuple(info[n][9] for n in VIPER_S850_JOINT_NAMES),
            tuple(info[n][11] for n in VIPER_S850_JOINT_NAMES),
        )
        self.max_opening_m = 2.0 * float(info[FINGER_JOINTS[0]][9])
        self._decel = MotionLimits().acceleration()
        try:
            q0 = self.limits.check(np.radians(self.config.initial_joints_deg), "sim.initial_joints_deg")
        except JointError as exc:
            raise CellError(str(exc)) from exc
        grasp = self.held_grasp
        if grasp.width_m > self.max_opening_m:
            raise CellError(
                f"object {self.obj.name!r} needs a {grasp.width_m:.3f} m opening; the gripper opens "
                f"{self.max_opening_m:.3f} m"
            )
        for j, q in zip(self._arm, q0):
            pb.resetJointState(self.robot, j, float(q), 0.0, physicsClientId=cid)
        for j in self._fingers:
            pb.resetJointState(self.robot, j, grasp.width_m / 2.0, 0.0, physicsClientId=cid)
        self._hold_q = q0.copy()
        self.q, self.qd = q0.copy(), np.zeros(6)
        self.gripper = GripperModel(self.max_opening_m, self.config.gripper_speed_m_s, grasp.width_m, grasp.width_m)
        self.object_body: Body = self.world.add_dynamic(self.obj, self.T_base_tcp() @ invert(grasp.T_object_tcp))
        self._constraint: int | None = None
        self._closing_on: Grasp | None = None
        self._attach()
        self.watcher = SettleWatcher(self.config, self.obj, self.area, self.T_base_area)
        self.follower: TrajectoryFollower | None = None
        self._target: StepTarget | None = None
        self._finished_s: float | None = None
        self._pending: list[TrajectoryEvent] = []
        for other, what in ((self.area_body.uid, "the area"), (self.table.uid, "the table")):
            if pb.getClosestPoints(self.object_body.uid, other, 0.0, physicsClientId=cid):
                log.warning(
                    "the held %s touches %s at the start; move the area or the initial joints", self.obj.name, what
                )

    @property
    def client_id(self) -> int:
        """The PyBullet client (for pictures)."""
        return self.world.cid

    def close(self) -> None:
        self.world.close()

    # --- poses --------------------------------------------------------------------------------
    def T_base_tcp(self) -> np.ndarray:
        """The tcp's pose (4,4) in the base frame."""
        s = pb.getLinkState(self.robot, self._tcp, computeForwardKinematics=True, physicsClientId=self.world.cid)
        return _pose(s[4], s[5])

    def T_base_object(self) -> np.ndarray:
        """The object's model frame (4,4) in the base frame."""
        return self.world.pose(self.object_body)

    # --- holding and releasing ----------------------------------------------------------------
    def _attach(self) -> None:
        cid = self.world.cid
        s = pb.getLinkState(self.robot, self._tcp, computeForwardKinematics=True, physicsClientId=cid)
        T_w_tcp_com = _pose(s[0], s[1])
        T_w_obj_com = _pose(*pb.getBasePositionAndOrientation(self.object_body.uid, physicsClientId=cid))
        T = invert(T_w_tcp_com) @ T_w_obj_com
        self._constraint = pb.createConstraint(
            self.robot,
            self._tcp,
            self.object_body.uid,
            -1,
            pb.JOINT_FIXED,
            [0.0, 0.0, 0.0],
            parentFramePosition=T[:3, 3].tolist(),
            childFramePosition=[0.0, 0.0, 0.0],
            parentFrameOrientation=quat_from_matrix(T[:3, :3]).tolist(),
            childFrameOrientation=[0.0, 0.0, 0.0, 1.0],
            physicsClientId=cid,
        )
        pb.changeConstraint(self._constraint, maxForce=CONSTRAINT_MAX_FORCE_N, physicsClientId=cid)
        for link in self._all_links:
            pb.setCollisionFilterPair(self.robot, self.object_body.uid, link, -1, 0, physicsClientId=cid)

    def _release(self) -> None:
        cid = self.world.cid
        if self._constraint is not None:
            pb.removeConstraint(self._constraint, physicsClientId=cid)
            self._constraint = None
        for link in self._arm_links:
            touching = pb.getClosestPoints(
                self.robot, self.object_body.uid, 0.001, linkIndexA=link, physicsClientId=cid
            )
            if not touching:
                pb.setCollisionFilterPair(self.robot, self.object_body.uid, link, -1, 1, physicsClientId=cid)

    def _grasp_between_plates(self) -> Grasp | None:
        """The grasp at which the object lies between the plates (the nearest, within
        :data:`GRASP_POSITION_TOL_M` and :data:`GRASP_ROTATION_TOL_DEG`), if any."""
        T_tcp_object = invert(self.T_base_tcp()) @ self.T_base_object()
        best: tuple[float, Grasp] | None = None
        for grasp in self.obj.grasps:
            T_ref = invert(grasp.T_object_tcp)
            off = float(np.linalg.norm(T_tcp_object[:3, 3] - T_ref[:3, 3]))
            turn = math.degrees(float(rotation_angle(T_tcp_object[:3, :3], T_ref[:3, :3])))
            if off <= GRASP_POSITION_TOL_M and turn <= GRASP_ROTATION_TOL_DEG and (best is None or off < best[0]):
                best = (off, grasp)
        return None if best is None else best[1]

    def _graspable_width(self) -> float | None:
        """The grasp width [m] of the grasp the object lies between the plates at, if any."""
        g = self._grasp_between_plates()
        if g is not None:
            self._closing_on = g
        return None if g is None else g.width_m

    def hold(self, grasp_name: str) -> Grasp:
        """Hand the object over into the gripper at its grasp ``grasp_name`` (as an operator
        would: wherever it was, it is now between the plates, closed on it at the grasp's
        width). :class:`CommandError` ``busy`` while a trajectory runs or the plates move,
        ``bad_request`` for a grasp the object does not have."""
        if self.follower is not None or self.gripper.moving:
            raise CommandError("busy", "the arm or the gripper is moving; hand the object over when it is still")
        try:
            grasp = self.obj.grasp_named(grasp_name)
        except ShapeError as exc:
            raise CommandError("bad_request", str(exc)) from exc
        if grasp.width_m > self.max_opening_m:
            raise CommandError(
                "bad_request",
                f"grasp {grasp.name!r} needs a {grasp.width_m:.3f} m opening; the "
                f"gripper opens {self.max_opening_m:.3f} m",
            )
        cid = self.world.cid
        if self._constraint is not None:
            pb.removeConstraint(self._constraint, physicsClientId=cid)
            self._constraint = None
        for j in self._fingers:
            pb.resetJointState(self.robot, j, grasp.width_m / 2.0, 0.0, physicsClientId=cid)
        self.world.set_pose(self.object_body, self.T_base_tcp() @ invert(grasp.T_object_tcp))
        self.gripper = GripperModel(self.max_opening_m, self.config.gripper_speed_m_s, grasp.width_m, grasp.width_m)
        self.held_grasp = grasp
        self._attach()
        self.watcher.grasped()
        log.info("the %s is handed over in grasp %s (%.1f mm)", self.obj.name, grasp.name, grasp.width_m * 1e3)
        return grasp

    # --- commands -------------------------------------------------------------------------------
    @property
    def moving(self) -> bool:
        """A trajectory is running (or stopping)."""
        return self.follower is not None

    @property
    def active(self) -> bool:
        """Something moves: a trajectory, the gripper's plates, or a released object settling."""
        return self.follower is not None or self.gripper.moving or self.watcher.settling

    def start_trajectory(self, trajectory_id: str, trajectory: JointTrajectory) -> None:
        """Accept ``trajectory`` to run from the next step, or raise :class:`CommandError`
        (``busy``, ``bad_trajectory``, ``out_of_limits``)."""
        if self.follower is not None:
            raise CommandError("busy", f"trajectory {self.follower.trajectory_id!r} is running; send a stop first")
        check_trajectory(trajectory, self.limits, self.q)
        self.follower = TrajectoryFollower(trajectory_id, trajectory, self._decel)
        self._finished_s = None
        self._pending.append(TrajectoryEvent(trajectory_id, "executing", self.time_s, 0.0))

    def stop(self, reason: str = "stop requested") -> None:
        """Halt the running trajectory along its path as fast as the deceleration limits allow
        (it ends ``stopped``); harmless when idle."""
        if self.follower is not None:
            self.follower.stop(self.qd, self.dt, reason)

    def command_gripper(self, command: str, width_m: float | None) -> None:
        """``open`` (to ``width_m``, fully for None) or ``close`` (to ``width_m``, fully for
        None; the plates stop on an object between them). :class:`CommandError`
        (``bad_request``, ``out_of_limits``) for a bad command or width."""
        if command not in ("open", "close"):
            raise CommandError("bad_request", f"gripper command {command!r} is unknown; valid: 'open', 'close'")
        if width_m is None:
            width_m = self.max_opening_m if command == "open" else 0.0
        if isinstance(width_m, bool) or not isinstance(width_m, (int, float)) or not math.isfinite(width_m):
            raise CommandError("bad_request", f"gripper width_m must be a number of metres or null, got {width_m!r}")
        if not 0.0 <= width_m <= self.max_opening_m:
            raise CommandError(
                "out_of_limits", f"gripper width_m {width_m} m is outside [0, {self.max_opening_m:.3f}] m"
            )
        self.gripper.command(float(width_m))

    # --- stepping -----------------------------------------------------------------------------
    def step(self) -> StepEvents:
        """One physics step of ``config.time_step_s``."""
        cid = self.world.cid
        events = StepEvents(self._pending)
        self._pending = []
        f = self.follower
        if f is not None:
            self._target = f.advance(self.dt)
            q_cmd, v_cmd = self._target.q_start_rad, self._target.velocity_rad_s
        else:
            q_cmd, v_cmd = self._hold_q, np.zeros(6)
        pb.setJointMotorControlArray(
            self.robot,
            self._arm,
            pb.POSITION_CONTROL,
            targetPositions=q_cmd.tolist(),
            targetVelocities=v_cmd.tolist(),
            forces=self._arm_forces,
            positionGains=[POSITION_GAIN] * 6,
            velocityGains=[VELOCITY_GAIN] * 6,
            physicsClientId=cid,
        )
        g = self.gripper
        closing = g.moving and g.target_m < g.width_m and not g.holding
        gev = g.advance(self.dt, self._graspable_width() if closing else None)
        pb.setJointMotorControlArray(
            self.robot,
            self._fingers,
            pb.POSITION_CONTROL,
            targetPositions=[g.width_m / 2.0] * 2,
            forces=self._finger_forces,
            physicsClientId=cid,
        )
        pb.stepSimulation(physicsClientId=cid)
        self.time_s += self.dt
        js = pb.getJointStates(self.robot, self._arm, physicsClientId=cid)
        self.q = np.array([s[0] for s in js])
        self.qd = np.array([s[1] for s in js])
        if gev.grasped:
            if self._closing_on is not None:
                self.held_grasp = self._closing_on
            self._attach()
            self.watcher.grasped()
        if gev.released:
            self._release()
            self.watcher.released(self.time_s, self.T_base_object())
        events.gripper_arrived = gev.arrived
        if f is not None:
            ev = self._watch_trajectory(f)
            if ev is not None:
                events.trajectory.append(ev)
        if self.watcher.settling:
            v, w = self.world.velocity(self.object_body)
            events.object_settled = self.watcher.update(self.time_s, self.T_base_object(), v, w)
            if events.object_settled:
                o = self.watcher.outcome
                log.info(
                    "the %s settled: moved %.3f m, turned %.1f deg: %s, %s",
                    self.obj.name,
                    o.moved_m,
                    o.turned_deg,
                    "stable" if o.stable else "unstable",
                    "preferred" if o.preferred else "not preferred",
                )
        return events

    def _end(self, f: TrajectoryFollower, state: str, message: str = "") -> TrajectoryEvent:
        self.follower = None
        self._target = None
        self._hold_q = self.q.copy() if state == "failed" else self._hold_q
        log.info("trajectory %s %s%s", f.trajectory_id, state, f": {message}" if message else "")
        return TrajectoryEvent(f.trajectory_id, state, self.time_s, f.progress, message)

    def _watch_trajectory(self, f: TrajectoryFollower) -> TrajectoryEvent | None:
        assert self._target is not None
        cfg = self.config
        lag = np.abs(self.q - self._target.q_end_rad)
        if lag.max() > cfg.max_following_error_rad:
            j = int(np.argmax(lag))
            return self._end(
                f,
                "failed",
                f"following error: joint {self.joint_names[j]!r} is {lag[j]:.3f} rad from "
                f"its target (at most {cfg.max_following_error_rad} rad): blocked or stalled",
            )
        if f.stopping and (f.halted or f.finished):
            self._hold_q = self._target.q_end_rad.copy()
            return self._end(f, "stopped", f.stop_reason)
        if f.finished:
            self._hold_q = f.q_end.copy()
            if self._finished_s is None:
                self._finished_s = self.time_s
            off = float(np.max(np.abs(self.q - f.q_end)))
            if off <= cfg.goal_tolerance_rad:
                return self._end(f, "done")
            if self.time_s - self._finished_s > cfg.goal_timeout_s:
                return self._end(
                    f,
                    "failed",
                    f"the joints are {off:.4f} rad from the last waypoint "
                    f"{cfg.goal_timeout_s} s after its time (at most "
                    f"{cfg.goal_tolerance_rad} rad)",
                )
        return None

    def run(self, duration_s: float) -> list[StepEvents]:
        """Step for ``duration_s`` [s] of sim time; the events of every step."""
        return [self.step() for _ in range(max(0, round(duration_s / self.dt)))]

    # --- state ----------------------------------------------------------------------------------
    def joint_state(self) -> JointState:
        f = self.follower
        return JointState(
            self.time_s,
            self.joint_names,
            self.q.copy(),
            self.qd.copy(),
            f is not None,
            None if f is None else f.trajectory_id,
        )

    def gripper_state(self) -> GripperState:
        g = self.gripper
        return GripperState(self.time_s, g.width_m, g.holding, g.moving)

    def trajectory_progress(self) -> tuple[str, float] | None:
        """The running trajectory's id and progress, if any."""
        f = self.follower
        return None if f is None else (f.trajectory_id, f.progress)

    @property
    def outcome(self) -> Outcome:
        return self.watcher.outcome

    def ground_truth(self) -> dict[str, Any]:
        """The ``{prefix}/sim/ground_truth`` reply: the object's and the area's poses in the
        base frame, the object in the area's frame, the gripper, and the judgement."""
        T = self.T_base_object()
        g = self.gripper
        return {
            "stamp_s": self.time_s,
            "T_base_object": T.tolist(),
            "T_base_area": self.T_base_area.tolist(),
            "T_area_object": (invert(self.T_base_area) @ T).tolist(),
            "object": self.obj.name,
            "area": self.area_name,
            "area_shape": self.area.name,
            "gripper": {
                "width_m": g.width_m,
                "holding": g.holding,
                "grasp": self.held_grasp.name if g.holding else None,
            },
            "outcome": self.outcome.to_json(),
        }
