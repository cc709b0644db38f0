"""A joint trajectory as the arm node receives it: waypoints in time, to be followed exactly.

The planner (Ruckig, in ``placebot.motion``) samples its time-optimal trajectory densely
enough that the node may interpolate linearly between waypoints (cubic with the velocities
when given).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from placebot.devices.errors import TrajectoryFormatError

MAX_WAYPOINTS = 100_000


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """Waypoints ``position_rad`` (N,J) [rad] at ``time_from_start_s`` (N,) [s], strictly
    increasing from >= 0, for the joints ``joint_names`` (J); optional ``velocity_rad_s``
    (N,J) [rad/s]."""

    joint_names: tuple[str, ...]
    time_from_start_s: np.ndarray
    position_rad: np.ndarray
    velocity_rad_s: np.ndarray | None = None

    def __post_init__(self) -> None:
        names = tuple(self.joint_names)
        if not names or not all(isinstance(n, str) and n for n in names) or len(set(names)) != len(names):
            raise TrajectoryFormatError(f"joint_names must be distinct non-empty strings, got {list(names)!r}")
        object.__setattr__(self, "joint_names", names)
        t = _array("time_from_start_s", self.time_from_start_s, 1)
        q = _array("position_rad", self.position_rad, 2)
        n, j = len(t), len(names)
        if not 1 <= n <= MAX_WAYPOINTS:
            raise TrajectoryFormatError(f"a trajectory needs 1 to {MAX_WAYPOINTS} waypoints, got {n}")
        if q.shape != (n, j):
            raise TrajectoryFormatError(f"position_rad must have shape ({n}, {j}) (waypoints x joints), got {q.shape}")
        if t[0] < 0 or np.any(np.diff(t) <= 0):
            raise TrajectoryFormatError("time_from_start_s must start at >= 0 s and increase strictly")
        object.__setattr__(self, "time_from_start_s", t)
        object.__setattr__(self, "position_rad", q)
        if self.velocity_rad_s is not None:
            v = _array("velocity_rad_s", self.velocity_rad_s, 2)
            if v.shape != (n, j):
                raise TrajectoryFormatError(f"velocity_rad_s must have shape ({n}, {j}), got {v.shape}")
            object.__setattr__(self, "velocity_rad_s", v)

    @property
    def duration_s(self) -> float:
        """Time of the last waypoint [s]."""
        return float(self.time_from_start_s[-1])

    @property
    def num_waypoints(self) -> int:
        return len(self.time_from_start_s)

    def to_json(self) -> dict:
        out = {
            "joint_names": list(self.joint_names),
            "time_from_start_s": self.time_from_start_s.tolist(),
            "position_rad": self.position_rad.tolist(),
        }
        if self.velocity_rad_s is not None:
            out["velocity_rad_s"] = self.velocity_rad_s.tolist()
        return out

    @classmethod
    def from_json(cls, d: dict) -> JointTrajectory:
        if not isinstance(d, dict):
            raise TrajectoryFormatError(f"a trajectory must be a JSON object, got {type(d).__name__}")
        missing = [k for k in ("joint_names", "time_from_start_s", "position_rad") if k not in d]
        if missing:
            raise TrajectoryFormatError(f"trajectory misses {', '.join(missing)}")
        names = d["joint_names"]
        if not isinstance(names, list):
            raise TrajectoryFormatError(f"joint_names must be a list of strings, got {names!r}")
        return cls(tuple(names), d["time_from_start_s"], d["position_rad"], d.get("velocity_rad_s"))


def _array(name: str, value: object, ndim: int) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TrajectoryFormatError(f"{name} is not a numeric array of {ndim} dimension(s): {exc}") from exc
    if a.ndim != ndim:
        raise TrajectoryFormatError(f"{name} must have {ndim} dimension(s), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise TrajectoryFormatError(f"{name} has non-finite values (NaN or inf); expected finite numbers")
    return a
