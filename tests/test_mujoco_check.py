import json

import numpy as np

from placebot.candidates.config import CandidateConfig
from placebot.dataset.build import build_dataset
from placebot.dataset.crosscheck import crosscheck, sample_indices
from placebot.dataset.label import LabelSettings
from placebot.dataset.pairs import Pair
from placebot.geometry.transforms import make_pose, rot_y
from placebot.physics.mujoco_check import simulate_placements_mujoco
from placebot.physics.stability import simulate_placements
from placebot.shapes.registry import get_shape


def test_mujoco_agrees_on_clear_cases(test_box):
    flat = get_shape("flat", "area")
    v = test_box.parts[0].vertices

    def on(R):
        return make_pose(R, [0.0, 0.0, -(v @ R.T)[:, 2].min() + 0.0005])

    poses = np.stack([on(np.eye(3)), on(rot_y(np.pi / 2)), on(rot_y(np.pi / 4)), on(rot_y(0.45))])
    mj = simulate_placements_mujoco(test_box, flat, poses)
    pb = simulate_placements(test_box, flat, poses)
    assert mj.stable.tolist() == pb.stable.tolist() == [True, True, False, False]
    assert mj.translation_m[0] < 0.002


def test_sample_is_balanced_and_seeded():
    stable = np.array([True] * 5 + [False] * 30)
    idx = sample_indices(stable, 10, np.random.default_rng(0))
    assert stable[idx].sum() == 5 and (~stable[idx]).sum() == 10
    assert np.array_equal(idx, sample_indices(stable, 10, np.random.default_rng(0)))


def test_crosscheck_writes_a_report(tmp_path):
    small = LabelSettings(candidates=CandidateConfig(num_locations=3))
    build_dataset(tmp_path, [Pair("plate", "flat")], ["train"], seed=0, workers=1, settings=small, show_progress=False)
    r = crosscheck(tmp_path, [Pair("plate", "flat")], ["train"], per_class=3, show_progress=False)
    assert r["checked"] == 6 and 0 <= r["agree"] <= 6
    saved = json.loads((tmp_path / "crosscheck.json").read_text())
    assert saved["pairs"][0]["pair"] == "plate:flat"
    assert "| plate:flat | train | 6 |" in (tmp_path / "crosscheck.md").read_text()
    assert 0 <= r["valid_agree"] <= 6
