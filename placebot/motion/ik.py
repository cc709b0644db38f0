"""Inverse kinematics of the Viper s850: all solutions within the joint limits, and the nearest.

The arm has a spherical wrist (the axes of joints 4, 5 and 6 meet in the wrist centre), so
:func:`closed_form_ik` solves it in closed form from the DH table
(:data:`placebot.motion.kinematics.VIPER_S850_DH`), vectorized over poses:

1. the wrist centre is the flange pose moved back 0.080 m along its z axis;
2. joint 1 points the arm's plane at it, from the front or from the back (2 choices);
3. joints 2 and 3 are a planar two-link arm of lengths a2 = 0.365 m and
   ``sqrt(a3^2 + d4^2)`` (the forearm and its 0.090 m elbow offset), elbow up or down (2);
4. joints 4-6 are ZYZ angles of the wrist's rotation ``R_3_6``, wrist flipped or not (2),

up to 8 solutions. At a wrist singularity (joint 5 at 0) only the sum of joints 4 and 6 is
determined, and at a shoulder singularity (the wrist centre on joint 1's axis) any joint 1
will do; there the hint ``q_hint`` (the current joints) fixes joint 4 or joint 1.

:class:`InverseKinematics` turns them into joint vectors of a :class:`RobotModel`: each of the
(up to 8) closed-form solutions is checked against the URDF with Pinocchio and, if it misses the
pose by more than ``refine_position_m``/``refine_rotation_rad``, refined with damped
Gauss-Newton steps; a solution counts when it is within ``position_tol_m`` (1e-6 m) and
``rotation_tol_rad`` (1e-5 rad). Each one is then expanded into its equivalents ``q_i + 2 pi k``
inside the wide limits (joint 4 +-190 deg, joint 6 +-360 deg), limited to the joint limits and
made distinct. If no solution is left (the closed form does not apply, or only the continuum at
a singularity lies within the limits), damped least squares from several seeds (the current
joints, the closed-form solutions, the middle of the limits, seeded random joint vectors)
looks for one; if that fails too, :class:`UnreachableError` names the pose and the best
residual (position [m], rotation [rad]) found within the limits (the least
``position + 0.1 m/rad x rotation`` reached: an approximation, not a proven minimum).

The nearest solution minimises the weighted squared joint distance
``sum_i w_i (q_i - q_current_i)^2`` with weights ``(8, 4, 4, 1, 1, 1)`` (the hardware spec's,
after ViSP: the big joints count most; squaring the differences is our choice).

Speed (``bench/ik.py``): about 0.3 ms per pose for :meth:`InverseKinematics.solve`, a few
microseconds per pose for :func:`closed_form_ik` on many poses at once; an unreachable pose
costs the fallback, tens of milliseconds.
"""

from __future__ import annotations

import itertools
import logging
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import rotation_angle, validate_pose
from placebot.motion.chain_fk import ChainFK
from placebot.motion.errors import (
    ConfigurationFlipError,
    IKConfigError,
    JointError,
    RobotModelError,
    UnreachableError,
)
from placebot.motion.kinematics import VIPER_S850_DH, DHTable
from placebot.motion.limits import LIMIT_TOLERANCE_RAD
from placebot.motion.robot_model import RobotModel
from placebot.validation import check_int, check_positive

log = logging.getLogger(__name__)

TWO_PI = 2.0 * math.pi
SHOULDER_SINGULAR_M = 1e-9  # wrist centre closer than this [m] to joint 1's axis: joint 1 from the hint
WRIST_SINGULAR = 1e-9  # |sin q5| below this: joint 4 from the hint
ELBOW_REACH_TOL = 1e-10  # |cos| of the elbow angle may exceed 1 by this (rounding at full stretch)


def _wrap(x: np.ndarray) -> np.ndarray:
    """Angles [rad] wrapped to [-pi, pi)."""
    return x - TWO_PI * np.floor((x + math.pi) / TWO_PI)


def _check_viper_structure(table: DHTable) -> None:
    a, d, al, _ = table.a_m, table.d_m, table.alpha_rad, table.theta_offset_rad
    ok = (
        d[1] == 0
        and d[2] == 0
        and d[4] == 0
        and d[5] == 0
        and a[3] == 0
        and a[4] == 0
        and a[5] == 0
        and al[1] == 0
        and al[5] == 0
        and math.isclose(al[0], -math.pi / 2)
        and math.isclose(al[2], -math.pi / 2)
        and math.isclose(al[3], math.pi / 2)
        and math.isclose(al[4], -math.pi / 2)
        and a[1] > 0
    )
    if not ok:
        raise RobotModelError(
            "closed_form_ik needs a Viper-like DH table (d2 = d3 = d5 = d6 = 0, a4 = a5 = a6 = 0, "
            "alpha2 = alpha6 = 0, alpha1 = alpha3 = alpha5 = -pi/2, alpha4 = pi/2, a2 > 0)"
        )


def closed_form_ik(
    T_base_tool0: np.ndarray, q_hint: np.ndarray | None = None, table: DHTable = VIPER_S850_DH
) -> tuple[np.ndarray, np.ndarray]:
    """The 8 closed-form solutions of flange poses ``T_base_tool0`` (...,4,4).

    Returns joint vectors ``q`` (...,8,6) [rad], each joint wrapped to [-pi, pi) (no limits
    applied), and ``valid`` (...,8): False where the wrist centre is out of the arm's reach for
    that branch (those rows are the nearest stretched-out configuration). Branch ``4 s + 2 e + w``
    is shoulder front/back (s), elbow (e), wrist flip (w). ``q_hint`` (...,6) [rad] picks joint 1
    at a shoulder singularity and joint 4 at a wrist singularity (zeros when None). Pure numpy;
    poses are not validated here.
    """
    _check_viper_structure(table)
    T = np.asarray(T_base_tool0, dtype=float)
    batch = T.shape[:-2]
    a, d, _, off = table.a_m, table.d_m, table.alpha_rad, table.theta_offset_rad
    hint = np.zeros(batch + (6,)) if q_hint is None else np.broadcast_to(np.asarray(q_hint, dtype=float), batch + (6,))
    R = T[..., :3, :3]
    pw = T[..., :3, 3] - table.flange_m * R[..., :, 2]
    px, py, pz = pw[..., 0], pw[..., 1], pw[..., 2]
    # joint 1: front (s = 0) or back (s = 1); r: the wrist centre's distance along x1
    rho = np.hypot(px, py)
    th1f = np.where(rho > SHOULDER_SINGULAR_M, np.arctan2(py, px), hint[..., 0] + off[0])
    th1 = np.stack([th1f, th1f + math.pi], axis=-1)  # (...,2)
    c1, s1 = np.cos(th1), np.sin(th1)
    r = c1 * px[..., None] + s1 * py[..., None]
    # joints 2, 3: the wrist centre in frame 1 is (u, v) in the arm's plane (y1 = -z0):
    # u = a2 cos(th2) + L cos(th2 + th3 + phi), v = a2 sin(th2) + L sin(th2 + th3 + phi)
    u = r - a[0]
    v = (d[0] - pz)[..., None]
    L = math.hypot(a[2], d[3])
    phi = math.atan2(d[3], a[2])
    D = (u * u + v * v - a[1] ** 2 - L * L) / (2.0 * a[1] * L)
    reach = np.abs(D) <= 1.0 + ELBOW_REACH_TOL  # (...,2)
    acd = np.arccos(np.clip(D, -1.0, 1.0))
    psi = np.stack([acd, -acd], axis=-1)  # (...,2,2): th3 + phi, elbow e = 0 or 1
    th3 = psi - phi
    th2 = np.arctan2(v, u)[..., None] - np.arctan2(L * np.sin(psi), a[1] + L * np.cos(psi))
    # wrist: M = R_0_3^T R_0_6 = Rz(th4) Ry(-th5) Rz(th6), with R_0_1 = Rz(th1) Rx(-pi/2) and
    # R_1_3 = Rz(th2 + th3) Rx(-pi/2), both of the form [[c, 0, -s], [s, 0, c], [0, -1, 0]]
    Rr = R[..., None, :, :]  # (...,1,3,3)
    c1e, s1e = c1[..., None], s1[..., None]
    A0 = c1e * Rr[..., 0, :] + s1e * Rr[..., 1, :]  # rows of R_0_1^T R, (...,2,3)
    A1 = np.broadcast_to(-Rr[..., 2, :], A0.shape)
    A2 = -s1e * Rr[..., 0, :] + c1e * Rr[..., 1, :]
    th23 = th2 + th3
    c23, s23 = np.cos(th23)[..., None], np.sin(th23)[..., None]
    M0 = c23 * A0[..., None, :] + s23 * A1[..., None, :]  # rows of M, (...,2,2,3)
    M1 = np.broadcast_to(-A2[..., None, :], M0.shape)
    M2 = -s23 * A0[..., None, :] + c23 * A1[..., None, :]
    s5 = np.hypot(M0[..., 2], M1[..., 2])
    c5 = M2[..., 2]
    th5p = np.arctan2(s5, c5)
    regular = s5 > WRIST_SINGULAR
    h4 = (hint[..., 3] + off[3])[..., None, None]
    sum46 = np.arctan2(M1[..., 0], M0[..., 0])  # th4 + th6 when c5 = 1
    dif46 = np.arctan2(-M0[..., 1], M1[..., 1])  # th4 - th6 when c5 = -1
    th6_singular = np.where(c5 > 0, sum46 - h4, h4 - dif46)
    th4 = np.stack([np.where(regular, np.arctan2(-w * M1[..., 2], -w * M0[..., 2]), h4) for w in (1.0, -1.0)], -1)
    th5 = np.stack([np.where(regular, w * th5p, th5p) for w in (1.0, -1.0)], -1)
    th6 = np.stack(
        [np.where(regular, np.arctan2(-w * M2[..., 1], w * M2[..., 0]), th6_singular) for w in (1.0, -1.0)], -1
    )  # (...,2,2,2)
    shape = th4.shape
    theta = np.empty(shape + (6,))
    theta[..., 0] = th1[..., None, None]
    theta[..., 1] = th2[..., None]
    theta[..., 2] = th3[..., None]
    theta[..., 3] = th4
    theta[..., 4] = th5
    theta[..., 5] = th6
    q = _wrap(theta - np.array(off)).reshape(batch + (8, 6))
    valid = np.broadcast_to(reach[..., None, None], shape).reshape(batch + (8,))
    return q, valid


@dataclass(frozen=True)
class IKConfig:
    """Settings of :class:`InverseKinematics`.

    ``weights``: per-joint weights of the distance to the current joints (squared differences).
    ``position_tol_m`` [m] / ``rotation_tol_rad`` [rad]: a joint vector solves the pose when its
    frame is this close. ``refine_position_m`` [m] / ``refine_rotation_rad`` [rad]: closed-form
    solutions further off than this are refined, with at most ``max_refine_steps`` Gauss-Newton
    steps damped by ``damping``. The fallback runs damped least squares (Levenberg-Marquardt,
    damping from ``fallback_damping``, adapted per step; steps of at most ``max_step_rad`` [rad]) for at most
    ``fallback_iterations`` from the current joints, the closed-form solutions, the middle of the
    limits and ``fallback_random_seeds`` random joint vectors drawn with ``seed``. Solutions
    closer than ``duplicate_tol_rad`` [rad] in every joint are one.
    """

    weights: tuple[float, ...] = (8.0, 4.0, 4.0, 1.0, 1.0, 1.0)
    position_tol_m: float = 1e-6
    rotation_tol_rad: float = 1e-5
    refine_position_m: float = 1e-10
    refine_rotation_rad: float = 1e-10
    max_refine_steps: int = 5
    damping: float = 1e-12
    fallback_iterations: int = 100
    fallback_random_seeds: int = 6
    fallback_damping: float = 1e-4
    max_step_rad: float = 0.3
    duplicate_tol_rad: float = 1e-6
    seed: int = 0

    def __post_init__(self) -> None:
        w = self.weights
        if not (
            isinstance(w, tuple)
            and len(w) == 6
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0 for x in w)
        ):
            raise IKConfigError(f"IKConfig.weights must be a tuple of 6 positive numbers, got {w!r}")
        check_positive(
            self,
            "position_tol_m",
            "rotation_tol_rad",
            "refine_position_m",
            "refine_rotation_rad",
            "damping",
            "fallback_damping",
            "max_step_rad",
            "duplicate_tol_rad",
            error=IKConfigError,
        )
        check_int(self, "max_refine_steps", 0, IKConfigError)
        check_int(self, "fallback_iterations", 1, IKConfigError)
        check_int(self, "fallback_random_seeds", 0, IKConfigError)
        check_int(self, "seed", 0, IKConfigError)
        if self.refine_position_m > self.position_tol_m or self.refine_rotation_rad > self.rotation_tol_rad:
            raise IKConfigError(
                "IKConfig.refine_position_m and refine_rotation_rad must not exceed position_tol_m and rotation_tol_rad"
            )


def _format_pose(name: str, T: np.ndarray) -> str:
    rows = ", ".join("[" + ", ".join(f"{x:.4f}" for x in row) + "]" for row in T)
    return f"{name} = [{rows}]"


class InverseKinematics:
    """All inverse-kinematics solutions of a :class:`RobotModel` within its joint limits, and
    the nearest to the current joints. Poses are ``T_base_<frame>`` (4,4) of a frame fixed to
    the flange (``tcp`` or ``tool0``); joint vectors (6,) [rad]. Not thread-safe (it uses the
    model's Pinocchio data)."""

    def __init__(self, robot: RobotModel, config: IKConfig | None = None) -> None:
        self.robot = robot
        self.config = IKConfig() if config is None else config
        self._weights = np.array(self.config.weights)
        self._frames: dict[str, tuple[int, np.ndarray]] = {}
        self._chain = ChainFK(robot.model)
        self._lower = robot.limits.lower
        self._upper = robot.limits.upper
        # steps k = 0, 1, ... above each joint's lowest equivalent inside its range: a joint whose
        # range spans less than 2 pi has at most one equivalent, joint 4 (380 deg) up to two, ...
        n_k = np.floor((self._upper - self._lower + 2 * LIMIT_TOLERANCE_RAD) / TWO_PI).astype(int) + 1
        self._k_steps = np.array(list(itertools.product(*(range(n) for n in n_k.tolist()))), dtype=float)

    # ---------------------------------------------------------------- public API
    def distance(self, q: np.ndarray, q_current: np.ndarray) -> np.ndarray:
        """Weighted squared joint distance [rad^2] of ``q`` (...,6) to ``q_current`` (6,)."""
        dq = np.asarray(q, dtype=float) - np.asarray(q_current, dtype=float)
        return (dq * dq) @ self._weights

    def solve(self, T_base_frame: np.ndarray, q_current: object, frame: str = "tcp") -> np.ndarray:
        """The solution (6,) [rad] nearest to ``q_current`` (6,) [rad] (see :meth:`solve_all`)."""
        return self.solve_all(T_base_frame, frame, q_current)[0]

    def solve_all(
        self, T_base_frame: np.ndarray, frame: str = "tcp", q_current: object | None = None, *, fallback: bool = True
    ) -> np.ndarray:
        """Every distinct solution (k,6) [rad] within the joint limits for ``T_base_<frame>``,
        sorted by weighted distance to ``q_current`` (in branch order without it).

        Raises :class:`placebot.geometry.errors.PoseError` for a pose that is not a finite
        rigid 4x4 transform, :class:`JointError` for a bad ``q_current`` (wrong length, not
        finite, outside the limits), :class:`RobotModelError` for an unknown frame or one not
        fixed to the flange, and :class:`UnreachableError` when no solution exists within the
        limits (with the best residual found). ``fallback=False`` skips the numerical search
        when the closed form has no solution within the limits (fast: a pose reachable only on
        a singular continuum then counts as unreachable)."""
        T = validate_pose(T_base_frame, f"T_base_{frame}")
        qc = None if q_current is None else self.robot.check_joints(q_current, "q_current")
        fid, T_frame_tool0 = self._frame(frame)
        target = pin.SE3(T[:3, :3], T[:3, 3])
        branches, valid = closed_form_ik(T @ T_frame_tool0, qc)
        found: list[np.ndarray] = []
        outside: list[np.ndarray] = []
        for q in branches[valid]:
            q, pos, rot = self._refine(q, target, fid)
            if pos <= self.config.position_tol_m and rot <= self.config.rotation_tol_rad:
                found.append(q)
        sols = self._within_limits(found, outside)
        if len(sols) == 0:
            if not fallback:
                raise UnreachableError(self._unreachable_message(frame, T, None, outside))
            seeds = ([qc] if qc is not None else []) + [np.clip(b, self._lower, self._upper) for b in branches]
            sols, best = self._fallback(target, fid, seeds)
            if len(sols) == 0:
                raise UnreachableError(self._unreachable_message(frame, T, best, outside))
            log.debug("IK: closed form gave no solution within limits; the fallback found %d", len(sols))
        if qc is not None and len(sols) > 1:
            sols = sols[np.argsort(self.distance(sols, qc), kind="stable")]
        return sols

    def track(
        self,
        T_base_frame: np.ndarray,
        q_start: object,
        frame: str = "tcp",
        max_joint_step_rad: float = 0.1,
    ) -> np.ndarray:
        """Joint vectors (K,6) [rad] that follow the poses ``T_base_<frame>`` (K,4,4) of a
        path, starting at ``q_start`` (6,) [rad], which must be at the first pose.

        Each pose takes the closed-form solution (all 8 branches, vectorized over the path)
        nearest (weighted) to the previous sample, each joint moved to its 2 pi equivalent
        nearest the previous one, so the path is continuous; a solution missing the pose by more
        than the refinement thresholds is refined with Pinocchio as in :meth:`solve_all`.
        Raises :class:`UnreachableError` where no branch reaches a pose (or ``q_start`` is not
        at the first pose), :class:`JointError` where the continuous solution leaves the joint
        limits, and :class:`TrajectoryError` where a joint would move more than
        ``max_joint_step_rad`` [rad] between samples (a singularity or a configuration flip on
        the path); each message names the sample.
        """
        T = np.asarray(T_base_frame, dtype=float)
        if T.ndim != 3 or T.shape[1:] != (4, 4) or len(T) < 1:
            raise PoseError(f"T_base_{frame} path has shape {T.shape}; expected (K, 4, 4) poses with K >= 1")
        if not np.all(np.isfinite(T)):
            raise PoseError(f"T_base_{frame} path has non-finite entries (NaN or inf)")
        q0 = self.robot.check_joints(q_start, "q_start")
        fid, T_frame_tool0 = self._frame(frame)
        n = len(T)
        branches, valid = closed_form_ik(T @ T_frame_tool0, np.broadcast_to(q0, (n, 6)))
        out = np.empty((n, 6))
        prev = q0
        lo, hi, lim = self._lower, self._upper, self.robot.limits
        tol = LIMIT_TOLERANCE_RAD
        for i in range(n):
            cand = branches[i][valid[i]]
            where = f"sample {i} of {n - 1}"
            if len(cand) == 0:
                raise UnreachableError(
                    f"no IK solution at {where} of the path: "
                    f"{_format_pose(f'T_base_{frame}', T[i])} is out of the arm's reach"
                )
            cand = prev + _wrap(cand - prev)
            q = cand[int(np.argmin(self.distance(cand, prev)))]
            step = np.abs(q - prev)
            j = int(np.argmax(step))
            if step[j] > max_joint_step_rad:
                raise ConfigurationFlipError(
                    f"the joint path jumps at {where}: joint {lim.names[j]!r} moves {math.degrees(step[j]):.2f} deg "
                    f"from the previous sample, more than {math.degrees(max_joint_step_rad):.2f} deg "
                    "(a singularity or a configuration flip on the path)"
                )
            bad = (q < lo - tol) | (q > hi + tol)
            if bad.any():
                j = int(np.flatnonzero(bad)[0])
                detail = (
                    f"{where} of the path: joint {lim.names[j]!r} = {math.degrees(q[j]):.2f} deg is "
                    f"outside [{math.degrees(lo[j]):.2f}, {math.degrees(hi[j]):.2f}] deg"
                )
                raise JointError(f"joint limit at {detail}", detail=detail)
            out[i] = np.clip(q, lo, hi)
            prev = out[i]
        # the closed form is the DH table's; check every sample on the model (vectorized) and
        # refine the few that miss (none for the repository's URDF, generated from the same table)
        frame_model = self.robot.model.frames[fid]
        got = self._chain.joint_poses(out)[:, frame_model.parentJoint] @ frame_model.placement.homogeneous
        pos = np.linalg.norm(got[:, :3, 3] - T[:, :3, 3], axis=1)
        rot = rotation_angle(got[:, :3, :3], T[:, :3, :3])
        cfg = self.config
        for i in np.flatnonzero((pos > cfg.refine_position_m) | (rot > cfg.refine_rotation_rad)).tolist():
            q, p_err, r_err = self._refine(out[i], pin.SE3(T[i][:3, :3], T[i][:3, 3]), fid)
            if p_err > cfg.position_tol_m or r_err > cfg.rotation_tol_rad:
                what = "q_start is not at the first pose" if i == 0 else f"no IK solution at sample {i} of {n - 1}"
                raise UnreachableError(f"{what} of the path: residual {p_err:.2e} m, {r_err:.2e} rad")
            out[i] = np.clip(q, lo, hi)
        return out

    # ---------------------------------------------------------------- internals
    def _frame(self, frame: str) -> tuple[int, np.ndarray]:
        got = self._frames.get(frame)
        if got is None:
            T_tool0_frame = self.robot.T_tool0(frame)
            got = (self.robot.frame_id(frame), pin.SE3(T_tool0_frame).inverse().homogeneous)
            self._frames[frame] = got
        return got

    def _residual(self, q: np.ndarray, target: pin.SE3, fid: int) -> tuple[np.ndarray, float, float]:
        """The target in the frame at ``q`` as a local error twist (6,), and its position [m]
        and rotation [rad] norms."""
        m, d = self.robot.model, self.robot.data
        pin.forwardKinematics(m, d, q)
        M = pin.updateFramePlacement(m, d, fid).actInv(target)
        e = np.concatenate([M.translation, pin.log3(M.rotation)])
        return e, float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))

    def _refine(self, q: np.ndarray, target: pin.SE3, fid: int) -> tuple[np.ndarray, float, float]:
        cfg = self.config
        e, pos, rot = self._residual(q, target, fid)
        for _ in range(cfg.max_refine_steps):
            if pos <= cfg.refine_position_m and rot <= cfg.refine_rotation_rad:
                break
            J = pin.computeFrameJacobian(self.robot.model, self.robot.data, q, fid, pin.ReferenceFrame.LOCAL)
            q = q + np.linalg.solve(J.T @ J + cfg.damping * np.eye(6), J.T @ e)
            e, pos, rot = self._residual(q, target, fid)
        return q, pos, rot

    def _within_limits(self, found: list[np.ndarray], outside: list[np.ndarray]) -> np.ndarray:
        """The distinct equivalents ``q + 2 pi k`` of the solutions that lie inside the limits
        (k,6); solutions with no equivalent inside go to ``outside``."""
        if not found:
            return np.zeros((0, 6))
        Q = self._distinct(np.array(found), modulo=True)
        tol = LIMIT_TOLERANCE_RAD
        k0 = np.ceil((self._lower - tol - Q) / TWO_PI)  # the lowest k of each joint (m,6)
        cand = Q[:, None, :] + TWO_PI * (k0[:, None, :] + self._k_steps[None])  # (m,c,6)
        ok = np.all((cand >= self._lower - tol) & (cand <= self._upper + tol), axis=-1)  # (m,c)
        outside.extend((Q + TWO_PI * k0)[~ok.any(axis=1)])  # each joint's lowest equivalent above its lower limit
        return np.clip(cand[ok], self._lower, self._upper)

    def _distinct(self, S: np.ndarray, modulo: bool = False) -> np.ndarray:
        """The rows of ``S`` (m,6) that differ from every earlier row by more than
        ``duplicate_tol_rad`` in some joint (modulo 2 pi if ``modulo``)."""
        if len(S) < 2:
            return S
        diff = S[:, None, :] - S[None, :, :]
        if modulo:
            diff = _wrap(diff)
        same = np.abs(diff).max(axis=-1) <= self.config.duplicate_tol_rad  # (m,m)
        dup = np.triu(same, k=1).any(axis=0)  # row j repeats an earlier row
        return S[~dup]

    def _fallback(self, target: pin.SE3, fid: int, seeds: list[np.ndarray]) -> tuple[np.ndarray, tuple[float, float]]:
        """Damped least squares within the limits from ``seeds`` and more; returns the distinct
        solutions (k,6) and the best residual (position [m], rotation [rad]) reached."""
        cfg = self.config
        rng = np.random.default_rng(cfg.seed)
        seeds = (
            seeds
            + [(self._lower + self._upper) / 2.0]
            + list(rng.uniform(self._lower, self._upper, size=(cfg.fallback_random_seeds, 6)))
        )
        m, d = self.robot.model, self.robot.data
        found: list[np.ndarray] = []
        best = (math.inf, math.inf)
        for q in seeds:
            q = np.array(q, dtype=float)
            e, pos, rot = self._residual(q, target, fid)
            lam = cfg.fallback_damping
            for _ in range(cfg.fallback_iterations):
                if pos <= cfg.refine_position_m and rot <= cfg.refine_rotation_rad:
                    break
                J = pin.computeFrameJacobian(m, d, q, fid, pin.ReferenceFrame.LOCAL)
                dq = np.linalg.solve(J.T @ J + lam * np.eye(6), J.T @ e)
                step = np.abs(dq).max()
                if step > cfg.max_step_rad:
                    dq *= cfg.max_step_rad / step
                q_new = np.clip(q + dq, self._lower, self._upper)
                e_new, pos_new, rot_new = self._residual(q_new, target, fid)
                if float(e_new @ e_new) < float(e @ e):  # accept, trust the linear model more
                    q, e, pos, rot = q_new, e_new, pos_new, rot_new
                    lam = max(lam / 3.0, 1e-12)
                else:  # reject, damp more; give up when even tiny steps do not help
                    lam *= 9.0
                    if lam > 1e6:
                        break
            if pos + 0.1 * rot < best[0] + 0.1 * best[1]:
                best = (pos, rot)
            if pos <= cfg.position_tol_m and rot <= cfg.rotation_tol_rad:
                found.append(q)
        return self._within_limits(found, []), best

    def _unreachable_message(
        self, frame: str, T: np.ndarray, best: tuple[float, float] | None, outside: list[np.ndarray]
    ) -> str:
        msg = f"no IK solution within the joint limits for {_format_pose(f'T_base_{frame}', T)}; "
        msg += (
            f"best residual {best[0]:.4f} m, {best[1]:.4f} rad"
            if best is not None
            else "the closed form has none (no numerical search)"
        )
        if outside:
            q = outside[0]
            i = int(np.argmax(np.maximum(self._lower - q, q - self._upper)))
            lim = self.robot.limits
            msg += (
                f"; {len(outside)} solution(s) exist outside the limits, e.g. joint {lim.names[i]!r} = "
                f"{math.degrees(q[i]):.2f} deg (limits [{math.degrees(lim.lower[i]):.2f}, "
                f"{math.degrees(lim.upper[i]):.2f}] deg)"
            )
        return msg
