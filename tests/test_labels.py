import numpy as np
import pytest

from placebot.dataset.pairs import STUDY_PAIRS
from placebot.geometry.transforms import make_pose, rot_x, rot_z
from placebot.labels.errors import LabelError
from placebot.labels.preferences import PREFERENCE_RULES, Axis, Inside, preferred, rule_for
from placebot.shapes.registry import get_shape


def test_one_rule_per_study_pair():
    assert set(PREFERENCE_RULES) == {(p.object, p.area) for p in STUDY_PAIRS}
    for r in PREFERENCE_RULES.values():
        assert r.why and r.describe()


def test_axis_directions(test_box):
    flat = get_shape("flat", "area")
    T = np.stack(
        [
            make_pose(R)
            for R in (
                np.eye(3),
                rot_x(np.pi),
                rot_x(np.pi / 2),
                rot_z(np.pi / 2) @ rot_x(np.pi / 2),
                rot_x(np.deg2rad(30)),
            )
        ]
    )
    hold = lambda d, deg: Axis(d, deg).holds(test_box, flat, T).tolist()  # noqa: E731
    assert hold("up", 15) == [True, False, False, False, False]
    assert hold("up", 31) == [True, False, False, False, True]
    assert hold("down", 15) == [False, True, False, False, False]
    assert hold("vertical", 15) == [True, True, False, False, False]
    assert hold("horizontal", 15) == [False, False, True, True, False]
    assert hold("x", 15) == [False, False, False, True, False]


def test_inside_region_and_errors(test_box):
    flat = get_shape("flat", "area")
    T = np.stack([make_pose(t=[0, 0, 0.001]), make_pose(t=[0, 0, 1.0])])
    assert Inside("surface", "lowest").holds(test_box, flat, T).tolist() == [True, False]
    with pytest.raises(LabelError, match=r"area 'flat' has no region 'cup'; it has: 'surface'"):
        Inside("cup").holds(test_box, flat, T)
    with pytest.raises(
        LabelError, match="unknown axis direction 'sideways'; valid: 'up', 'down', 'vertical', 'horizontal', 'x'"
    ):
        Axis("sideways", 10)  # type: ignore[arg-type]
    with pytest.raises(LabelError, match="unknown object point 'top'; valid: 'com', 'lowest'"):
        Inside("cup", "top")  # type: ignore[arg-type]


def test_pair_without_rule_prefers_every_pose(test_box):
    flat = get_shape("flat", "area")
    assert rule_for("box", "flat") is None
    assert preferred(test_box, flat, np.stack([np.eye(4)] * 3)).all()


def test_every_rule_refers_to_regions_the_area_has():
    for (o, a), rule in PREFERENCE_RULES.items():
        area = get_shape(a, "area")
        for c in rule.conditions:
            if isinstance(c, Inside):
                assert c.region in area.regions, f"{o}:{a} needs region {c.region!r}"


def test_a_plate_lies_flat_on_a_table_on_either_face():
    # the paper's "flat on a table", as for the disc: face up and face down are both preferred
    plate, flat = get_shape("plate", "object"), get_shape("flat", "area")
    poses = np.stack([make_pose(R) for R in (np.eye(3), rot_x(np.pi), rot_x(np.pi / 2), rot_x(np.deg2rad(10.0)))])
    assert preferred(plate, flat, poses).tolist() == [True, True, False, True]
