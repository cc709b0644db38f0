import numpy as np
import pytest

from placebot.evaluation.errors import EvaluationError
from placebot.evaluation.metrics import precision_at, r0, ranking


def test_r0_is_the_rank_of_the_first_valid():
    scores = np.array([0.9, 0.8, 0.7, 0.6, 0.5, 0.4])
    valid = np.array([False, False, True, False, True, False])
    assert r0(scores, valid) == 3
    assert r0(scores[::-1], valid[::-1]) == 3  # the same ranking, stored in another order
    assert r0(-scores, valid) == 2
    assert r0(scores, np.array([True] + [False] * 5)) == 1


def test_pre5_of_two_valid_in_the_top_five():
    scores = np.arange(10, 0, -1).astype(float)
    valid = np.zeros(10, dtype=bool)
    valid[[1, 4, 7]] = True
    assert precision_at(scores, valid, 5) == pytest.approx(0.4)
    assert precision_at(scores, valid, 10) == pytest.approx(0.3)


def test_ties_go_by_candidate_index():
    scores = np.array([1.0, 2.0, 2.0, 2.0, 0.0])
    assert ranking(scores).tolist() == [1, 2, 3, 0, 4]
    valid = np.array([True, False, False, True, False])
    assert r0(scores, valid) == 3  # candidate 3 is the third of the tied top


def test_order_does_not_depend_on_score_scale():
    rng = np.random.default_rng(0)
    s = rng.normal(size=50)
    v = rng.random(50) < 0.2
    assert r0(s, v) == r0(3 * s + 1, v)
    assert precision_at(s, v) == precision_at(3 * s + 1, v)


def test_bad_rankings_are_refused():
    with pytest.raises(EvaluationError, match="no valid placement among the ranked candidates: R0 is undefined"):
        r0(np.ones(3), np.zeros(3, dtype=bool))
    with pytest.raises(EvaluationError, match=r"valid has shape \(2,\); it must match the 3 scores"):
        r0(np.ones(3), np.ones(2, dtype=bool))
    with pytest.raises(EvaluationError, match=r"scores have non-finite values \(NaN or inf\)"):
        r0(np.array([1.0, np.nan]), np.ones(2, dtype=bool))
    with pytest.raises(EvaluationError, match="only 3 candidates; Pre@5 needs at least 5"):
        precision_at(np.ones(3), np.ones(3, dtype=bool))
    with pytest.raises(EvaluationError, match="k must be a positive integer, got 0"):
        precision_at(np.ones(3), np.ones(3, dtype=bool), 0)
