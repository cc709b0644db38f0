import numpy as np
import pytest

from placebot.baselines import CandidateSet, get_baseline
from placebot.baselines.base import BaselineError
from placebot.baselines.flat_upright import FlatUpright
from placebot.baselines.lowest_point import placing_points
from placebot.candidates.orientations import orientation_matrices
from placebot.features import FeatureConfig, point_clouds
from placebot.geometry.transforms import make_pose
from placebot.shapes.registry import get_shape

R = orientation_matrices()


def _cands(obj_name: str, area_name: str, placements: list[tuple[int, list[float]]], supported=None) -> CandidateSet:
    obj, area = get_shape(obj_name, "object"), get_shape(area_name, "area")
    poses = np.stack([make_pose(R[o], t) for o, t in placements])
    _, area_points = point_clouds(obj, area, FeatureConfig(), 2)  # the study's density
    return CandidateSet(
        poses=poses,
        orientation_index=np.array([o for o, _ in placements]),
        object_points=obj.sample_surface(500, 1),
        area_points=area_points,
        object_name=obj_name,
        supported=None if supported is None else np.asarray(supported, dtype=bool),
    )


def test_flat_upright_finds_upright_placements_on_a_table():
    top = get_shape("flat", "area").bounds[1][2]
    c = _cands(
        "mug",
        "flat",
        [
            (0, [0.0, 0.0, top + 0.0005]),
            (1, [0.05, 0.05, top + 0.0005]),
            (2, [0.0, 0.0, top + 0.11]),
            (0, [0.0, 0.0, top + 0.2]),
        ],
    )
    on = FlatUpright().on_flat(c)
    assert on.tolist() == [True, True, False, False]  # upside down, and floating 20 cm up, are not
    s = get_baseline("flat-upright").scores(c, 7)
    assert set(np.argsort(-s)[:2]) == {0, 1}


def test_flat_upright_is_random_where_there_is_no_flat_surface():
    lo, hi = get_shape("stemware-holder", "area").bounds
    mid = (lo + hi) / 2
    c = _cands("martini", "stemware-holder", [(0, [mid[0], mid[1], hi[2] + 0.001 * k]) for k in range(6)])
    assert not FlatUpright().on_flat(c).any()
    b = get_baseline("flat-upright")
    assert np.array_equal(b.scores(c, 3), b.scores(c, 3))
    assert not np.array_equal(np.argsort(b.scores(c, 3)), np.argsort(b.scores(c, 4)))


def test_flat_upright_lays_long_thin_objects_down_on_a_table():
    top = get_shape("flat", "area").bounds[1][2]
    spoon = get_shape("spoon", "object")
    lying = float(-(spoon.surface.vertices @ R[4].T)[:, 2].min())  # the spoon's lowest point, lying
    c = _cands("spoon", "flat", [(0, [0.0, 0.0, top + 0.0005]), (4, [0.0, 0.0, top + lying + 0.0005])])
    # its pre-defined upright pose is lying on its back (orientation 4-11), not standing on end (0)
    assert FlatUpright().on_flat(c).tolist() == [False, True]


def test_flat_upright_finds_no_flat_surface_in_a_rack():
    area = get_shape("rack-1", "area")
    _, pts = point_clouds(get_shape("bowl", "object"), area, FeatureConfig(), 2)
    assert not FlatUpright().area_is_flat(pts)
    assert FlatUpright().area_is_flat(
        point_clouds(get_shape("bowl", "object"), get_shape("flat", "area"), FeatureConfig(), 2)[1]
    )


def test_lowest_point_ranks_the_lowest_placing_point_first():
    c = _cands("bowl", "flat", [(0, [0, 0, 0.3]), (4, [0, 0, 0.1]), (2, [0, 0, 0.2])])
    s = get_baseline("lowest-point").scores(c, 0)
    z = placing_points(c)[:, 2]
    assert np.argsort(-s).tolist() == np.argsort(z).tolist()


def test_lowest_point_ranks_unsupported_candidates_last():
    # the lowest one floats (lowering found nothing below it): it goes after the supported ones
    c = _cands("bowl", "flat", [(0, [0, 0, 0.3]), (4, [0, 0, 0.1]), (2, [0, 0, 0.2])], supported=[True, False, True])
    s = get_baseline("lowest-point").scores(c, 0)
    assert np.argsort(-s, kind="stable").tolist() == [2, 0, 1]


def test_chance_is_seeded():
    c = _cands("bowl", "flat", [(0, [0, 0, 0.1 * k]) for k in range(8)])
    ch = get_baseline("chance")
    assert np.array_equal(ch.scores(c, 1), ch.scores(c, 1))
    assert not np.array_equal(ch.scores(c, 1), ch.scores(c, 2))


def test_unknown_baseline_and_bad_candidates():
    with pytest.raises(
        BaselineError, match="unknown baseline 'tallest'; valid: 'chance', 'flat-upright', 'lowest-point'"
    ):
        get_baseline("tallest")
    with pytest.raises(BaselineError, match=r"orientation_index must have shape \(2,\), got \(3,\)"):
        CandidateSet(
            poses=np.stack([np.eye(4)] * 2),
            orientation_index=np.zeros(3, int),
            object_points=np.zeros((3, 3)),
            area_points=np.zeros((3, 3)),
        )
    with pytest.raises(BaselineError, match=r"supported must have shape \(2,\), got \(1,\)"):
        CandidateSet(
            poses=np.stack([np.eye(4)] * 2),
            orientation_index=np.zeros(2, int),
            object_points=np.zeros((3, 3)),
            area_points=np.zeros((3, 3)),
            supported=np.ones(1, bool),
        )
