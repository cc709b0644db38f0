"""Hardware interfaces: small abstract bases for the arm, the gripper and the camera, a
registry of implementations by kind and name, and the Zenoh clients of an arm node.

The daemon only talks to these interfaces; a real driver and the simulated cell are Zenoh
nodes that serve the keys of :mod:`placebot.devices.arm_protocol` (docs/protocol.md), and
:class:`~placebot.devices.zenoh_arm.ZenohArm` / :class:`~placebot.devices.zenoh_gripper.ZenohGripper`
are their clients.
"""

from placebot.devices.arm import Arm, JointState, TrajectoryOutcome
from placebot.devices.camera import Camera, StereoFrame
from placebot.devices.gripper import Gripper, GripperState
from placebot.devices.registry import device_types, make_device, register_device
from placebot.devices.trajectory import JointTrajectory

__all__ = [
    "Arm",
    "Camera",
    "Gripper",
    "GripperState",
    "JointState",
    "JointTrajectory",
    "StereoFrame",
    "TrajectoryOutcome",
    "device_types",
    "make_device",
    "register_device",
]
