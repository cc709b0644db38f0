"""Execute: carry out a place motion step by step on the arm and the gripper."""

from __future__ import annotations

import time
from collections.abc import Callable

from placebot.devices.arm import Arm
from placebot.devices.errors import ArmLostError, ArmUntrustedError, DeviceError, StoppedError
from placebot.devices.gripper import Gripper
from placebot.service.errors import RequestError
from placebot.service.planner import GripperStep, PlaceMotion, TrajectoryStep


def execute_stage(
    arm: Arm,
    gripper: Gripper | None,
    motion: PlaceMotion,
    cancelled: Callable[[], bool],
    on_first_sent: Callable[[], None] = lambda: None,
) -> list[dict]:
    """Run every step; return one record per step (``name``, ``kind``, ``duration_s``,
    ``trajectory_id``). Device failures become ``RequestError`` with the codes ``stopped``,
    ``arm_lost``, ``arm_untrusted`` and ``execution_failed``; ``cancelled()`` is polled during motion and
    between steps."""
    records: list[dict] = []
    sent = False

    def first(_tid: str) -> None:
        nonlocal sent
        if not sent:
            sent = True
            on_first_sent()

    try:
        for step in motion.steps:
            if cancelled():
                raise StoppedError(f"stopped before step {step.name!r}")
            t0 = time.monotonic()
            if isinstance(step, TrajectoryStep):
                out = arm.execute(step.trajectory, cancelled=cancelled, on_sent=first)
                records.append(
                    {
                        "name": step.name,
                        "kind": "trajectory",
                        "trajectory_id": out.trajectory_id,
                        "duration_s": time.monotonic() - t0,
                    }
                )
            elif isinstance(step, GripperStep):
                if gripper is None:
                    raise RequestError("execution_failed", f"step {step.name!r} needs a gripper and none is configured")
                if step.action == "open":
                    gripper.open(step.width_m)
                else:
                    gripper.close(step.width_m if step.width_m is not None else 0.0)
                records.append({"name": step.name, "kind": "gripper", "duration_s": time.monotonic() - t0})
    except StoppedError as exc:
        raise RequestError("stopped", f"motion stopped: {exc}") from exc
    except ArmLostError as exc:
        raise RequestError("arm_lost", str(exc)) from exc
    except ArmUntrustedError as exc:
        raise RequestError("arm_untrusted", str(exc)) from exc
    except DeviceError as exc:
        raise RequestError("execution_failed", str(exc)) from exc
    return records
