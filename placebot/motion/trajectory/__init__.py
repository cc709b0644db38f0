"""Jerk-limited, time-optimal joint trajectories (Ruckig) and timed joint paths.

- :func:`joint_trajectory`: point to point in joint space, every joint synchronized, from any
  start state within the limits to rest; :func:`joint_waypoints_trajectory` stops at each of
  several waypoints.
- :func:`time_path`: a joint path (:class:`JointPath`, e.g. the place motion's straight tool
  line solved by inverse kinematics) timed within the same limits.
- Every trajectory (:class:`Trajectory`) lasts a whole number of controller cycles, ends at
  rest exactly at its goal and samples as ``(t, q, qd, qdd, qddd)`` at the controller rate.
"""

from placebot.motion.trajectory.base import Trajectory, TrajectorySamples, sample_times
from placebot.motion.trajectory.check import check_samples
from placebot.motion.trajectory.joint import joint_trajectory, joint_waypoints_trajectory
from placebot.motion.trajectory.joint_path import JointPath
from placebot.motion.trajectory.line import interpolate_line, line_steps
from placebot.motion.trajectory.path_timing import path_speed_limits, time_path
from placebot.motion.trajectory.path_trajectory import PathTrajectory
from placebot.motion.trajectory.piecewise_jerk import PiecewiseJerkTrajectory

__all__ = [
    "JointPath",
    "PathTrajectory",
    "PiecewiseJerkTrajectory",
    "Trajectory",
    "TrajectorySamples",
    "check_samples",
    "interpolate_line",
    "joint_trajectory",
    "joint_waypoints_trajectory",
    "line_steps",
    "path_speed_limits",
    "sample_times",
    "time_path",
]
