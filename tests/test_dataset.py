import json
from pathlib import Path

import numpy as np
import pytest

from placebot.candidates.config import CandidateConfig
from placebot.dataset.build import build_dataset
from placebot.dataset.digest import content_digest, surface_digest
from placebot.dataset.errors import UnknownPairError, UnknownSplitError
from placebot.dataset.label import LabelSettings, split_seed
from placebot.dataset.pairs import STUDY_PAIRS, Pair, parse_pairs, parse_splits
from placebot.shapes.registry import get_shape

SMALL = LabelSettings(candidates=CandidateConfig(num_locations=4))
PAIR = Pair("plate", "flat")


def test_the_27_study_pairs():
    assert len(STUDY_PAIRS) == 27
    assert len(set(STUDY_PAIRS)) == 27
    areas = {p.area for p in STUDY_PAIRS}
    assert areas == {"rack-1", "rack-2", "rack-3", "flat", "pen-holder", "hook", "stemware-holder"}
    assert sum(p.area == "flat" for p in STUDY_PAIRS) == 8


def test_parse_pairs_and_splits():
    assert parse_pairs("mug:flat,plate:rack-1") == (Pair("plate", "rack-1"), Pair("mug", "flat"))
    assert parse_pairs(None) == STUDY_PAIRS
    with pytest.raises(
        UnknownPairError, match=r"unknown pair 'plate:hook'; a pair is OBJECT:AREA, one of: plate:rack-1, mug:rack-1"
    ):
        parse_pairs("plate:hook")
    assert parse_splits("both") == ("train", "test")
    with pytest.raises(UnknownSplitError, match="unknown split 'dev'; valid: 'train', 'test', 'both'"):
        parse_splits("dev")


def test_split_seeds_differ_and_are_stable():
    assert split_seed(0, PAIR, "train") != split_seed(0, PAIR, "test")
    assert split_seed(0, PAIR, "train") == split_seed(0, PAIR, "train")
    assert split_seed(1, PAIR, "train") != split_seed(0, PAIR, "train")


def _files(d: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.name != "build_log.json"}


def test_build_writes_labels_skips_and_is_deterministic(tmp_path):
    out = tmp_path / "ds"
    s = build_dataset(out, [PAIR], ["train", "test"], seed=5, workers=1, settings=SMALL, show_progress=False)
    assert s["run"]["built"] == 2
    names = sorted(p.name for p in out.iterdir())
    assert names == ["build_log.json", "plate__flat__test.npz", "plate__flat__train.npz", "summary.json", "summary.md"]
    with np.load(out / "plate__flat__train.npz") as z:
        n = len(z["poses"])
        assert z["poses"].shape == (n, 4, 4) and z["rest_poses"].shape == (n, 4, 4)
        for k in ("stable", "preferred", "valid"):
            assert z[k].dtype == bool and z[k].shape == (n,)
        assert np.array_equal(z["valid"], z["stable"] & z["preferred"])
        assert z["valid"].any()
        assert z["features"].shape == (n, 120) and z["features"].dtype == np.float32
        assert np.all(np.isfinite(z["features"]))
        # 3 points per cm^2 on the plate's 1019.6 cm^2 and the table's 7920 cm^2
        assert z["object_points"].shape == (3059, 3) and z["area_points"].shape == (23760, 3)
    summary = json.loads((out / "summary.json").read_text())
    row = summary["pairs"][0]
    assert row["candidates"] == 4 * 18 and row["collision_free"] == n
    assert "| plate:flat | train | 72 |" in (out / "summary.md").read_text()
    first = _files(out)
    digest, files = content_digest(out, [PAIR])
    assert sorted(files) == ["plate__flat__test.npz", "plate__flat__train.npz"] and len(digest) == 32
    # the same inputs again: nothing rebuilt, nothing changed
    s2 = build_dataset(out, [PAIR], ["train", "test"], seed=5, workers=1, settings=SMALL, show_progress=False)
    assert s2["run"]["built"] == 0 and s2["run"]["skipped"] == 2
    assert _files(out) == first
    # a fresh build with two worker processes gives the same bytes
    out2 = tmp_path / "ds2"
    build_dataset(out2, [PAIR], ["train", "test"], seed=5, workers=2, settings=SMALL, show_progress=False)
    assert _files(out2) == first
    assert content_digest(out2, [PAIR]) == (digest, files)
    # another seed rebuilds
    s3 = build_dataset(out, [PAIR], ["train"], seed=6, workers=1, settings=SMALL, show_progress=False)
    assert s3["run"]["built"] == 1
    assert not list(out.glob("*.tmp")) and not list(out.glob(".*"))


SURFACES = {
    "bowl": "bdc5d997b751ca34",
    "candy-cane": "cfbea7729d82e923",
    "disc": "e9787d2e2e35c832",
    "martini": "398554b53672392d",
    "mug": "1a284cdd2e728575",
    "plate": "6e7668b6b48581ee",
    "spoon": "cb7e0e9d4150a263",
    "tuning-fork": "51146593519f11a6",
    "flat": "5f546820257c6eb9",
    "hook": "bb4c3460d339febf",
    "pen-holder": "d6953c38b616c107",
    "rack-1": "23ae482d089d9dbf",
    "rack-2": "7fa0ac292bf1a268",
    "rack-3": "003d6a2e7668ac74",
    "stemware-holder": "f29c1cc5552e8e90",
}
"""The surfaces (triangles and vertices) the recorded dataset was built from (docs/dataset.md)."""


def test_shape_surfaces_are_the_ones_the_dataset_was_built_from():
    # another manifold3d triangulates the same unions differently, and seeded samples follow the
    # triangles: a build would then differ from the recorded one (docs/dataset.md)
    got = {
        n: surface_digest(get_shape(n, "object" if n in {p.object for p in STUDY_PAIRS} else "area")) for n in SURFACES
    }
    assert got == SURFACES


def test_corrupt_file_is_rebuilt(tmp_path):
    out = tmp_path / "ds"
    build_dataset(out, [PAIR], ["train"], seed=0, workers=1, settings=SMALL, show_progress=False)
    good = (out / "plate__flat__train.npz").read_bytes()
    (out / "plate__flat__train.npz").write_bytes(b"not a zip")
    s = build_dataset(out, [PAIR], ["train"], seed=0, workers=1, settings=SMALL, show_progress=False)
    assert s["run"]["built"] == 1
    assert (out / "plate__flat__train.npz").read_bytes() == good


def test_unwritable_output(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(PermissionError, match=r"output folder '.*file/sub' is not writable"):
        build_dataset(blocker / "sub", [PAIR], ["train"], workers=1, settings=SMALL, show_progress=False)


def test_bad_worker_count(tmp_path):
    from placebot.dataset.errors import DatasetError

    with pytest.raises(DatasetError, match=r"workers must be an integer >= 1 \(or omitted for all cores\), got 0"):
        build_dataset(tmp_path, [PAIR], ["train"], workers=0, settings=SMALL, show_progress=False)
