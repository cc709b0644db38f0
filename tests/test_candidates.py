import numpy as np
import pytest

from placebot.candidates.config import CandidateConfig
from placebot.candidates.errors import CandidateError
from placebot.candidates.generate import generate_candidates, placing_region
from placebot.candidates.orientations import NUM_ORIENTATIONS, ORIENTATION_SPECS, orientation_matrices
from placebot.physics.world import PhysicsWorld
from placebot.shapes.registry import get_shape


@pytest.fixture(scope="module")
def flat():
    return get_shape("flat", "area")


def test_eighteen_distinct_rotations():
    Rs = orientation_matrices()
    assert NUM_ORIENTATIONS == 18 == len(ORIENTATION_SPECS) == len(Rs)
    for R in Rs:
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-12) and np.isclose(np.linalg.det(R), 1.0)
    flat_R = Rs.reshape(18, 9)
    d = np.linalg.norm(flat_R[:, None] - flat_R[None], axis=2)
    assert (d + np.eye(18) * 10).min() > 0.1
    # upright, upside down and lying are all there
    z = Rs[:, :, 2]
    assert np.isclose(z[0, 2], 1.0) and np.isclose(z[2, 2], -1.0)
    assert np.allclose(z[4:12, 2], 0.0, atol=1e-12)


def test_candidates_collision_free_and_lowered(test_box, flat):
    cfg = CandidateConfig(num_locations=12)
    c = generate_candidates(test_box, flat, seed=3, config=cfg)
    assert c.num_drawn == 12 * 18 and len(c.poses) == c.collision_free.sum() > 0
    lo, hi = placing_region(test_box, flat, cfg)
    assert np.all((c.locations >= lo) & (c.locations <= hi))
    with PhysicsWorld() as w:
        a = w.add_static(flat)
        b = w.add_dynamic(test_box)
        for T, ok in zip(c.poses, c.supported):
            w.set_pose(b, T)
            d = w.min_distance(b, a, 1.0)
            assert ok
            # resting contact_gap_m above the table top, never inside it
            assert 0.0 <= d <= cfg.contact_gap_m + 1e-4
        for T, free in zip(c.start_poses, c.collision_free):
            w.set_pose(b, T)
            assert (w.min_distance(b, a, 1.0) >= 0.0) == free
    # lowered straight down: x, y and rotation are those drawn
    kept = c.start_poses[c.collision_free]
    assert np.allclose(kept[:, :2, 3], c.poses[:, :2, 3]) and np.allclose(kept[:, :3, :3], c.poses[:, :3, :3])


def test_same_seed_same_candidates(test_box, flat):
    cfg = CandidateConfig(num_locations=5)
    a = generate_candidates(test_box, flat, seed=7, config=cfg)
    b = generate_candidates(test_box, flat, seed=7, config=cfg)
    c = generate_candidates(test_box, flat, seed=8, config=cfg)
    assert np.array_equal(a.poses, b.poses) and np.array_equal(a.collision_free, b.collision_free)
    assert not np.array_equal(a.locations, c.locations)


def test_nothing_below_keeps_the_drawn_pose(test_box):
    # two thin posts 40 cm apart: most locations have nothing under them
    from placebot.geometry.primitives import box_between
    from placebot.shapes.base import Shape

    posts = Shape(
        name="posts",
        kind="area",
        frame="test",
        parts=(
            box_between((-0.21, -0.01, 0.0), (-0.19, 0.01, 0.05)),
            box_between((0.19, -0.01, 0.0), (0.21, 0.01, 0.05)),
        ),
        params={},
    )
    c = generate_candidates(test_box, posts, seed=1, config=CandidateConfig(num_locations=20))
    assert (~c.supported).sum() > 0 and c.supported.sum() > 0
    kept = c.start_poses[c.collision_free]
    assert np.array_equal(c.poses[~c.supported], kept[~c.supported])
    assert np.all(c.poses[c.supported][:, 2, 3] <= kept[c.supported][:, 2, 3])


def test_config_errors():
    with pytest.raises(CandidateError, match="num_locations must be an integer >= 1, got 0"):
        CandidateConfig(num_locations=0)
    with pytest.raises(
        CandidateError, match=r"CandidateConfig.contact_gap_m must be a finite number > 0 \[m\], got -1.0"
    ):
        CandidateConfig(contact_gap_m=-1.0)


def test_object_below_the_area_bottom_is_still_lowered_onto_it():
    # a hook-like area: a rod at z = 0.1 over nothing; the object starts with its bottom below
    # the area's bottom but its top above the rod: it must land on the rod, not be dropped
    from placebot.geometry.primitives import box_between, rod
    from placebot.geometry.transforms import make_pose
    from placebot.shapes.base import Shape

    area = Shape(
        name="bar",
        kind="area",
        frame="test",
        params={},
        parts=(box_between((-0.01, -0.05, 0.05), (0.0, 0.05, 0.12)), rod([0.0, 0.0, 0.1], [0.1, 0.0, 0.1], 0.004)),
    )
    # a U hanging from the bar: two posts joined at the top
    u = Shape(
        name="u",
        kind="object",
        frame="test",
        params={},
        density_kg_m3=1000.0,
        parts=(
            box_between((-0.005, -0.03, 0.0), (0.005, -0.02, 0.1)),
            box_between((-0.005, 0.02, 0.0), (0.005, 0.03, 0.1)),
            box_between((-0.005, -0.03, 0.1), (0.005, 0.03, 0.11)),
        ),
    )
    from placebot.candidates.generate import lower_onto

    with PhysicsWorld() as w:
        a, b = w.add_static(area), w.add_dynamic(u)
        T0 = make_pose(
            t=[0.05, 0.0, 0.01]
        )  # the U bottom (0.01) below the area bottom (0.05), its top bar above the rod
        T, ok = lower_onto(w, b, a, u, area, T0, CandidateConfig())
        # its top bar (z 0.10-0.11 in its frame) comes to rest 0.5 mm above the rod's top (0.104)
        assert ok and np.isclose(T[2, 3] + 0.1, 0.104 + 0.0005, atol=2e-4)
