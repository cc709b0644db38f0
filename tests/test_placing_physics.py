"""The acceptance cases of the placing world: real shapes, real lowering, real PyBullet,
and the preference table — the same path the dataset build takes."""

import numpy as np
import pytest

from placebot.candidates.config import CandidateConfig
from placebot.candidates.generate import lower_onto
from placebot.geometry.transforms import make_pose, rot_x, rot_z
from placebot.labels.preferences import preferred
from placebot.physics.stability import simulate_placements
from placebot.physics.world import PhysicsWorld
from placebot.shapes.registry import get_shape

UPRIGHT = np.eye(3)
UPSIDE_DOWN = rot_x(np.pi)
NORMAL_ALONG_X = rot_z(np.pi / 2) @ rot_x(np.pi / 2)  # orientation 6: model z -> area +x


def centred(obj, R, centre):
    """T_area_object with rotation R and the object's bounding-box centre at ``centre``."""
    v = np.concatenate([p.vertices for p in obj.parts]) @ R.T
    return make_pose(R, np.asarray(centre, float) - (v.min(axis=0) + v.max(axis=0)) / 2)


def place(obj_name, area_name, R, start_centre):
    """Lower the object from a free start onto the area, simulate it, and judge it."""
    obj, area = get_shape(obj_name, "object"), get_shape(area_name, "area")
    T0 = centred(obj, R, start_centre)
    with PhysicsWorld() as w:
        a, b = w.add_static(area), w.add_dynamic(obj)
        w.set_pose(b, T0)
        assert w.min_distance(b, a, 1.0) > 0.0, "the start pose must be free"
        T, supported = lower_onto(w, b, a, obj, area, T0, CandidateConfig())
    assert supported
    r = simulate_placements(obj, area, T)
    return T, r, bool(preferred(obj, area, r.rest_poses)[0])


def test_plate_standing_in_a_rack_1_slot_is_stable_and_preferred():
    x = get_shape("rack-1", "area").params["slot_centres_x_m"][1]
    T, r, pref = place("plate", "rack-1", NORMAL_ALONG_X, [x, 0.0, 0.32])
    # it came down into the slot onto the base wires: its centre (the model origin, on the
    # plate's axis) 12.5 cm above the grid top
    assert T[2, 3] == pytest.approx(0.036 + 0.125, abs=0.01)
    assert r.stable[0] and pref


def test_plate_lying_on_top_of_rack_pegs_is_not_preferred():
    T, r, pref = place("plate", "rack-1", UPRIGHT, [-0.12, 0.0, 0.30])
    assert not (r.stable[0] and pref)


def test_martini_hung_by_its_foot_in_the_stemware_holder():
    holder = get_shape("stemware-holder", "area")
    top = holder.params["rail_top_z_m"]
    # upside down, stem in the gap, foot 1.5 cm above the rails, bowl hanging below them
    martini = get_shape("martini", "object")
    h = martini.bounds[1, 2]
    T, r, pref = place("martini", "stemware-holder", UPSIDE_DOWN, [0.02, 0.0, top + 0.015 - h / 2])
    # the foot (4 mm thick; the origin is its outer face) rests on the rails
    assert T[2, 3] == pytest.approx(top + 0.004 + 0.0005, abs=0.001)
    assert r.stable[0] and pref


def test_martini_on_flat_upright_preferred_upside_down_not():
    martini_h = get_shape("martini", "object").bounds[1, 2]
    _, up, up_pref = place("martini", "flat", UPRIGHT, [0.0, 0.0, martini_h / 2 + 0.05])
    assert up.stable[0] and up_pref
    _, down, down_pref = place("martini", "flat", UPSIDE_DOWN, [0.0, 0.0, martini_h / 2 + 0.05])
    assert down.stable[0] and not down_pref


def test_disc_hangs_on_the_hook_through_its_hole():
    hook = get_shape("hook", "area")
    p0, axis = np.array(hook.params["rod_start_m"]), np.array(hook.params["rod_axis"])
    centre = p0 + 0.05 * axis  # the disc's centre on the rod's axis, 5 cm out
    _, r, pref = place("disc", "hook", NORMAL_ALONG_X, centre)
    assert r.stable[0] and pref
    # and lying across the rod, off its centre line, it tips off
    _, r2, _ = place("disc", "hook", UPRIGHT, centre + [0.025, 0.015, 0.03])
    assert not r2.stable[0]


def test_spoon_stands_in_the_pen_holder_and_lies_on_the_table():
    spoon_len = get_shape("spoon", "object").bounds[1, 2]
    # handle down, leaning in the cup
    _, r, pref = place("spoon", "pen-holder", rot_x(np.deg2rad(20)), [0.0, 0.0, spoon_len / 2 + 0.02])
    assert r.stable[0] and pref
    _, r2, pref2 = place("spoon", "flat", rot_x(np.pi / 2), [0.0, 0.0, 0.05])
    assert r2.stable[0] and pref2


def test_a_knife_edge_balance_is_not_stable():
    """A glass whose foot is centred on one thin wire stays in a perfectly symmetric
    simulation when released at rest, and falls at the slightest nudge: not stable."""
    from placebot.geometry.primitives import box_between, rod
    from placebot.physics.config import StabilityConfig
    from placebot.shapes.base import Shape

    wire = Shape(
        name="wire",
        kind="area",
        frame="test",
        params={},
        parts=(
            rod([-0.2, 0.0, 0.05], [0.2, 0.0, 0.05], 0.002),
            box_between((-0.21, -0.005, 0.0), (-0.19, 0.005, 0.05)),
            box_between((0.19, -0.005, 0.0), (0.21, 0.005, 0.05)),
        ),
    )
    martini = get_shape("martini", "object")
    T = make_pose(np.eye(3), [0.0, 0.0, 0.052 + 0.0005])
    at_rest = simulate_placements(martini, wire, T, StabilityConfig(perturb=False))
    judged = simulate_placements(martini, wire, T)
    assert at_rest.stable[0]
    assert not judged.stable[0] and judged.stable_at_rest[0]
