"""A still scene for the simulated camera without the arm: the cell's table and any areas and
objects at given poses, rendered in-process (tests, ``bench/perception.py``). The same
renderer as the camera node's (:func:`sim_backend.stereo_camera.render_stereo`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from placebot.perception.config import CameraConfig
from placebot.physics.config import PhysicsConfig
from placebot.physics.world import PhysicsWorld
from placebot.shapes.base import Shape
from sim_backend.cell import table_shape
from sim_backend.config import SimConfig
from sim_backend.stereo_camera import SimStereoCapture, render_stereo, whiten


@dataclass(eq=False)
class StillScene:
    """A PyBullet client holding the table and ``bodies`` (name -> uid)."""

    world: PhysicsWorld
    bodies: dict[str, int] = field(default_factory=dict)
    poses: dict[str, np.ndarray] = field(default_factory=dict)

    def render(self, camera: CameraConfig, seq: int = 0) -> SimStereoCapture:
        return render_stereo(self.world.cid, camera, 0.0, seq)

    def mask(self, cap: SimStereoCapture, name: str) -> np.ndarray:
        return cap.uid == self.bodies[name]

    def close(self) -> None:
        self.world.close()


def still_scene(items: list[tuple[str, Shape, np.ndarray]], sim: SimConfig | None = None) -> StillScene:
    """The table of ``sim`` (the cell's defaults) and each ``(name, shape, T_base_shape)``."""
    s = sim or SimConfig()
    world = PhysicsWorld(PhysicsConfig())
    scene = StillScene(world)
    scene.bodies["table"] = world.add_static(table_shape(s.table_size_m, s.table_center_m, s.table_height_m)).uid
    for name, shape, T in items:
        scene.bodies[name] = world.add_static(shape, T).uid
        scene.poses[name] = np.asarray(T, dtype=float)
    whiten(world.cid)
    return scene
