import dataclasses
import json

import numpy as np
import pytest

from placebot.cli.main import main
from placebot.learning.errors import LearningError
from placebot.learning.model import load_model, vote
from placebot.learning.train import train_model


def synthetic_tasks(rng, r=3, n=60, p=8):
    shared = rng.normal(size=p)
    tasks = {}
    for i in range(r):
        w = shared + 0.5 * rng.normal(size=p)
        X = rng.normal(size=(n, p)) * (1 + i)
        tasks[f"obj{i}:area{i}"] = (X, X @ w + 0.3 * rng.normal(size=n) > 0.5)
    return tasks


@pytest.mark.parametrize("method", ["joint", "independent", "shared"])
def test_train_save_load_score(tmp_path, method):
    tasks = synthetic_tasks(np.random.default_rng(7))
    m = train_model(tasks, method, feature_version=1, data_digest="abc")
    assert m.solver["status"] == "solved" and m.solver["relative_gap"] <= 1e-5
    path = m.save(tmp_path / "m.npz")
    back = load_model(path, feature_version=1)
    X, y = tasks["obj1:area1"]
    assert np.array_equal(back.scores(X, "obj1:area1"), m.scores(X, "obj1:area1"))
    # a seen task ranks one of its positives first
    assert y[np.argmax(m.scores(X, "obj1:area1"))]
    if method != "joint":
        per_task = np.stack([m.scores(X, t) for t in m.tasks], axis=1)
        z = (per_task - per_task.mean(axis=0)) / per_task.std(axis=0)
        assert m.voting == "standardised" and back.voting == "standardised"
        assert np.allclose(m.scores(X, "new:pair"), z.mean(axis=1))  # voting on one scale
        raw = dataclasses.replace(m, voting="raw")
        assert np.allclose(raw.scores(X, "new:pair"), per_task.mean(axis=1))  # the paper's raw mean
    if method == "shared":
        assert np.allclose(back.S + back.B, back.W)
    assert back.hyper == m.hyper and back.data_digest == "abc"


def test_vote_puts_every_model_on_one_scale():
    # model 0's margins are 100 times model 1's: a raw mean follows model 0, the standardised
    # vote weighs both alike
    S = np.array([[100.0, -1.0], [0.0, 1.0], [-100.0, 0.0]])
    assert np.argmax(vote(S, "raw")) == 0
    z = vote(S, "standardised")
    assert np.allclose(z, ((S - S.mean(0)) / S.std(0)).mean(axis=1))
    assert np.allclose(vote(np.ones((3, 2)), "standardised"), 0.0)  # constant scores add nothing
    with pytest.raises(LearningError, match="unknown voting 'median'; valid: 'standardised', 'raw'"):
        vote(S, "median")


def test_load_errors(tmp_path):
    with pytest.raises(LearningError, match=r"model file '.*nope.npz' does not exist"):
        load_model(tmp_path / "nope.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"hello")
    with pytest.raises(
        LearningError, match=r"is not a placebot model file \(expected an .npz written by 'placebot train'\)"
    ):
        load_model(junk)
    other = tmp_path / "other.npz"
    np.savez(other, meta_json=np.array(json.dumps({"magic": "something-else"})))
    with pytest.raises(LearningError, match="is not a placebot model file"):
        load_model(other)
    m = train_model(synthetic_tasks(np.random.default_rng(1)), "independent", feature_version=1, data_digest="x")
    p = m.save(tmp_path / "m.npz")
    with pytest.raises(LearningError, match="was trained on feature version 1; these features are version 2"):
        load_model(p, feature_version=2)
    with pytest.raises(LearningError, match="unknown method 'deep'; valid: 'joint', 'independent', 'shared'"):
        train_model({"a:b": (np.ones((3, 2)), np.array([True, False, True]))}, "deep", 1, "x")


def test_train_command_on_a_built_dataset(tmp_path, capsys):
    from placebot.candidates.config import CandidateConfig
    from placebot.dataset.build import build_dataset
    from placebot.dataset.label import LabelSettings
    from placebot.dataset.pairs import Pair

    pair = Pair("plate", "flat")
    build_dataset(
        tmp_path,
        [pair],
        ["train", "test"],
        workers=1,
        settings=LabelSettings(candidates=CandidateConfig(num_locations=12)),
        show_progress=False,
    )
    out = tmp_path / "model.npz"
    assert (
        main(
            [
                "train",
                "--data",
                str(tmp_path),
                "--method",
                "independent",
                "--train-pairs",
                "plate:flat",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert "independent model on 1 tasks" in capsys.readouterr().out
    from placebot.features import FEATURE_VERSION

    model = load_model(out, FEATURE_VERSION)
    with np.load(tmp_path / "plate__flat__test.npz") as z:
        scores = model.scores(z["features"], "plate:flat")
        assert z["valid"][np.argmax(scores)]  # a valid placement first, on the unseen test split
    assert (
        main(["train", "--data", str(tmp_path), "--method", "shared", "--train-pairs", "mug:flat", "--out", str(out)])
        == 2
    )
    assert "no pair file" in capsys.readouterr().err
