import numpy as np
import pytest

from placebot.learning.boosted import BoostedHyper, task_weights, train_boosted
from placebot.learning.errors import LearningError


def _interaction_tasks(rng, n=400):
    """Valid when the 'orientation' feature agrees with the 'area' feature: up where the area
    is open, down where it cages, an interaction no single linear score over the two holds."""
    tasks = {}
    for i, caged in enumerate((0.0, 1.0, 0.0, 1.0)):
        X = rng.normal(size=(n, 4))
        X[:, 1] = caged + 0.05 * rng.normal(size=n)
        up = X[:, 0] > 0
        tasks[f"o{i}:a{i}"] = (X, up == (caged < 0.5))
    return tasks


def test_boosted_trees_learn_an_object_area_interaction_that_transfers():
    rng = np.random.default_rng(3)
    tasks = _interaction_tasks(rng)
    m = train_boosted(tasks, BoostedHyper(max_iter=60), seed=0)
    # a new caged area: opening down (feature 0 < 0) must score above opening up
    X = rng.normal(size=(200, 4))
    X[:, 1] = 1.0
    s = m.scores(X)
    assert s[X[:, 0] < -0.3].min() > s[X[:, 0] > 0.3].max()
    # deterministic: the same seed gives the same trees
    assert np.array_equal(train_boosted(tasks, BoostedHyper(max_iter=60), seed=0).scores(X), s)


def test_task_weights_weigh_every_task_alike():
    w = task_weights([np.array([True, False, False, False]), np.array([True, True])], "class")
    assert np.allclose([w[0].sum(), w[1].sum()], [2.0, 2.0])
    assert np.isclose(w[0][0], 3 * w[0][1])  # the one valid placement weighs as much as the three others
    w = task_weights([np.array([True, False, False, False])], "task")
    assert np.allclose(w[0], 0.25)


def test_boosted_errors():
    with pytest.raises(LearningError, match="unknown balance 'none'; valid: 'task', 'class'"):
        BoostedHyper(balance="none")
    with pytest.raises(LearningError, match="BoostedHyper.max_iter must be a positive integer, got 0"):
        BoostedHyper(max_iter=0)
    # a task without a valid placement: every placement scores the same
    assert np.array_equal(
        train_boosted({"a:b": (np.zeros((5, 2)), np.zeros(5, bool))}).scores(np.ones((3, 2))), [-1.0] * 3
    )
    m = train_boosted(_interaction_tasks(np.random.default_rng(0), 50), BoostedHyper(max_iter=5))
    with pytest.raises(LearningError, match=r"features have shape \(3, 2\); this model expects \(n, 4\)"):
        m.scores(np.zeros((3, 2)))
