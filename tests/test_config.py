"""The one configuration: config/placebot.toml reaches every section's model, `placebot config
show|check`, the cell's geometry shared by the planner and the simulated cell, and the error
messages of the section models."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from placebot.cli.main import main
from placebot.io.toml_file import dumps_toml
from placebot.motion.collision.cell import READY_JOINTS_DEG, CellLayout
from placebot.motion.robot_model import VIPER_S850_READY_Q
from placebot.service.config import SECTIONS, DaemonConfig, config_from_dict
from placebot.service.errors import ServiceConfigError
from placebot.service.planner_registry import make_planner
from sim_backend.config import SimConfig, load_sim_setup, setup_from_dict

SHIPPED = Path(__file__).resolve().parents[1] / "config" / "placebot.toml"


def _leaves(d: dict, prefix: str = "") -> dict[str, object]:
    out: dict[str, object] = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out |= _leaves(v, f"{prefix}{k}.")
        else:
            out[f"{prefix}{k}"] = v
    return out


def test_every_key_of_the_shipped_file_reaches_a_model_field():
    """Each key of config/placebot.toml is a field of its section's model, holding the file's
    value, and the file lists every key of every section (areas apart: the file gives their
    poses as position_m / rpy_deg, the models hold T_base_area)."""
    doc = tomllib.loads(SHIPPED.read_text())
    setup = load_sim_setup(SHIPPED)
    effective = setup.effective()
    file_keys = _leaves({k: v for k, v in doc.items() if k != "areas"})
    model_keys = _leaves({k: v for k, v in effective.items() if k != "areas"})
    assert sorted(file_keys) == sorted(model_keys)
    for key, value in file_keys.items():
        assert model_keys[key] == value, key
    sections = {"zenoh", "service", "ranking", "verify", "arm", "planning", "client", "physics", "motion", "cell"}
    sections |= {"security"}  # placebot/security/config.py
    sections |= {"camera", "perception"}  # placebot/perception/config.py
    assert set(SECTIONS) == sections and set(doc) == sections | {"areas", "sim"}
    # the areas: every one of the file, at the file's pose
    assert list(doc["areas"]) == list(setup.daemon.area_names)
    for name, table in doc["areas"].items():
        T = setup.daemon.area(name).T_base_area
        assert table["shape"] == setup.daemon.area(name).shape
        assert np.allclose(T[:3, 3], table["position_m"])


def test_config_show_prints_every_default_and_check_accepts_it(tmp_path, capsys):
    assert main(["config", "show"]) == 0
    text = capsys.readouterr().out
    shown = tmp_path / "shown.toml"
    shown.write_text(text)
    assert main(["config", "check", str(shown)]) == 0
    assert capsys.readouterr().out == f"{shown}: valid\n"
    doc = tomllib.loads(text)
    assert doc["cell"] == {
        "table_size_m": [1.2, 1.0],
        "table_center_m": [0.3, 0.0],
        "table_height_m": 0.75,
        "table_thickness_m": 0.05,
        "ready_joints_deg": [0.0, -90.0, 180.0, 0.0, 90.0, 0.0],
    }
    assert doc["physics"]["world"]["friction"] == 0.5 and doc["motion"]["limits"]["rate_hz"] == 500.0
    # the shown defaults are the shipped file's values
    assert main(["config", "show", "--config", str(SHIPPED)]) == 0
    assert capsys.readouterr().out.splitlines()[1:] == text.splitlines()[1:]


def test_config_check_names_every_bad_key(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        "[service]\nqueue_size = 0\nspeed = 2\n[physics.world]\nfriction = -1\n[motion.limits]\nrate_hz = 'fast'\n"
    )
    assert main(["config", "check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"placebot: error: {bad}: unknown key(s) 'speed' in [service]; valid keys: 'queue_size', "
        "'max_request_bytes', 'status_period_s', 'shutdown_grace_s'; [physics.world] PhysicsConfig.friction "
        "must be a finite number >= 0, got -1; [motion.limits] MotionLimits.rate_hz must be a finite "
        "number > 0 [Hz], got 'fast'\n"
    )
    bad.write_text("[sim]\nphysics_rate_hz = 100\nobject = 'teapot'\n")
    assert main(["config", "check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "SimConfig.physics_rate_hz must be a finite number in [240, 2000] [Hz], got 100" in err
    assert "SimConfig.object 'teapot' is unknown; valid: 'plate'" in err
    bad.write_text("[motion]\ncell = {}\n")
    assert main(["config", "check", str(bad)]) == 2
    assert "unknown key(s) 'cell' in [motion]; valid keys: 'insertion_direction'," in capsys.readouterr().err


def test_the_cell_geometry_is_defined_once_and_shared():
    doc = {
        "cell": {
            "table_size_m": [1.0, 0.8],
            "table_center_m": [0.25, 0.05],
            "ready_joints_deg": [0, -80, 170, 0, 90, 0],
        }
    }
    setup = setup_from_dict(doc)
    cell = setup.daemon.cell
    assert cell.table_size_m == (1.0, 0.8) and cell.table_center_m == (0.25, 0.05)
    # the simulated cell's table, the planner's collision table and the ready pose are [cell]'s
    assert (setup.sim.table_size_m, setup.sim.table_center_m, setup.sim.table_height_m) == (
        (1.0, 0.8),
        (0.25, 0.05),
        0.75,
    )
    assert setup.sim.initial_joints_deg == (0.0, -80.0, 170.0, 0.0, 90.0, 0.0)
    assert setup.daemon.planning.start_joints_deg == (0.0, -80.0, 170.0, 0.0, 90.0, 0.0)
    planner = make_planner("viper-s850", setup.daemon.place_config)
    assert planner.planner.config.cell == cell and planner.planner.config.collision == setup.daemon.motion.collision
    # the defaults: one table, one ready pose
    assert DaemonConfig().place_config.cell == CellLayout() == SimConfig().cell
    assert np.array_equal(np.radians(READY_JOINTS_DEG), VIPER_S850_READY_Q)
    # the stability thresholds of the verifier are the simulated cell's judgement's
    setup = setup_from_dict({"physics": {"translation_tol_m": 0.02, "min_time_s": 0.4}})
    assert (setup.sim.stable_translation_m, setup.sim.settle_min_s) == (0.02, 0.4)


def test_planner_factory_takes_its_section():
    cfg = config_from_dict({"motion": {"max_grasps": 3, "limits": {"speed_scale": 0.5}}})
    planner = make_planner("viper-s850", cfg.place_config)
    assert planner.planner.config.max_grasps == 3 and planner.planner.config.limits.speed_scale == 0.5


def test_section_models_are_frozen_and_strict():
    cfg = DaemonConfig()
    with pytest.raises(Exception, match="frozen"):
        cfg.service.queue_size = 3  # type: ignore[misc]
    with pytest.raises(
        ServiceConfigError, match=r"^ServiceSettings.queue_size must be an integer in \[1, 1000\], got True$"
    ):
        config_from_dict({"service": {"queue_size": True}})
    with pytest.raises(ServiceConfigError, match=r"^VerifySettings.cache must be true or false, got 1$"):
        config_from_dict({"verify": {"cache": 1}})
    with pytest.raises(
        ServiceConfigError, match=r"^\[cell\] CellLayout.table_size_m\[1\] must be a finite number > 0 \[m\], got 0$"
    ):
        config_from_dict({"cell": {"table_size_m": [1.0, 0]}})
    assert cfg.service.replace(queue_size=3).queue_size == 3


def test_dumps_toml_round_trips():
    doc = {"a": {"x": 1, "y": [1.5, 2.0], "s": 'q"uote', "b": True, "sub": {"z": [[1, 2], [3, 4]]}}, "top": {"k": "v"}}
    assert tomllib.loads(dumps_toml(doc)) == doc
