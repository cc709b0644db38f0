"""The objects' grasp sets (placebot/shapes/grasp_set.py): openings measured on the object,
the fingers clear of it, the gripper's body clear of it (checked exactly by the collision
scene), names, and the measuring functions on hand-made parts."""

import re

import numpy as np
import pytest

from placebot.geometry.primitives import box_between
from placebot.geometry.transforms import rotation_angle
from placebot.motion.collision.scene import CollisionScene
from placebot.motion.robot_model import RobotModel
from placebot.shapes.base import MAX_GRIPPER_OPENING_M, Grasp
from placebot.shapes.errors import ShapeError
from placebot.shapes.grasp_set import (
    FINGER_PATCH_X_M,
    FINGER_PATCH_Z_M,
    FINGER_THICKNESS_M,
    GraspFamily,
    grasp_set,
    line_intervals,
    measured_grasp,
    pinched_extent,
)
from placebot.shapes.registry import OBJECT_NAMES, get_shape

OWN = {
    "plate": "rim",
    "mug": "rim",
    "martini": "stem",
    "bowl": "rim",
    "candy-cane": "shaft",
    "disc": "edge",
    "spoon": "handle",
    "tuning-fork": "handle",
}
NAME = re.compile(r"^[a-z]+(-s[+-]\d{3})?(-az\d{3}(-t[+-]\d{2})?)?$")


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_every_object_has_its_own_grasp_first_and_variants(name):
    obj = get_shape(name, "object")
    assert obj.grasp is obj.grasps[0] and obj.grasp.name == OWN[name]
    assert len(obj.grasps) >= 6 and len(set(obj.grasp_names)) == len(obj.grasps)
    for g in obj.grasps:
        assert NAME.match(g.name), g.name
        assert 0 < g.width_m <= MAX_GRIPPER_OPENING_M
        R = np.asarray(g.T_object_tcp)[:3, :3]
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-12) and np.isclose(np.linalg.det(R), 1.0)
    assert obj.grasp_named(obj.grasps[-1].name) is obj.grasps[-1]
    with pytest.raises(ShapeError, match=rf"^object '{name}' has no grasp 'nope'; valid: {OWN[name]}, "):
        obj.grasp_named("nope")
    assert obj.to_json()["grasps"][0] == obj.grasp.to_json() == obj.to_json()["grasp"]


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_fingers_and_body_clear_the_object(name):
    """Every grasp: no point of the object's surface inside a finger plate at the grasp's
    opening (0.3 mm of tolerance for the sampled lines), and the gripper's body and flange out
    of the object by the collision scene's exact test."""
    obj = get_shape(name, "object")
    pts = obj.sample_surface(20000, seed=1)
    scene = CollisionScene(RobotModel(), get_shape("flat", "area"), obj)
    for g in obj.grasps:
        T = np.asarray(g.T_object_tcp)
        local = (pts - T[:3, 3]) @ T[:3, :3]
        in_patch = (
            (local[:, 0] >= FINGER_PATCH_X_M[0])
            & (local[:, 0] <= FINGER_PATCH_X_M[1])
            & (local[:, 2] >= FINGER_PATCH_Z_M[0])
            & (local[:, 2] <= FINGER_PATCH_Z_M[1])
        )
        y = np.abs(local[in_patch, 1])
        inside = (y > g.width_m / 2 + 3e-4) & (y < g.width_m / 2 + FINGER_THICKNESS_M - 3e-4)
        assert not inside.any(), (g.name, y[inside][:5])
        assert (y <= g.width_m / 2).any(), f"{g.name}: the fingers close on nothing"
        scene.set_grasp(T, g.width_m)  # raises CollisionError when the object is in the gripper's body


def test_variants_are_the_own_grasp_turned_and_tilted():
    martini = get_shape("martini", "object")
    own = np.asarray(martini.grasp.T_object_tcp)
    g = np.asarray(martini.grasp_named("stem-az090").T_object_tcp)
    Rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert np.allclose(g[:3, :3], Rz @ own[:3, :3]) and np.allclose(g[:3, 3], Rz @ own[:3, 3], atol=1e-9)
    tilted = np.asarray(martini.grasp_named("stem-az000-t-30").T_object_tcp)
    assert np.isclose(np.degrees(rotation_angle(tilted[:3, :3], own[:3, :3])), 30.0)
    assert np.allclose(tilted[:3, 1], own[:3, 1])  # tilted about the closing direction (the y axis)
    # a stem is a stem from every side: the same opening, 2 r + clearance
    p = martini.params
    for name in ("stem-az045", "stem-az270", "stem-az000-t-30"):
        assert abs(martini.grasp_named(name).width_m - (2 * p["stem_radius_m"] + p["grasp_clearance_m"])) < 2e-4
    # a bowl upside down in a rack is held by its foot ring: grasps that approach along +z
    bowl = get_shape("bowl", "object")
    feet = [g for g in bowl.grasps if g.name.startswith("foot")]
    assert feet and all(np.asarray(g.T_object_tcp)[2, 2] > 0.8 for g in feet)
    # slid up a spoon's handle: the same grasp 4 cm higher; a spoon on its handle is held at its tip
    spoon = get_shape("spoon", "object")
    low, high = (np.asarray(spoon.grasp_named(n).T_object_tcp) for n in ("handle", "handle-s+040-az000"))
    assert np.allclose(high[:3, :3], low[:3, :3]) and np.allclose(high[:3, 3] - low[:3, 3], [0.0, 0.0, 0.04])
    tip = np.asarray(spoon.grasp_named("tip-az000").T_object_tcp)
    assert tip[2, 2] == -1.0 and tip[2, 3] > spoon.params["handle_length_m"]


def test_line_intervals_and_the_pinched_extent():
    parts = [
        box_between((-0.005, -0.01, -0.01), (0.005, 0.01, 0.01)),  # 1 cm thick along x
        box_between((0.03, -0.01, -0.01), (0.04, 0.01, 0.01)),
    ]  # 2.5 cm beyond it
    origins = np.array([[-0.1, 0.0, 0.0], [-0.1, 0.0, 0.5]])
    iv = line_intervals(parts, origins, np.array([1.0, 0.0, 0.0]))
    assert np.allclose(iv[0], [(0.095, 0.105), (0.13, 0.14)]) and iv[1] == []
    # from the middle of the first box: the second lies beyond the fingers' reach (clearance/2 + thickness)
    centred = line_intervals(parts, np.zeros((1, 3)), np.array([1.0, 0.0, 0.0]))
    assert pinched_extent(centred, 0.008, 0.01) == pytest.approx((-0.005, 0.005))
    # a finger plate 2 cm thick would reach it: then it is pinched too
    assert pinched_extent(centred, 0.025, 0.01) == pytest.approx((-0.005, 0.04))
    assert pinched_extent([[(0.01, 0.02)]], 0.008, 0.01) is None  # no material at s = 0


def test_measured_grasp_and_its_limits():
    slab = [box_between((-0.1, -0.1, -0.004), (0.1, 0.1, 0.004))]  # an 8 mm slab, closing along z
    T = np.eye(4)
    T[:3, :3] = np.column_stack([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])  # x, y (closing), z (approach)
    T[:3, 3] = (0.0, 0.001, 0.003)  # 3 mm off the slab's middle
    g = measured_grasp(slab, T, "slab", 0.01)
    assert isinstance(g, Grasp) and g.name == "slab" and g.width_m == pytest.approx(0.018)
    assert np.allclose(np.asarray(g.T_object_tcp)[:3, 3], [0.0, 0.001, 0.0])  # centred between the fingers
    thick = [box_between((-0.1, -0.1, -0.03), (0.1, 0.1, 0.03))]
    assert measured_grasp(thick, T, "thick", 0.01) is None  # 7 cm: more than the gripper opens
    far = np.array(T)
    far[:3, 3] = (0.0, 0.5, 0.0)
    assert measured_grasp(slab, far, "far", 0.01) is None  # nothing between the fingers
    own = Grasp(T_object_tcp=T, width_m=0.02, name="slab")
    got = grasp_set(slab, own, (GraspFamily("slab", T, (0.0, 90.0), (0.0, 20.0), "x", 0.01),))
    assert [x.name for x in got] == ["slab", "slab-az000-t+20", "slab-az090", "slab-az090-t+20"]
    assert got[0].width_m == pytest.approx(0.018) and got[0].name == "slab"  # the own grasp measured too
    with pytest.raises(ShapeError, match=r"^GraspFamily.tilt_axis 'z' is unknown; valid: 'x', 'y'$"):
        GraspFamily("slab", T, tilt_axis="z")
    with pytest.raises(ShapeError, match=r"^GraspFamily.back_off_m must be in \[0, 0.07\) m"):
        GraspFamily("slab", T, back_off_m=0.1)
