"""A way out from wherever the arm stopped: back along the place motion it was carrying out,
then to the ready pose (pure numpy on top of the timing of :mod:`placebot.motion.trajectory`).

The daemon records each place motion it executes as a :class:`MotionRecord` (the joint path of
every segment: ``approach``, ``descent``, ``release``, ``retreat``), kept on disk until the
motion ends, so that a daemon started after a crash still knows it. :func:`plan_recovery`
finds the point of the recorded path nearest to the arm's joints and plans:

1. ``withdraw``: in the descent or at the release, straight back up the descent's line to the
   pre-place pose (the line reversed, checked when it was planned); in the retreat, on up the
   retreat to its end (going back would re-enter the area);
2. ``back``: the approach reversed, to the joints the motion started from;
3. ``ready``: a time-optimal joint move (Ruckig) to the ready pose, when not there yet.

Each joint path runs within the slowed line limits (``withdraw``) or the motion limits
(``back``, ``ready``), at rest at both ends. When there is no record, or the arm is more than
``max_offset_rad`` from every point of it, the way out is a straight withdrawal of the tool
along the base's +z by ``withdraw_m`` [m] (joints tracked by IK), then ``ready``. At the
ready pose (within 1 mrad) nothing moves.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from placebot.motion.errors import MotionError, PlanningError
from placebot.motion.ik import InverseKinematics
from placebot.motion.limits_config import MotionLimits
from placebot.motion.robot_model import RobotModel
from placebot.motion.trajectory import JointPath, joint_trajectory, time_path
from placebot.motion.trajectory.base import TrajectorySamples

RECORD_STEP_RAD = 0.01
"""A recorded path keeps a sample every this much joint motion [rad, largest joint]."""
MAX_OFFSET_RAD = 0.05
WITHDRAW_M = 0.08
AT_READY_RAD = 1e-3
LINE_SEGMENTS = ("descent", "release", "retreat")


def thin_path(q: np.ndarray, step_rad: float = RECORD_STEP_RAD) -> np.ndarray:
    """The samples of ``q`` (N, J) [rad] about ``step_rad`` apart (largest joint change), the
    first and the last kept; repeated samples (a dwell) become one."""
    q = np.asarray(q, dtype=float)
    keep = [0]
    for i in range(1, len(q)):
        if np.max(np.abs(q[i] - q[keep[-1]])) >= step_rad:
            keep.append(i)
    if np.max(np.abs(q[-1] - q[keep[-1]])) > 0:
        keep.append(len(q) - 1)
    return q[keep]


@dataclass(frozen=True)
class MotionRecord:
    """The executed motion's segments in order: ``(name, joint samples (N, J) [rad])``."""

    segments: tuple[tuple[str, np.ndarray], ...]

    @classmethod
    def of(cls, segments: list[tuple[str, np.ndarray]]) -> MotionRecord:
        return cls(tuple((name, thin_path(q)) for name, q in segments))

    def to_json(self) -> dict[str, Any]:
        return {"segments": [{"name": n, "position_rad": q.tolist()} for n, q in self.segments]}

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> MotionRecord:
        try:
            segs = tuple((str(s["name"]), np.asarray(s["position_rad"], dtype=float)) for s in d["segments"])
        except (KeyError, TypeError, ValueError) as exc:
            raise PlanningError(f"the motion record is malformed: {exc}") from exc
        if not segs or any(q.ndim != 2 or len(q) == 0 or not np.all(np.isfinite(q)) for _, q in segs):
            raise PlanningError("the motion record has an empty or non-finite segment")
        return cls(segs)


@dataclass(frozen=True)
class Recovery:
    """The way out: ``steps`` (name, samples), ``source`` (``record``, ``withdraw``, or ``ready``
    when the arm is at the ready pose already and nothing moves), and
    where on the record the arm was (``segment``, ``offset_rad``; None without a record)."""

    steps: tuple[tuple[str, TrajectorySamples], ...]
    source: str
    segment: str | None
    offset_rad: float | None


def _timed(qs: list[np.ndarray], limits: MotionLimits) -> TrajectorySamples | None:
    q = np.asarray(qs, dtype=float)
    q = q[np.r_[True, np.any(np.abs(np.diff(q, axis=0)) > 1e-9, axis=1)]]
    if len(q) < 2:
        return None
    if len(q) == 2:  # a spline needs no more than the two ends; time it as a joint move
        return joint_trajectory(q[0], q[1], limits).sample(limits.rate_hz)
    return time_path(JointPath(q), limits).sample(limits.rate_hz)


def _locate(record: MotionRecord, q: np.ndarray) -> tuple[int, int, float]:
    """(segment index, sample index, distance [rad, largest joint]) of the nearest recorded sample."""
    best = (0, 0, np.inf)
    for k, (_, qs) in enumerate(record.segments):
        d = np.max(np.abs(qs - q), axis=1)
        i = int(np.argmin(d))
        if d[i] < best[2]:
            best = (k, i, float(d[i]))
    return best


def plan_recovery(
    robot: RobotModel,
    q_current: object,
    record: MotionRecord | None,
    q_ready: np.ndarray,
    limits: MotionLimits,
    line_limits: MotionLimits,
    max_offset_rad: float = MAX_OFFSET_RAD,
    withdraw_m: float = WITHDRAW_M,
) -> Recovery:
    """The way out (module doc) from joints ``q_current`` (6,) [rad]; :class:`PlanningError`
    naming the step that cannot be planned."""
    q0 = robot.check_joints(q_current, "q_current")
    if np.max(np.abs(q0 - q_ready)) <= AT_READY_RAD:
        return Recovery((), "ready", None, None)
    withdraw: list[np.ndarray] = [q0]
    back: list[np.ndarray] = []
    segment = offset = None
    source = "withdraw"
    if record is not None:
        k, i, offset = _locate(record, q0)
        segment = record.segments[k][0]
        if offset <= max_offset_rad:
            source = "record"
            withdraw, back = _back_along(record, k, i, q0)
    if source == "withdraw":
        withdraw = _straight_up(robot, q0, withdraw_m)
    steps: list[tuple[str, TrajectorySamples]] = []
    try:
        for name, qs, lim in (("withdraw", withdraw, line_limits), ("back", back, limits)):
            smp = _timed(qs, lim) if qs else None
            if smp is not None:
                steps.append((name, smp))
        q_end = steps[-1][1].q[-1] if steps else q0
        if np.max(np.abs(q_end - q_ready)) > AT_READY_RAD:
            lo, hi = robot.limits.lower, robot.limits.upper
            steps.append(("ready", joint_trajectory(q_end, q_ready, limits, q_min=lo, q_max=hi).sample(limits.rate_hz)))
    except MotionError as exc:
        raise PlanningError(f"recovery: {exc}") from exc
    return Recovery(tuple(steps), source, segment, offset)


def _back_along(record: MotionRecord, k: int, i: int, q0: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The withdrawal (to the pre-place pose) and the way back (the approach reversed) from
    sample ``i`` of segment ``k``."""
    names = [n for n, _ in record.segments]
    seg = dict(record.segments)
    name = names[k]
    withdraw: list[np.ndarray] = [q0]
    if name == "retreat":
        withdraw += list(seg["retreat"][i + 1 :])
    elif name in LINE_SEGMENTS:
        up = seg["descent"] if "descent" in seg else seg[name]
        j = int(np.argmin(np.max(np.abs(up - q0), axis=1)))
        withdraw += list(up[:j][::-1])
    approach = seg.get("approach")
    if approach is None:
        return withdraw, []
    if name == "approach":
        return [q0], [q0] + list(approach[:i][::-1])
    return withdraw, [withdraw[-1]] + list(approach[::-1])


def _straight_up(robot: RobotModel, q0: np.ndarray, withdraw_m: float) -> list[np.ndarray]:
    T0 = robot.fk(q0, "tcp")
    n = max(2, int(np.ceil(withdraw_m / 0.005)) + 1)
    line = np.repeat(T0[None], n, axis=0)
    line[:, 2, 3] = T0[2, 3] + np.linspace(0.0, withdraw_m, n)
    try:
        qs = InverseKinematics(robot).track(line, q0, "tcp", 0.05)
    except MotionError as exc:
        raise PlanningError(f"recovery: withdraw: the tool cannot rise {withdraw_m} m straight up: {exc}") from exc
    return [q0] + list(qs[1:])
