"""placebot experiment robot: Table V's metrics, the seeded perturbation, the configuration,
and a small run of the daemon and the simulated cell on loopback Zenoh."""

import json
import math

import numpy as np
import pytest

from placebot.dataset.errors import DatasetError
from placebot.experiments.errors import ExperimentError
from placebot.experiments.metrics import group_stats, summarize, trial_r0, trial_rank
from placebot.experiments.perturbation import PerturbationBounds, perturb
from placebot.experiments.report import table_markdown
from placebot.experiments.robot import (
    RobotExperimentConfig,
    cell_toml,
    retries_supported,
    run_robot_experiment,
)
from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import make_pose, rot_z
from placebot.shapes.registry import get_shape

READY = (0.0, -90.0, 180.0, 0.0, 90.0, 0.0)


def _a(placed=True, stable=True, preferred=True, rank=1):
    return {
        "placed": placed,
        "stable": stable if placed else None,
        "preferred": preferred if placed else None,
        "rank": rank if placed else None,
    }


def _t(model, pair, *attempts):
    return {"model": model, "pair": pair, "attempts": list(attempts)}


def test_r0_and_rank_of_hand_made_trials():
    assert trial_r0(_t("seso", "p", _a(rank=3))) == 1
    assert trial_rank(_t("seso", "p", _a(rank=3))) == 3
    t = _t("neno", "p", _a(preferred=False, rank=1), _a(stable=False, rank=2), _a(rank=4))
    assert trial_r0(t) == 3 and trial_rank(t) == 4
    assert trial_r0(_t("neno", "p", _a(preferred=False))) is None
    assert trial_rank(_t("neno", "p", _a(placed=False))) is None
    assert trial_r0(_t("neno", "p")) is None


def test_group_stats_count_only_first_placements():
    trials = [
        _t("seso", "p", _a()),  # success at once
        _t("seso", "p", _a(preferred=False, rank=1), _a(rank=2)),  # stable, not preferred first
        _t("seso", "p", _a(stable=False, preferred=False)),  # never succeeded
        _t("seso", "p", _a(placed=False)),
    ]  # nothing placed
    s = group_stats(trials)
    assert s["trials"] == 4 and s["placed"] == 3 and s["failed"] == 2
    assert s["r0"] == pytest.approx(1.5) and s["rank"] == pytest.approx(1.5)
    assert s["p_stability"] == pytest.approx(200 / 3) and s["p_preference"] == pytest.approx(100 / 3)
    empty = group_stats([_t("seso", "p", _a(placed=False))])
    assert empty["p_stability"] is None and empty["r0"] is None and empty["failed"] == 1


def test_summary_averages_pairs_like_the_paper():
    trials = [
        _t("seso", "a", _a()),
        _t("seso", "a", _a(stable=False)),
        _t("seso", "b", _a(rank=2)),
        _t("neno", "a", _a(placed=False)),
    ]
    s = summarize(trials)
    assert list(s["per_pair"]) == ["seso", "neno"] and list(s["per_pair"]["seso"]) == ["a", "b"]
    assert s["per_pair"]["seso"]["a"]["p_stability"] == 50.0
    avg = s["average"]["seso"]
    assert avg["p_stability"] == 75.0 and avg["p_preference"] == 75.0  # mean of 50 and 100
    assert avg["r0"] == 1.0 and avg["rank"] == 1.5 and avg["trials"] == 3 and avg["failed"] == 1
    assert s["average"]["neno"]["p_stability"] is None and s["average"]["neno"]["placed"] == 0
    md = table_markdown(s, ["seso", "neno"], ["plate:rack-1", "a", "b"])
    assert "| rack-1 | plate | - | 1.0 | - | - | 100 | - | 100 | 0/0 |" in md
    assert "| **average** | | 1.0 | 1.0 | 1.5 | 75 | 98 | 75 | 98 | 3/3 |" in md
    assert "1 trial(s) without a successful placement" in md


def test_perturbation_is_seeded_and_within_bounds():
    T0 = make_pose(rot_z(math.pi), np.array([0.5, 0.0, 0.0]))
    b = PerturbationBounds()
    draws = [perturb((0, 26, k), T0, READY, b) for k in range(200)]
    again = perturb((0, 26, 7), T0, READY, b)
    assert np.array_equal(again.T_base_area, draws[7].T_base_area)
    assert np.array_equal(again.initial_joints_deg, draws[7].initial_joints_deg)
    assert not np.array_equal(draws[0].T_base_area, draws[1].T_base_area)
    dx = np.array([d.dx_m for d in draws])
    dyaw = np.array([d.dyaw_deg for d in draws])
    dq = np.array([d.djoints_deg for d in draws])
    assert np.all(np.abs(dx) <= 0.02) and np.all(np.abs(dyaw) <= 10.0) and np.all(np.abs(dq) <= 5.0)
    assert dx.max() > 0.015 and dyaw.min() < -8.0 and np.abs(dq).max() > 4.5  # the bounds are used, not just kept
    for d in draws[:20]:
        T = d.T_base_area
        assert np.allclose(T[:3, 3], T0[:3, 3] + [d.dx_m, d.dy_m, 0.0])
        yaw = math.degrees(math.atan2(T[1, 0], T[0, 0]))
        assert math.isclose((yaw - 180.0 - d.dyaw_deg + 180) % 360 - 180, 0.0, abs_tol=1e-9)
        assert np.allclose(d.initial_joints_deg, np.array(READY) + d.djoints_deg)
    still = perturb((1,), T0, READY, PerturbationBounds(area_shift_m=0.0, area_yaw_deg=0.0, joint_deg=0.0))
    assert np.array_equal(still.T_base_area, T0) and np.array_equal(still.initial_joints_deg, READY)


def test_perturbation_refuses_bad_input():
    T0 = np.eye(4)
    with pytest.raises(
        ExperimentError, match=r"a perturbation seed must be a non-empty sequence of integers >= 0, got \(-1,\)"
    ):
        perturb((-1,), T0, READY)
    with pytest.raises(
        ExperimentError, match=r"ready_joints_deg must be 6 finite joint angles \[deg\], got \[0.0, 1.0\]"
    ):
        perturb((0,), T0, (0.0, 1.0))
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(PoseError, match="T_base_area"):
        perturb((0,), bad, READY)
    with pytest.raises(
        ExperimentError, match=r"PerturbationBounds.area_shift_m must be a finite number >= 0 \[m\], got -0.01"
    ):
        PerturbationBounds(area_shift_m=-0.01)


def test_config_refuses_bad_values(tmp_path):
    with pytest.raises(ExperimentError, match=r"models must be one or more of 'seso', 'neno', got \('sesx',\)"):
        RobotExperimentConfig(models=("sesx",))
    with pytest.raises(ExperimentError, match=r"RobotExperimentConfig.trials must be an integer in \[1, 1000\], got 0"):
        RobotExperimentConfig(trials=0)
    with pytest.raises(
        ExperimentError, match=r"^RobotExperimentConfig.grasps 'best' is unknown; valid: 'choose', 'own'$"
    ):
        RobotExperimentConfig(grasps="best")
    with pytest.raises(ExperimentError, match=r"RobotExperimentConfig.pages must be an integer in \[1, 20\], got 0"):
        RobotExperimentConfig(pages=0)
    with pytest.raises(ExperimentError, match="repeated pairs"):
        RobotExperimentConfig(pairs=("plate:rack-1", "plate:rack-1"))
    with pytest.raises(DatasetError, match="plate:hook"):
        RobotExperimentConfig(pairs=("plate:hook",))
    with pytest.raises(
        ExperimentError, match="the NENO models are trained at run time from a built dataset: give --data"
    ):
        run_robot_experiment(RobotExperimentConfig(pairs=("plate:rack-1",), trials=1), tmp_path / "out")


def test_cell_toml_carries_the_perturbed_scene(tmp_path):
    import tomllib

    from placebot.dataset.pairs import parse_pairs
    from sim_backend.config import load_sim_setup

    pair = parse_pairs("plate:rack-1")[0]
    d = perturb((0, 0, 0), make_pose(t=np.array([0.5, 0.0, 0.0])), READY)
    text = cell_toml("pfx", pair, d, 0.0)
    (tmp_path / "cell.toml").write_text(text)
    setup = load_sim_setup(tmp_path / "cell.toml")
    assert np.allclose(setup.daemon.area("rack-1").T_base_area, d.T_base_area)
    assert np.allclose(tomllib.loads(text)["sim"]["initial_joints_deg"], d.initial_joints_deg)
    assert setup.sim.object == "plate" and setup.sim.area == "rack-1"


def _synthetic_dataset(folder, pairs, seed=0):
    """Pair files in the dataset's format (features (n,120), valid, digest) for the NENO
    training: a seeded linear rule labels random features, enough to train a real model."""
    rng = np.random.default_rng(seed)
    w = rng.normal(size=120)
    for p in pairs:
        X = rng.normal(size=(40, 120)).astype(np.float32)
        valid = X @ w > 0.5
        np.savez(folder / f"{p.stem}__train.npz", features=X, valid=valid, digest=np.array(f"synthetic-{p.key}"))


@pytest.mark.slow
def test_small_run_writes_robot_json_and_md_that_recompute(tmp_path):
    from placebot.dataset.pairs import parse_pairs
    from placebot.evaluation.scenarios import training_pairs

    pair = parse_pairs("plate:rack-1")[0]
    data = tmp_path / "data"
    data.mkdir()
    _synthetic_dataset(data, training_pairs("NENO", pair))
    lines = []
    cfg = RobotExperimentConfig(pairs=("plate:rack-1",), trials=1, seed=3)
    doc = run_robot_experiment(cfg, tmp_path / "out", data, progress=lines.append)
    out = tmp_path / "out"
    saved = json.loads((out / "robot.json").read_text())
    assert saved["trials"] == json.loads(json.dumps(doc["trials"]))
    assert [(t["model"], t["pair"], t["trial"], t["seed"]) for t in saved["trials"]] == [
        ("seso", "plate:rack-1", 0, [3, 0, 0]),
        ("neno", "plate:rack-1", 0, [3, 0, 0]),
    ]
    assert saved["summary"] == json.loads(json.dumps(summarize(saved["trials"])))
    assert lines[0].startswith("trained the NENO model of plate:rack-1 in ")
    assert lines[1].startswith("[1/2] seso plate:rack-1 trial 0: ") and lines[2].startswith("[2/2] neno plate:rack-1 ")
    seso = saved["trials"][0]
    a = seso["attempts"][0]
    # the shipped model places a plate in rack-1 stably and preferred, as in `placebot demo`
    assert a["placed"] and a["success"] and seso["ended"] == "success"
    assert a["ground_truth"]["outcome"]["state"] == "settled"
    # the cell stood the area where the request said: the perturbed pose, not the nominal one
    assert np.allclose(a["ground_truth"]["T_base_area"], seso["perturbation"]["T_base_area"])
    assert not np.allclose(seso["perturbation"]["T_base_area"], make_pose(t=np.array([0.5, 0.0, 0.0])))
    assert a["reply"]["ranking"]["scored_by"] is not None and a["reply"]["top_k"] == 10
    # the grasp was chosen by a plan-only request, the plate handed over in it, then placed in it
    assert a["plan_reply"]["outcome"] == "planned" and a["plan_reply"]["grasp"] == a["grasp"] == a["reply"]["grasp"]
    assert a["ground_truth"]["gripper"]["holding"] is False and a["grasp"] in get_shape("plate", "object").grasp_names
    neno = saved["trials"][1]
    assert (
        neno["model_file"].endswith("models/neno__plate__rack-1.npz")
        and (out / "models/neno__plate__rack-1.npz").is_file()
    )
    if not neno["attempts"][0]["success"] and neno["attempts"][0]["placed"]:
        assert retries_supported() or neno["ended"].startswith("no_retry")
    md = (out / "robot.md").read_text()
    s = saved["summary"]["per_pair"]["seso"]["plate:rack-1"]
    assert f"| rack-1 | plate | {s['r0']:.1f} | 1.0 | {s['rank']:.1f} | 100 | 100 | 100 | 100 | 1/1 |" in md
    assert "### NENO" in md
    assert (out / "pictures/seso__plate__rack-1.png").stat().st_size > 10_000
    assert (out / "pictures/neno__plate__rack-1.png").is_file()


def test_cli_refuses_bad_options(tmp_path, capsys):
    from placebot.cli.main import main

    assert main(["experiment", "robot", "--models", "seso", "--top-k", "30", "--out", str(tmp_path)]) == 2
    assert "RobotExperimentConfig.top_k must be an integer in [1, 20], got 30" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["experiment", "robot", "--grasps", "best", "--out", str(tmp_path)])
    assert e.value.code == 2 and "invalid choice: 'best' (choose from 'choose', 'own')" in capsys.readouterr().err
