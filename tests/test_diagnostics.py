import numpy as np

from placebot.evaluation.diagnostics import (
    TILTS_DEG,
    orientation_prior,
    orientation_prior_scores,
    preferred_tilt,
    preferred_tilt_oracle_scores,
)


def test_orientation_prior_is_the_mean_valid_fraction_per_orientation_over_tasks():
    # task 1: orientation 0 always valid, 4 never; task 2: orientation 0 valid half the time
    o1, v1 = np.array([0, 0, 4, 4]), np.array([True, True, False, False])
    o2, v2 = np.array([0, 0, 2]), np.array([True, False, True])
    p = orientation_prior([o1, o2], [v1, v2])
    assert p.shape == (18,)
    assert np.isclose(p[0], 0.75) and p[4] == 0.0 and p[2] == 1.0  # orientation 2 only in task 2
    assert orientation_prior_scores([o1, o2], [v1, v2], np.array([4, 0, 2])).tolist() == [0.0, 0.75, 1.0]


def test_preferred_tilt_oracle_moves_the_preferred_tilt_first_and_keeps_its_order():
    train_o = np.array([4, 5, 0, 0])  # 90 degrees valid, upright not
    train_v = np.array([True, True, False, False])
    assert preferred_tilt(train_o, train_v) == 90.0
    test_o = np.array([0, 4, 6, 2])
    s = np.array([5.0, 1.0, 2.0, 4.0])
    order = np.argsort(-preferred_tilt_oracle_scores(s, train_o, train_v, test_o), kind="stable")
    assert order.tolist() == [2, 1, 0, 3]
    assert TILTS_DEG[4] == 90.0 and TILTS_DEG[15] == 135.0
