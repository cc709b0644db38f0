"""The 18 orientations paired with every candidate location (paper: Learning Experiments).

Each orientation is ``R_area_object = Rz(yaw) @ Rx(tilt)``: the object's principal axis (its
model z: the opening of a mug, the normal of a plate, the long axis of a spoon) is tilted by
``tilt`` about x and the result turned by ``yaw`` about the vertical. The set covers the
poses the study's preferences need and their wrong twins:

===========  =======  =====================================  ==========================
index        tilt     yaw                                    e.g.
===========  =======  =====================================  ==========================
0-1          0        0, 90 deg                              upright glass, hanging cane
2-3          180 deg  0, 90 deg                              upside-down bowl
4-11         90 deg   0, 45, ..., 315 deg                    plate in a slot, spoon lying
12-14        45 deg   0, 120, 240 deg                        slanted, opening up
15-17        135 deg  0, 120, 240 deg                        slanted, opening down
===========  =======  =====================================  ==========================

With tilt 90 deg the object's model +y points up, so a spoon (bowl open to +y) lies on its
back and a tuning fork (tines side by side along x) lies flat.
"""

from __future__ import annotations

import numpy as np

from placebot.geometry.transforms import rot_x, rot_z

ORIENTATION_SPECS: tuple[tuple[float, float], ...] = (
    tuple((0.0, y) for y in (0.0, 90.0))
    + tuple((180.0, y) for y in (0.0, 90.0))
    + tuple((90.0, 45.0 * k) for k in range(8))
    + tuple((45.0, 120.0 * k) for k in range(3))
    + tuple((135.0, 120.0 * k) for k in range(3))
)
"""(tilt, yaw) in degrees for each of the 18 orientations."""

NUM_ORIENTATIONS = len(ORIENTATION_SPECS)


def orientation_matrices() -> np.ndarray:
    """The 18 rotations (18,3,3) ``R_area_object``."""
    return np.stack([rot_z(np.deg2rad(y)) @ rot_x(np.deg2rad(t)) for t, y in ORIENTATION_SPECS])
