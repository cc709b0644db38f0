"""End to end: a small real dataset (4 pairs, 6 locations a split), the whole study on it."""

import json

import numpy as np
import pytest

from placebot.candidates.config import CandidateConfig
from placebot.cli.main import main
from placebot.dataset.build import build_dataset
from placebot.dataset.label import LabelSettings
from placebot.dataset.pairs import parse_pairs
from placebot.evaluation.config import StudyConfig
from placebot.evaluation.report import recompute

POOL = "plate:rack-1,mug:rack-1,plate:flat,mug:flat"


@pytest.fixture(scope="module")
def small_data(tmp_path_factory):
    d = tmp_path_factory.mktemp("data")
    build_dataset(
        d,
        parse_pairs(POOL),
        ("train", "test"),
        seed=3,
        workers=2,
        settings=LabelSettings(candidates=CandidateConfig(num_locations=6)),
        show_progress=False,
    )
    return d


@pytest.fixture(scope="module")
def report(small_data, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    assert (
        main(
            [
                "evaluate",
                "--data",
                str(small_data),
                "--out",
                str(out),
                "--pool",
                POOL,
                "--workers",
                "2",
                "--no-progress",
                "--no-pictures",
            ]
        )
        == 0
    )
    return out


@pytest.mark.slow
def test_the_report_holds_every_table_and_recomputes(report):
    rep = json.loads((report / "report.json").read_text())
    assert {
        "chance",
        "flat-upright",
        "lowest-point",
        "independent/SESO",
        "independent/NENO",
        "shared/NENO",
        "shared/SESO",
        "joint/NENO",
    } <= set(rep["averages"])
    assert recompute(report) == []
    md = (report / "report.md").read_text()
    for title in (
        "Table II",
        "Table III",
        "Table IV, environment-wise",
        "Table IV, object-wise",
        "Every test pair",
        "Reading: where and why ours differ",
        "Stability against preference",
    ):
        assert title in md
    assert (report / "r0_by_method.png").stat().st_size > 1000 and (report / "pre5_by_method.png").is_file()
    # hyper-parameters chosen on training splits: every grid point was tried, one chosen
    for m in ("independent", "joint", "shared"):
        sel = rep["selection"][m]
        assert sel["chosen"] in [g["hyper"] for g in sel["grid"]]


@pytest.mark.slow
def test_records_are_complete_and_honest(report):
    rep = json.loads((report / "report.json").read_text())
    recs = rep["records"]
    pairs = POOL.split(",")
    for r in recs:
        assert r["pair"] in pairs
        if r["available"]:
            assert 1 <= r["r0"] <= r["candidates"] and 0.0 <= r["pre5"] <= 1.0
        else:
            assert "r0" not in r
    # random baselines are averaged over 20 draws
    z = np.load(report / "scores.npz")
    ch = [r for r in recs if r["method"] == "chance" and r["available"]][0]
    assert z[f"scores/{ch['scores_key']}"].shape[0] == 20
    # a "new" scenario never trains on the test pair's object or area
    for r in recs:
        if r["scenario"] == "NENO" and "train_pairs" in r:
            o, a = r["pair"].split(":")
            assert all(q.split(":")[0] != o and q.split(":")[1] != a for q in r["train_pairs"])


@pytest.mark.slow
def test_a_tampered_report_is_caught(report, tmp_path):
    import shutil

    bad = tmp_path / "bad"
    shutil.copytree(report, bad)
    rep = json.loads((bad / "report.json").read_text())
    rec = next(r for r in rep["records"] if r["available"])
    rec["r0"] += 1
    (bad / "report.json").write_text(json.dumps(rep))
    assert len(recompute(bad)) == 1


def test_bad_requests_are_refused(tmp_path, capsys):
    assert main(["evaluate", "--data", str(tmp_path / "none"), "--out", str(tmp_path / "r")]) == 2
    assert "is not a directory; build one with 'placebot dataset build --out DIR'" in capsys.readouterr().err
    assert main(["evaluate", "--data", str(tmp_path), "--out", str(tmp_path / "r"), "--methods", "svm"]) == 2
    assert (
        "unknown method 'svm'; valid: 'chance', 'flat-upright', 'lowest-point', 'independent', 'joint', 'shared'"
        in capsys.readouterr().err
    )
    assert (
        main(
            [
                "evaluate",
                "--data",
                str(tmp_path),
                "--out",
                str(tmp_path / "r"),
                "--pool",
                "mug:flat",
                "--pairs",
                "plate:flat",
            ]
        )
        == 2
    )
    assert "test pairs plate:flat are not in the pool (mug:flat)" in capsys.readouterr().err
    assert main(["evaluate", "--data", str(tmp_path), "--out", str(tmp_path / "r"), "--pool", "mug:flat"]) == 2
    assert "no pair file" in capsys.readouterr().err


@pytest.mark.slow
def test_train_select_chooses_on_training_splits_only(small_data, tmp_path):
    from placebot.learning.model import load_model

    for p in small_data.glob("*__test.npz"):  # no test split is needed (or read)
        p.rename(p.with_suffix(".hidden"))
    try:
        out = tmp_path / "m.npz"
        assert (
            main(
                [
                    "train",
                    "--data",
                    str(small_data),
                    "--train-pairs",
                    POOL,
                    "--method",
                    "shared",
                    "--select",
                    "--workers",
                    "2",
                    "--tol",
                    "1e-3",
                    "--out",
                    str(out),
                ]
            )
            == 0
        )
    finally:
        for p in small_data.glob("*.hidden"):
            p.rename(p.with_suffix(".npz"))
    m = load_model(out)
    sel = m.selection
    assert sel["rule"].startswith("leave-one-task-out (NENO) on training splits")
    assert [m.hyper["C"], m.hyper["lam_s"], m.hyper["lam_b"]] == list(sel["chosen"])
    assert len(sel["grid"]) == len(StudyConfig().grid_shared) and all(g["held_out"] >= 1 for g in sel["grid"])
