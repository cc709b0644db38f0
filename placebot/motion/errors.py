"""Errors of the motion layer: the robot model, inverse kinematics, collisions, trajectories, plans."""

from placebot.errors import PlacebotError


class MotionError(PlacebotError):
    """Base of every motion error."""


class RobotModelError(MotionError):
    """The robot description is missing or malformed, or a name (joint, frame) is unknown."""


class JointError(MotionError):
    """A joint vector has the wrong length, is not finite, or lies outside the joint limits.

    ``detail``: the message without the words that name the error's kind (e.g. without its
    leading ``joint limit at``), for a caller that names the kind itself."""

    def __init__(self, message: str, detail: str | None = None) -> None:
        super().__init__(message)
        self.detail = message if detail is None else detail


class UnreachableError(MotionError):
    """No inverse-kinematics solution within the joint limits; the message carries the residual."""


class CollisionError(MotionError):
    """A configuration or a path segment is in collision; the message names the two bodies."""


class TrajectoryError(MotionError):
    """A trajectory could not be computed within the limits, or the limits are malformed."""


class PositionLimitError(TrajectoryError):
    """A trajectory would leave a joint's position limits (e.g. it overshoots from its start velocity)."""


class ConfigurationFlipError(TrajectoryError):
    """A joint path jumps between two samples: a singularity or a configuration flip on the path."""


class PlanningError(MotionError):
    """A place motion was rejected; the message says which segment failed and why."""


class MotionLimitsError(TrajectoryError):
    """Motion limits (velocity, acceleration, jerk, speed scale, controller rate) are malformed
    or exceed the arm's published ceiling."""


class JointLimitsError(MotionError):
    """A joint-limits configuration is malformed, or it widens the robot's own limits."""


class IKConfigError(MotionError):
    """An inverse-kinematics setting is malformed."""


class CollisionConfigError(MotionError):
    """A collision-checking setting or the cell layout is malformed."""


class PlaceConfigError(PlanningError):
    """A place-motion setting is malformed."""
