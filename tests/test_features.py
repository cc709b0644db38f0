import itertools

import numpy as np
import pytest
from features_reference import featurize_reference, region_index_reference
from scipy.spatial.transform import Rotation

from placebot.candidates.generate import generate_candidates
from placebot.features import (
    NUM_FEATURES,
    AreaIndex,
    FeatureConfig,
    featurize,
    point_clouds,
    range_max,
)
from placebot.features.below import BelowIndex
from placebot.features.below_table import BelowTable
from placebot.features.environment_signature import (
    _by_einsum,
    _point_region,
    environment_signatures,
)
from placebot.features.errors import FeatureError
from placebot.features.range_max import RangeMax2D
from placebot.features.regions import region_index, squared_norm
from placebot.features.tree import PointTree, rank
from placebot.geometry.transforms import make_pose, rot_x, rot_z
from placebot.shapes.registry import get_shape

CFG = FeatureConfig()
COUNTS = np.r_[24:88]  # the integer features: object and environment counts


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


def assert_same_features(F, R):
    """The fast path's promise: the same counts and empty regions, the rest within float32
    rounding."""
    assert F.shape == R.shape and F.dtype == np.float32
    np.testing.assert_array_equal(F[:, COUNTS], R[:, COUNTS])
    np.testing.assert_array_equal(F == -1.0, R == -1.0)
    np.testing.assert_allclose(F, R, rtol=1e-6, atol=1e-5)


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
    sides_middle = F[12 + 4 : 12 + 8]
    assert np.all((sides_middle > 0) & (sides_middle < 0.05))
    assert F[0] == pytest.approx(0.0005, abs=0.003)  # resting on the cup's bottom


def test_region_index_matches_the_angles(rng):
    rel = rng.normal(size=(50000, 3))
    rho, reg = region_index(rel)
    theta = np.arccos(np.clip(rel[:, 2] / rho, -1, 1))
    phi = np.mod(np.arctan2(rel[:, 1], rel[:, 0]), 2 * np.pi)
    ref = np.minimum((theta / (np.pi / 4)).astype(int), 3) * 8 + np.minimum((phi / (np.pi / 4)).astype(int), 7)
    assert np.array_equal(reg, ref)


def test_region_index_bins_boundaries_as_the_reference(rng):
    rel = rng.normal(size=(80000, 3))
    k = 10000
    rel[:k, 1] = rel[:k, 0]  # dy = dx
    rel[k : 2 * k, 1] = -rel[k : 2 * k, 0]  # dy = -dx
    rel[2 * k : 3 * k, 0] = 0.0
    rel[3 * k : 4 * k, 1] = 0.0
    rel[4 * k : 5 * k, 2] = 0.0
    rel[5 * k : 6 * k] = 0.0  # the placing point itself
    rel[6 * k : 7 * k] = rng.integers(-2, 3, size=(k, 3))  # every kind of tie at once
    rel[7 * k : 8 * k, 2] = np.hypot(rel[7 * k : 8 * k, 0], rel[7 * k : 8 * k, 1])  # on the cone, up to rounding
    rho, reg = region_index(rel)
    rho_ref, reg_ref = region_index_reference(rel)
    assert np.array_equal(reg, reg_ref) and np.array_equal(rho, rho_ref)


def test_compiled_region_bins_boundaries_as_the_reference(rng):
    rel = rng.normal(size=(8000, 3))
    k = 1000
    rel[:k, 1] = rel[:k, 0]  # dy = dx
    rel[k : 2 * k, 1] = -rel[k : 2 * k, 0]  # dy = -dx
    rel[2 * k : 3 * k, 0] = 0.0
    rel[3 * k : 4 * k, 1] = 0.0
    rel[4 * k : 5 * k, 2] = 0.0
    rel[5 * k : 6 * k] = 0.0  # the placing point itself
    rel[6 * k : 7 * k] = rng.integers(-2, 3, size=(k, 3))  # every kind of tie at once
    rel[7 * k : 8 * k, 2] = np.hypot(rel[7 * k : 8 * k, 0], rel[7 * k : 8 * k, 1])  # on the cone, up to rounding
    got = [_point_region(*r) for r in rel]
    rho_ref, reg_ref = region_index_reference(rel)
    assert np.array_equal([g[1] for g in got], reg_ref) and np.array_equal([g[0] for g in got], rho_ref)


def test_environment_walk_counts_as_every_point_against_every_candidate(clouds, rng):
    _, ap = clouds[("plate", "rack-1")]
    index = AreaIndex.build(ap, CFG.contact_cell_m)
    p = ap.min(axis=0) + rng.random((200, 3)) * (ap.max(axis=0) - ap.min(axis=0))
    r2 = rng.uniform(0.0001, 0.05, 200)
    # exact ties: the radius of candidate i through area point i (squared as einsum sums it)
    p[:50] = np.round(p[:50] * 64.0) / 64.0
    rel = ap[:50] - p[:50]
    r2[:50] = np.einsum("ik,ik->i", rel, rel)
    counts, nearest = environment_signatures(index.signature_tree, p, r2)
    expected = _by_einsum(ap, p, r2)
    assert np.array_equal(counts, expected[0]) and np.array_equal(nearest, expected[1])
    assert counts[:50].sum() > 0 and np.all(counts.sum(axis=1) < len(ap))


def test_squared_norm_sums_as_the_reference_einsum(rng):
    rel = rng.normal(size=(20, 1000, 3)) * rng.uniform(0.01, 10.0)
    assert np.array_equal(squared_norm(rel[..., 0], rel[..., 1], rel[..., 2]), np.einsum("cpk,cpk->cp", rel, rel))


@pytest.mark.slow
def test_fast_path_matches_the_reference_on_generated_candidates():
    for o, a in (("plate", "rack-1"), ("spoon", "pen-holder")):
        obj, area = get_shape(o, "object"), get_shape(a, "area")
        T = generate_candidates(obj, area, seed=0).poses  # a few hundred, 18 orientations
        op, ap = point_clouds(obj, area, CFG, seed=0)
        assert len(T) > 300
        assert_same_features(featurize(op, ap, T, CFG), featurize_reference(op, ap, T, CFG))


def test_fast_path_is_bit_for_bit_the_reference_on_resting_placements(clouds):
    rng = np.random.default_rng(4)
    for key in (("spoon", "pen-holder"), ("mug", "flat")):
        op, ap = clouds[key]
        T = poses_over(150, rng, op)
        np.testing.assert_array_equal(featurize(op, ap, T, CFG), featurize_reference(op, ap, T, CFG))


def test_fast_path_matches_the_reference_when_every_rotation_differs(clouds):
    for key, seed in ((("mug", "flat"), 1), (("plate", "rack-1"), 2)):
        op, ap = clouds[key]
        rng = np.random.default_rng(seed)
        T = np.repeat(np.eye(4)[None], 250, axis=0)
        T[:, :3, :3] = Rotation.random(250, random_state=seed).as_matrix()
        lo, hi = ap.min(axis=0), ap.max(axis=0)
        T[:, :3, 3] = lo + rng.random((250, 3)) * (hi - lo + [0.0, 0.0, 0.1])
        T[:10, 2, 3] += 3.0  # far above: every region empty
        assert_same_features(featurize(op, ap, T, CFG), featurize_reference(op, ap, T, CFG))


def test_fast_path_matches_the_reference_on_boundaries_and_ties(rng):
    # points and placements on a lattice of 1/8: offsets exactly on the region boundaries
    # (dx = 0, dy = +-dx, dz = 0), caging zone edges and grid cell edges, and duplicates
    g = np.arange(-4, 5) / 8.0
    op = np.array(list(itertools.product(g[2:7], g[2:7], g[:5]))) * 0.25
    ap = np.array(list(itertools.product(g, g, g))) * 0.5
    ap = np.concatenate([ap, ap[:100]])[rng.permutation(len(ap) + 100)]
    T = np.repeat(np.eye(4)[None], 240, axis=0)
    T[:, :3, 3] = rng.integers(-4, 5, size=(240, 3)) / 16.0
    turns = [np.eye(3), np.round(rot_z(np.pi / 2)), np.round(rot_x(np.pi))]
    for i in range(len(T)):
        T[i, :3, :3] = turns[i % 3]
    cfg = FeatureConfig(object_points=125, area_points=829, contact_k=5)
    assert_same_features(featurize(op, ap, T, cfg), featurize_reference(op, ap, T, cfg))


def test_fast_path_matches_the_reference_with_other_settings(clouds, rng):
    op, ap = clouds[("spoon", "pen-holder")]
    cfg = FeatureConfig(
        contact_k=7,
        contact_cell_m=0.004,
        cage_scale=2.0,
        cage_centre_scale=1.3,
        signature_radius_factor=0.8,
        empty=-1.0,
    )
    T = poses_over(120, rng, op)
    assert_same_features(featurize(op, ap, T, cfg), featurize_reference(op, ap, T, cfg))


def test_below_table_answers_as_the_below_index(clouds, rng):
    for _op, ap in clouds.values():
        below = BelowIndex.build(ap, CFG.contact_cell_m)
        table = BelowTable.build(below)
        lo, hi = ap.min(axis=0) - 0.05, ap.max(axis=0) + 0.05
        q = lo + rng.random((20000, 3)) * (hi - lo)
        q[:5000, 2] = ap[rng.integers(0, len(ap), 5000), 2]  # exactly at area heights
        q[5000:6000, 2] = below.z_min - 0.01  # below the area
        h = below.height_below(q)
        expected = q[:, 2] - np.where(np.isnan(h), below.z_min, h)
        assert np.array_equal(table.drop(q[:, 0], q[:, 1], q[:, 2]), expected)


def test_range_max_is_exact_on_small_grids_and_a_bound_on_large(rng, monkeypatch):
    grid = rng.normal(size=(13, 7))
    i0, j0 = rng.integers(-3, 15, 3000), rng.integers(-3, 9, 3000)
    i1, j1 = i0 + rng.integers(0, 6, 3000), j0 + rng.integers(0, 9, 3000)
    truth = []
    for a, b, c, d in zip(np.maximum(i0, 0), np.minimum(i1, 12), np.maximum(j0, 0), np.minimum(j1, 6)):
        truth.append(max(-5.0, grid[a : b + 1, c : d + 1].max()) if a <= b and c <= d else -5.0)
    truth = np.array(truth)
    assert np.array_equal(RangeMax2D.build(grid, -5.0).query(i0, i1, j0, j1), truth)
    monkeypatch.setattr(range_max, "MAX_CELLS", 20)
    coarse = RangeMax2D.build(grid, -5.0)
    assert coarse.block == 4 and np.all(coarse.query(i0, i1, j0, j1) >= truth)


def test_tree_nodes_partition_the_points_with_tight_boxes(rng):
    pts = rng.normal(size=(1000, 3))
    tree = PointTree.build(pts, 4)
    assert tree.depth == 8 and np.array_equal(np.sort(tree.order), np.arange(1000))
    assert np.array_equal(tree.xyz.T, pts[tree.order])
    for level in range(tree.depth + 1):
        b = tree.starts[level]
        assert len(b) == 2**level + 1 and np.all(np.diff(b) >= 1) and np.diff(b).max() - np.diff(b).min() <= 1
        for node in (0, len(b) - 2):
            part = tree.xyz[:, b[node] : b[node + 1]]
            assert np.array_equal(tree.lo[level][:, node], part.min(axis=1))
            assert np.array_equal(tree.hi[level][:, node], part.max(axis=1))
        if level < tree.depth:
            assert np.array_equal(tree.starts[level + 1][0::2], b)  # children split their parent


def test_rank_counts_below_and_at(rng):
    values = np.sort(rng.integers(0, 20, size=(50, 9)).astype(float), axis=1)
    values[:, 7:] = np.inf  # padding past a node's end
    rows, x = rng.integers(0, 50, 2000), rng.integers(-1, 22, 2000).astype(float)
    for right in (False, True):
        expected = [(values[r] <= v).sum() if right else (values[r] < v).sum() for r, v in zip(rows, x)]
        assert np.array_equal(rank(values, rows, x, right), expected)
    off = rng.normal(size=2000)
    expected = [(values[r] - o <= v).sum() for r, v, o in zip(rows, x, off)]
    assert np.array_equal(rank(values, rows, x, True, offset=off), expected)


def test_a_reused_area_index_gives_the_same_features(clouds, rng):
    op, ap = clouds[("plate", "rack-1")]
    T = poses_over(30, rng, op)
    index = AreaIndex.build(ap, CFG.contact_cell_m)
    assert np.array_equal(featurize(op, ap, T, CFG, index), featurize(op, ap, T, CFG))


def test_bad_input(clouds):
    op, ap = clouds[("mug", "flat")]
    with pytest.raises(FeatureError, match="object points has non-finite values"):
        featurize(np.full_like(op, np.nan), ap, np.eye(4), CFG)
    with pytest.raises(FeatureError, match=r"placements must have shape \(N,4,4\) with N >= 1, got \(0, 4, 4\)"):
        featurize(op, ap, np.zeros((0, 4, 4)), CFG)
    with pytest.raises(FeatureError, match="contact_k"):
        FeatureConfig(contact_k=5000)
    sheared = np.stack([np.eye(4), make_pose(np.diag([1.0, 1.0, 1.2]))])
    with pytest.raises(
        FeatureError, match=r"placement 1 \(of 2\) is not a rigid transform .*expected an orthonormal rotation"
    ):
        featurize(op, ap, sheared, CFG)
    with pytest.raises(FeatureError, match="placement 0 .* last row"):
        featurize(op, ap, np.diag([1.0, 1.0, 1.0, 2.0]), CFG)


def test_a_wrong_area_index_is_refused(clouds):
    op, ap = clouds[("mug", "flat")]
    with pytest.raises(FeatureError, match="index must be an AreaIndex .*, got BelowIndex"):
        featurize(op, ap, np.eye(4), CFG, BelowIndex.build(ap, CFG.contact_cell_m))
    with pytest.raises(FeatureError, match="index was built for other area points"):
        featurize(op, ap, np.eye(4), CFG, AreaIndex.build(ap[:-1], CFG.contact_cell_m))
    with pytest.raises(
        FeatureError, match=r"index was built with cells of 0.02 m, the config's contact_cell_m is 0.01 m"
    ):
        featurize(op, ap, np.eye(4), CFG, AreaIndex.build(ap, 0.02))
