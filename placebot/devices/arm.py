"""The arm interface: joint state, trajectory execution, an immediate stop, liveliness."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from placebot.devices.trajectory import JointTrajectory

TERMINAL_STATES: tuple[str, ...] = ("done", "failed", "stopped")


@dataclass(frozen=True, eq=False)
class JointState:
    """The arm's joints at ``stamp_s`` [s, the node's clock]: ``position_rad`` (J,) [rad],
    ``velocity_rad_s`` (J,) [rad/s]; ``moving`` while a trajectory runs."""

    stamp_s: float
    joint_names: tuple[str, ...]
    position_rad: np.ndarray
    velocity_rad_s: np.ndarray
    moving: bool
    trajectory_id: str | None = None


@dataclass(frozen=True)
class TrajectoryOutcome:
    """How a trajectory ended: ``state`` is one of :data:`TERMINAL_STATES`."""

    trajectory_id: str
    state: str
    message: str = ""
    duration_s: float = 0.0


class Arm(ABC):
    """A position-controlled arm. Implementations: ``placebot.devices.zenoh_arm.ZenohArm``
    (any arm node: the simulated cell or the Viper driver)."""

    @property
    @abstractmethod
    def joint_names(self) -> tuple[str, ...]:
        """The joints in the order of every joint vector."""

    @abstractmethod
    def is_alive(self) -> bool:
        """True while the arm answers (its node's liveliness token is present)."""

    @abstractmethod
    def joint_state(self) -> JointState:
        """The latest joint state; raises ``ArmLostError`` when there is none or it is stale."""

    @abstractmethod
    def execute(
        self,
        trajectory: JointTrajectory,
        cancelled: Callable[[], bool] | None = None,
        on_sent: Callable[[str], None] | None = None,
    ) -> TrajectoryOutcome:
        """Run ``trajectory`` to its end and return its outcome (state ``done``).

        ``on_sent(trajectory_id)`` is called once the arm accepted it. While it runs,
        ``cancelled()`` is polled: when true the arm is stopped and ``StoppedError`` raised.
        Raises ``ExecutionError`` (rejected, failed, overran, ended off target),
        ``ArmLostError`` (liveliness or joint state lost: the arm is told to stop) or
        ``StoppedError`` (halted by a stop).
        """

    @abstractmethod
    def stop(self, reason: str = "stop requested") -> None:
        """Halt any motion at once (never blocks for long, never raises for a lost arm)."""

    def close(self) -> None:
        """Release the arm's resources (subscriptions, connections)."""
