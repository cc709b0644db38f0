import numpy as np
import pytest

from placebot.features import NUM_FEATURES, FeatureConfig, featurize, point_clouds
from placebot.features.errors import FeatureError
from placebot.features.signatures import region_index
from placebot.geometry.transforms import make_pose, rot_x, rot_z
from placebot.shapes.registry import get_shape

CFG = FeatureConfig()


@pytest.fixture(scope="module")
def clouds():
    return {
        (o, a): point_clouds(get_shape(o, "object"), get_shape(a, "area"), CFG, seed=3)
        for o, a in (("mug", "flat"), ("plate", "rack-1"), ("spoon", "pen-holder"))
    }


def poses_over(n, rng, points=None, z0=0.2):
    """Random placements; with ``points``, each object's lowest point 1-50 mm above z = 0."""
    out = []
    for _ in range(n):
        R = rot_z(rng.uniform(0, 2 * np.pi)) @ rot_x(rng.choice([0.0, np.pi / 2, np.pi]))
        z = z0 if points is None else -(points @ R.T)[:, 2].min() + rng.uniform(0.001, 0.05)
        out.append(make_pose(R, [rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), z]))
    return np.stack(out)


def test_shape_and_finite(clouds, rng):
    for (o, a), (op, ap) in clouds.items():
        F = featurize(op, ap, poses_over(40, rng), CFG)
        assert F.shape == (40, NUM_FEATURES) and F.dtype == np.float32
        assert np.all(np.isfinite(F)), (o, a)


def test_raising_over_flat_raises_contact_min_and_max_by_h(clouds, rng):
    op, ap = clouds[("mug", "flat")]
    T = poses_over(20, rng, op)
    h = 0.037
    Tu = T.copy()
    Tu[:, 2, 3] += h
    F, Fu = featurize(op, ap, T, CFG), featurize(op, ap, Tu, CFG)
    assert np.allclose(Fu[:, 0] - F[:, 0], h, atol=1e-6)
    assert np.allclose(Fu[:, 1] - F[:, 1], h, atol=1e-6)
    assert np.allclose(Fu[:, 2], F[:, 2], atol=1e-9)  # the spread does not change


def test_object_counts_sum_to_the_object_points(clouds, rng):
    for op, ap in clouds.values():
        F = featurize(op, ap, poses_over(30, rng), CFG)
        assert np.all(F[:, 24:56].sum(axis=1) == len(op))
        assert np.all(F[:, 24:88] >= 0)


def test_moving_object_and_area_together_changes_nothing(clouds, rng):
    for op, ap in clouds.values():
        T = poses_over(25, rng)
        shift = np.array([0.3125, -0.4375, 0.15625])
        moved = T.copy()
        moved[:, :3, 3] += shift
        F, Fm = featurize(op, ap, T, CFG), featurize(op, ap + shift, moved, CFG)
        assert np.allclose(F, Fm, atol=1e-5)


def test_far_above_everything_the_regions_are_empty(clouds):
    op, ap = clouds[("mug", "flat")]
    F = featurize(op, ap, make_pose(t=[0.0, 0.0, 2.0]), CFG)[0]
    assert np.all(F[3:24] == -1.0)  # no area point in any caging zone
    assert np.all(F[56:88] == 0.0) and np.all(F[88:120] == -1.0)  # nothing within 1.5 rho_max
    assert F[0] == pytest.approx(2.0, abs=0.05)  # still measured down to the table


def test_spoon_in_the_pen_holder_is_caged(clouds):
    op, ap = clouds[("spoon", "pen-holder")]
    # standing in the cup, handle down, centred
    F = featurize(op, ap, make_pose(t=[0.0, 0.0, 0.0055]), CFG)[0]
    # the cup wall surrounds the middle layer on all four sides, close by
    sides_middle = F[12 + 4: 12 + 8]
    assert np.all((sides_middle > 0) & (sides_middle < 0.05))
    assert F[0] == pytest.approx(0.0005, abs=0.003)  # resting on the cup's bottom


def test_region_index_matches_the_angles(rng):
    rel = rng.normal(size=(50000, 3))
    rho, reg = region_index(rel)
    theta = np.arccos(np.clip(rel[:, 2] / rho, -1, 1))
    phi = np.mod(np.arctan2(rel[:, 1], rel[:, 0]), 2 * np.pi)
    ref = np.minimum((theta / (np.pi / 4)).astype(int), 3) * 8 + np.minimum((phi / (np.pi / 4)).astype(int), 7)
    assert np.array_equal(reg, ref)


def test_bad_input(clouds):
    op, ap = clouds[("mug", "flat")]
    with pytest.raises(FeatureError, match="object points has non-finite values"):
        featurize(np.full_like(op, np.nan), ap, np.eye(4), CFG)
    with pytest.raises(FeatureError, match=r"placements must have shape \(N,4,4\) with N >= 1, got \(0, 4, 4\)"):
        featurize(op, ap, np.zeros((0, 4, 4)), CFG)
    with pytest.raises(FeatureError, match="contact_k"):
        FeatureConfig(contact_k=5000)
