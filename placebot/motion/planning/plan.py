"""A planned place motion: its segments, each sampled at the controller rate, in order.

Segments (``kind``): ``approach`` (``joint``: the Ruckig move from the current joints to the
pre-place configuration), ``descent`` (``cartesian``: the tool on a straight line into the
placement), ``release`` (``gripper``: the gripper opens to ``width_m`` while the arm waits),
``retreat`` (``cartesian``: the same line back out, the object left behind). Each holds its
duration [s], its start [s] from the beginning of the plan, and its samples ``t`` (from the
segment's start) [s], ``q`` [rad], ``qd`` [rad/s], ``qdd`` [rad/s^2] and ``qddd`` [rad/s^3],
one every ``1 / rate_hz``; each ends at rest where the next one begins.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from placebot.errors import choices
from placebot.motion.errors import PlanningError
from placebot.motion.trajectory.base import TrajectorySamples

SEGMENT_KINDS: tuple[str, ...] = ("joint", "cartesian", "gripper")


@dataclass(frozen=True, eq=False)
class Segment:
    """One segment of a place motion (see the module)."""

    name: str
    kind: str
    start_s: float
    samples: TrajectorySamples
    width_m: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in SEGMENT_KINDS:
            raise PlanningError(f"segment kind {self.kind!r} is unknown; valid: {choices(SEGMENT_KINDS)}")

    @property
    def duration_s(self) -> float:
        return float(self.samples.t[-1])

    def to_json(self) -> dict:
        s = self.samples
        out = {
            "name": self.name,
            "kind": self.kind,
            "start_s": self.start_s,
            "duration_s": self.duration_s,
            "t": s.t.tolist(),
            "q": s.q.tolist(),
            "qd": s.qd.tolist(),
            "qdd": s.qdd.tolist(),
            "qddd": s.qddd.tolist(),
        }
        if self.width_m is not None:
            out["width_m"] = self.width_m
        return out


@dataclass(frozen=True, eq=False)
class PlacePlan:
    """The place motion: ``segments`` in order, for joints ``joint_names`` sampled at
    ``rate_hz`` [Hz]; ``q_start`` and ``q_final`` (6,) [rad]; the tool's goal and pre-place
    poses ``T_base_tcp_goal``/``T_base_tcp_preplace`` (4,4); the insertion direction used (area
    frame, unit) and the withdrawal distance [m]; the grasp held (``grasp_name``), its and the
    release's openings [m]; how many
    (direction, IK solution) attempts it took and the planning time [s]."""

    segments: tuple[Segment, ...]
    joint_names: tuple[str, ...]
    rate_hz: float
    q_start: np.ndarray
    q_final: np.ndarray
    T_base_tcp_goal: np.ndarray
    T_base_tcp_preplace: np.ndarray
    insertion_direction: np.ndarray
    approach_distance_m: float
    grasp_width_m: float
    release_width_m: float
    attempts: int
    planning_time_s: float
    grasp_name: str = "default"

    @property
    def duration_s(self) -> float:
        """Total duration [s]."""
        return float(sum(s.duration_s for s in self.segments))

    def segment(self, name: str) -> Segment:
        """The segment called ``name``; :class:`PlanningError` listing the names otherwise."""
        for s in self.segments:
            if s.name == name:
                return s
        raise PlanningError(f"no segment {name!r}; the plan has {choices(s.name for s in self.segments)}")

    def to_json(self) -> dict:
        """Everything as JSON-ready types (poses as row-major nested lists)."""
        return {
            "joint_names": list(self.joint_names),
            "rate_hz": self.rate_hz,
            "duration_s": self.duration_s,
            "q_start": self.q_start.tolist(),
            "q_final": self.q_final.tolist(),
            "T_base_tcp_goal": self.T_base_tcp_goal.tolist(),
            "T_base_tcp_preplace": self.T_base_tcp_preplace.tolist(),
            "insertion_direction": self.insertion_direction.tolist(),
            "approach_distance_m": self.approach_distance_m,
            "grasp": self.grasp_name,
            "grasp_width_m": self.grasp_width_m,
            "release_width_m": self.release_width_m,
            "attempts": self.attempts,
            "planning_time_s": self.planning_time_s,
            "segments": [s.to_json() for s in self.segments],
        }
