import numpy as np
import pytest

from placebot.baselines import CandidateSet, get_baseline
from placebot.baselines.base import BaselineError
from placebot.baselines.flat_upright import FlatUpright
from placebot.baselines.lowest_point import placing_points
from placebot.candidates.orientations import orientation_matrices
from placebot.geometry.transforms import make_pose
from placebot.shapes.registry import get_shape

R = orientation_matrices()


def _cands(obj_name: str, area_name: str, placements: list[tuple[int, list[float]]]) -> CandidateSet:
    obj, area = get_shape(obj_name, "object"), get_shape(area_name, "area")
    poses = np.stack([make_pose(R[o], t) for o, t in placements])
    return CandidateSet(
        poses=poses,
        orientation_index=np.array([o for o, _ in placements]),
        object_points=obj.sample_surface(500, 1),
        area_points=area.sample_surface(4000, 2),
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


def test_lowest_point_ranks_the_lowest_placing_point_first():
    c = _cands("bowl", "flat", [(0, [0, 0, 0.3]), (4, [0, 0, 0.1]), (2, [0, 0, 0.2])])
    s = get_baseline("lowest-point").scores(c, 0)
    z = placing_points(c)[:, 2]
    assert np.argsort(-s).tolist() == np.argsort(z).tolist()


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
