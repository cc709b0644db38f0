"""The Viper s850 as a Pinocchio model: joints, limits, frames, forward kinematics, Jacobians.

:class:`RobotModel` loads a URDF of ``robot/urdf/`` (by default ``viper_s850_gripper.urdf``,
the arm with the parallel gripper on its flange) with Pinocchio. The model's configuration is
the six arm joints ``joint_1`` .. ``joint_6`` [rad], in the Adept controller's convention (a
joint vector read from the controller gives the same flange pose here); the gripper's two
finger joints are locked at a given opening, so that the collision geometry has the fingers
where they are. Poses are ``T_base_<frame>`` (4,4): the base is the URDF root ``base_link``,
the robot's mounting frame, z up.

Frames: ``tool0`` is the tool flange (0.080 m beyond the wrist centre along the last joint's
axis); ``tcp`` (with the gripper) is ``T_tool0_tcp`` = 0.12 m along the flange's z axis,
between the finger pads; the fingers close along the tcp's y axis.

A :class:`RobotModel` keeps one Pinocchio ``Data``: it is not thread-safe; use one per thread.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np
import pinocchio as pin

from placebot.errors import choices
from placebot.motion.errors import JointError, JointLimitsError, RobotModelError
from placebot.motion.limits import READY_JOINTS_DEG, VIPER_S850_JOINT_NAMES, JointLimits

log = logging.getLogger(__name__)

URDF_DIR = Path(__file__).resolve().parents[2] / "robot" / "urdf"
"""The repository's ``robot/urdf/`` folder, found relative to this package."""

DEFAULT_URDF = "viper_s850_gripper.urdf"
ARM_ONLY_URDF = "viper_s850.urdf"
FINGER_JOINTS: tuple[str, ...] = ("finger_left_joint", "finger_right_joint")
MAX_GRIPPER_OPENING_M = 0.05

VIPER_S850_READY_Q = np.radians(READY_JOINTS_DEG)
"""The ready pose [rad] (:data:`placebot.motion.limits.READY_JOINTS_DEG`)."""
VIPER_S850_READY_Q.setflags(write=False)

_REFERENCES = {
    "local_world_aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
    "local": pin.ReferenceFrame.LOCAL,
    "world": pin.ReferenceFrame.WORLD,
}


def default_urdf_path(name: str = DEFAULT_URDF) -> Path:
    """The path of one of the repository's URDFs (``viper_s850_gripper.urdf``,
    ``viper_s850.urdf``); :class:`RobotModelError` if it is not there."""
    path = URDF_DIR / name
    if not path.is_file():
        raise RobotModelError(
            f"URDF {name!r} not found in {str(URDF_DIR)!r}; the robot description ships in the repository's "
            "robot/urdf/ folder, found relative to the installed package, so placebot must be installed from a "
            "clone of the repository (pip install -e .); regenerate a missing file with robot/urdf/generate.py, "
            "or pass urdf_path= to use another file"
        )
    return path


def _finger_axes(full: pin.Model, finger_ids: list[int], q_ref: np.ndarray) -> dict[str, np.ndarray]:
    """For each link moved by a finger joint of ``full``: the unit direction (3,) of its
    travel in the frame of the finger joint's parent joint (the last arm joint)."""
    out: dict[str, np.ndarray] = {}
    data = full.createData()
    for jid in finger_ids:
        parent = full.parents[jid]
        pin.forwardKinematics(full, data, q_ref)
        M0 = pin.SE3(data.oMi[jid])
        q1 = q_ref.copy()
        q1[full.joints[jid].idx_q] += 1e-3
        pin.forwardKinematics(full, data, q1)
        d = data.oMi[parent].rotation.T @ (data.oMi[jid].translation - M0.translation)
        axis = d / np.linalg.norm(d)
        for f in full.frames:
            if f.type == pin.FrameType.BODY and f.parentJoint == jid:
                out[f.name] = axis
    return out


class RobotModel:
    """The arm's kinematic model (Pinocchio), its joint limits and its collision geometry.

    ``urdf_path``: a URDF file (default: the repository's ``viper_s850_gripper.urdf``); it must
    hold the six revolute joints ``joint_1`` .. ``joint_6`` and, optionally, the gripper's
    prismatic ``finger_left_joint`` and ``finger_right_joint``.
    ``limits``: joint limits to use instead of the URDF's; they may narrow the URDF's position
    and velocity limits, never widen them (:class:`JointLimitsError` otherwise). By default the
    URDF's position and velocity limits.
    ``gripper_opening_m``: the distance between the finger pads [m], 0 .. 0.05, at which the
    fingers are locked (each finger at half of it); ignored without a gripper.

    Attributes: ``model``/``data`` (Pinocchio, 6 configuration variables), ``collision_model``
    (a Pinocchio ``GeometryModel`` of the links' primitive shapes), ``limits``
    (:class:`JointLimits`), ``urdf_limits`` (the URDF's own), ``joint_names``, ``urdf_path``.
    """

    def __init__(
        self,
        urdf_path: str | Path | None = None,
        *,
        limits: JointLimits | None = None,
        gripper_opening_m: float = MAX_GRIPPER_OPENING_M,
    ) -> None:
        path = default_urdf_path() if urdf_path is None else Path(urdf_path)
        if not path.is_file():
            raise RobotModelError(f"URDF file {str(path)!r} does not exist; expected a robot description (.urdf)")
        if not (
            isinstance(gripper_opening_m, (int, float))
            and not isinstance(gripper_opening_m, bool)
            and math.isfinite(gripper_opening_m)
            and 0.0 <= gripper_opening_m <= MAX_GRIPPER_OPENING_M
        ):
            raise RobotModelError(
                f"gripper_opening_m must be a number of metres in [0, {MAX_GRIPPER_OPENING_M}], "
                f"got {gripper_opening_m!r}"
            )
        try:
            full = pin.buildModelFromUrdf(str(path))
            geom = pin.buildGeomFromUrdf(full, str(path), pin.GeometryType.COLLISION, package_dirs=[str(path.parent)])
        except (RuntimeError, ValueError, OSError) as exc:
            raise RobotModelError(f"cannot read URDF {str(path)!r}: {str(exc).strip()}") from exc
        names = tuple(full.names)[1:]
        missing = [j for j in VIPER_S850_JOINT_NAMES if j not in names]
        extra = [j for j in names if j not in VIPER_S850_JOINT_NAMES and j not in FINGER_JOINTS]
        if missing or extra:
            raise RobotModelError(
                f"URDF {str(path)!r} has joints {choices(names)}; expected the arm joints "
                f"{choices(VIPER_S850_JOINT_NAMES)} and optionally the finger joints {choices(FINGER_JOINTS)}"
            )
        for j in VIPER_S850_JOINT_NAMES:
            jm = full.joints[full.getJointId(j)]
            if jm.nq != 1 or not jm.shortname().startswith("JointModelR"):
                raise RobotModelError(
                    f"URDF {str(path)!r}: joint {j!r} is a {jm.shortname()}; expected a revolute joint"
                )
        q_ref = pin.neutral(full)
        lock = []
        for j in FINGER_JOINTS:
            if j in names:
                jid = full.getJointId(j)
                q_ref[full.joints[jid].idx_q] = gripper_opening_m / 2.0
                lock.append(jid)
        finger_axes = _finger_axes(full, lock, q_ref)
        self.has_gripper = bool(lock)
        self.gripper_opening_m = float(gripper_opening_m) if lock else 0.0
        if lock:
            model, geoms = pin.buildReducedModel(full, [geom], lock, q_ref)
            geom = geoms[0]
        else:
            model = full
        if tuple(model.names)[1:] != VIPER_S850_JOINT_NAMES or model.nq != 6:
            raise RobotModelError(
                f"URDF {str(path)!r}: the arm joints are not one chain {' -> '.join(VIPER_S850_JOINT_NAMES)}"
            )
        self.urdf_path = path
        self.model = model
        self.data = model.createData()
        self.collision_model = geom
        self.joint_names = VIPER_S850_JOINT_NAMES
        try:
            self.urdf_limits = JointLimits(
                VIPER_S850_JOINT_NAMES,
                tuple(model.lowerPositionLimit),
                tuple(model.upperPositionLimit),
                tuple(model.velocityLimit),
            )
        except JointLimitsError as exc:
            raise RobotModelError(f"URDF {str(path)!r} has malformed joint limits: {exc}") from exc
        if limits is not None:
            if not isinstance(limits, JointLimits):
                raise RobotModelError(f"limits must be a JointLimits, got {type(limits).__name__}")
            limits.check_within(self.urdf_limits)
        self.limits = self.urdf_limits if limits is None else limits
        self._body_frames = tuple(f.name for f in model.frames if f.type == pin.FrameType.BODY)
        self._fid: dict[str, int] = {}
        self.finger_axes: dict[str, np.ndarray] = {}
        """Per finger collision object (by its name in :attr:`collision_model`): the unit
        direction (3,), in the last arm joint's frame, in which it moves as the gripper opens
        (each finger travels half of the opening)."""
        self._finger_ref: dict[str, pin.SE3] = {}
        for g in geom.geometryObjects:
            axis = finger_axes.get(model.frames[g.parentFrame].name)
            if axis is not None:
                self.finger_axes[g.name] = axis
                self._finger_ref[g.name] = pin.SE3(g.placement)
        log.debug("loaded %s: %d joints, %d collision objects", path.name, model.nq, geom.ngeoms)

    # ----------------------------------------------------------------- names and frames
    @property
    def frame_names(self) -> tuple[str, ...]:
        """The link frames (``base_link`` .. ``link_6``, ``tool0``, and with the gripper
        ``gripper_base``, ``finger_left``, ``finger_right``, ``tcp``)."""
        return self._body_frames

    def frame_id(self, frame: str) -> int:
        """Pinocchio's id of the link frame ``frame``; :class:`RobotModelError` if unknown."""
        fid = self._fid.get(frame)
        if fid is None:
            if frame not in self._body_frames:
                raise RobotModelError(f"unknown frame {frame!r}; valid: {choices(self._body_frames)}")
            fid = self.model.getFrameId(frame, pin.FrameType.BODY)
            self._fid[frame] = fid
        return fid

    def is_fixed_to_flange(self, frame: str) -> bool:
        """Whether ``frame`` moves rigidly with the flange (it hangs on the last arm joint)."""
        return self.model.frames[self.frame_id(frame)].parentJoint == self.model.njoints - 1

    def T_tool0(self, frame: str) -> np.ndarray:
        """The constant pose ``T_tool0_<frame>`` (4,4) of a frame fixed to the flange, e.g.
        ``T_tool0("tcp")``; :class:`RobotModelError` if the frame moves relative to it."""
        if not self.is_fixed_to_flange(frame):
            raise RobotModelError(
                f"frame {frame!r} is not fixed to the flange; frames fixed to it: "
                f"{choices(f for f in self._body_frames if self.is_fixed_to_flange(f))}"
            )
        m = self.model
        T_j6_tool0 = m.frames[self.frame_id("tool0")].placement
        T_j6_frame = m.frames[self.frame_id(frame)].placement
        return (T_j6_tool0.actInv(T_j6_frame)).homogeneous

    @property
    def T_tool0_tcp(self) -> np.ndarray:
        """``T_tool0_tcp`` (4,4): the tcp in the flange frame (0.12 m along z with the gripper)."""
        if "tcp" not in self._body_frames:
            raise RobotModelError(
                f"{self.urdf_path.name} has no 'tcp' frame (no gripper); valid frames: {choices(self._body_frames)}"
            )
        return self.T_tool0("tcp")

    def finger_placement(self, geometry: str, opening_m: float) -> pin.SE3:
        """The placement (in the last arm joint's frame) of the finger collision object
        ``geometry`` when the finger pads are ``opening_m`` [m] apart (0 .. 0.05);
        :class:`RobotModelError` for an unknown finger object or opening."""
        ref = self._finger_ref.get(geometry)
        if ref is None:
            raise RobotModelError(f"{geometry!r} is not a finger collision object; valid: {choices(self._finger_ref)}")
        if not (
            isinstance(opening_m, (int, float))
            and not isinstance(opening_m, bool)
            and math.isfinite(opening_m)
            and 0.0 <= opening_m <= MAX_GRIPPER_OPENING_M
        ):
            raise RobotModelError(
                f"gripper opening must be a number of metres in [0, {MAX_GRIPPER_OPENING_M}], got {opening_m!r}"
            )
        shift = self.finger_axes[geometry] * (opening_m - self.gripper_opening_m) / 2.0
        return pin.SE3(np.eye(3), shift) * ref

    # ----------------------------------------------------------------- kinematics
    def check_joints(self, q: object, name: str = "q") -> np.ndarray:
        """``q`` as a float64 array (6,) [rad]; :class:`JointError` if it has the wrong length,
        a non-finite value, or a joint outside :attr:`limits` (named, with its limits in degrees)."""
        return self.limits.check(q, name)

    def fk(self, q: object, frame: str = "tool0") -> np.ndarray:
        """``T_base_<frame>`` (4,4) at joint angles ``q`` (6,) [rad], checked by :meth:`check_joints`."""
        Q = self.check_joints(q)
        fid = self.frame_id(frame)
        pin.forwardKinematics(self.model, self.data, Q)
        return pin.updateFramePlacement(self.model, self.data, fid).homogeneous.copy()

    def fk_many(self, q: object, frame: str = "tool0") -> np.ndarray:
        """``T_base_<frame>`` (N,4,4) at each row of ``q`` (N,6) [rad], each checked."""
        Q = np.asarray(q, dtype=float)
        if Q.ndim != 2:
            raise JointError(f"q has shape {Q.shape}; expected (N, 6) joint vectors [rad]")
        return np.stack([self.fk(row, frame) for row in Q]) if len(Q) else np.zeros((0, 4, 4))

    def jacobian(self, q: object, frame: str = "tool0", reference: str = "local_world_aligned") -> np.ndarray:
        """The frame's Jacobian (6,6) at ``q`` [rad]: rows are the linear velocity [m/s] then
        the angular velocity [rad/s] of the frame per joint velocity [rad/s].

        ``reference``: ``"local_world_aligned"`` (the frame origin's velocity in base axes, the
        default), ``"local"`` (in the frame's own axes) or ``"world"`` (Pinocchio's spatial
        velocity at the base origin)."""
        ref = _REFERENCES.get(reference)
        if ref is None:
            raise RobotModelError(f"unknown Jacobian reference {reference!r}; valid: {choices(_REFERENCES)}")
        Q = self.check_joints(q)
        return pin.computeFrameJacobian(self.model, self.data, Q, self.frame_id(frame), ref).copy()
