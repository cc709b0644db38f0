import json
import subprocess
import sys

import numpy as np

from placebot.cli.main import main
from placebot.shapes.registry import AREA_NAMES, OBJECT_NAMES


def test_shapes_list_json_names_exactly_as_the_spec(capsys):
    assert main(["shapes", "list", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in rows] == list(OBJECT_NAMES + AREA_NAMES)
    assert [r["kind"] for r in rows] == ["object"] * 8 + ["area"] * 7
    assert all(isinstance(r["params"], dict) and r["params"] for r in rows)
    assert OBJECT_NAMES == ("plate", "mug", "martini", "bowl", "candy-cane", "disc", "spoon", "tuning-fork")
    assert AREA_NAMES == ("rack-1", "rack-2", "rack-3", "flat", "pen-holder", "hook", "stemware-holder")


def test_shapes_grasps(capsys):
    assert main(["shapes", "grasps", "martini"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == (
        "32 grasps of martini (the first is its own; the tool's approach and closing directions in the object's frame):"
    )
    assert out[1].split()[:4] == ["stem", "opening", "18.0", "mm"] and len(out) == 33
    assert main(["shapes", "grasps", "plate", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc[0]["name"] == "rim" and len(doc[0]["T_object_tcp"]) == 4 and doc[0]["width_m"] > 0
    assert main(["shapes", "grasps", "rack-1"]) == 2
    assert "unknown object name 'rack-1'; valid names: 'plate'" in capsys.readouterr().err


def test_shapes_export(tmp_path, capsys):
    assert main(["shapes", "export", "plate", "--out", str(tmp_path)]) == 0
    meta = json.loads((tmp_path / "plate.json").read_text())
    parts = sorted(tmp_path.glob("plate_part_*.obj"))
    assert len(parts) == meta["num_parts"] == len(meta["files"]["parts"]) > 1
    assert parts[0].name == "plate_part_00.obj"
    assert meta["kind"] == "object" and meta["mass_kg"] > 0 and "grasp" in meta and "frame" in meta
    assert meta["simulation"]["physics"]["friction"] == 0.5
    import trimesh

    surf = trimesh.load(tmp_path / "plate.obj", force="mesh", process=False)
    assert surf.is_watertight
    assert np.isclose(surf.volume * meta["density_kg_m3"], meta["mass_kg"], rtol=1e-6)
    for p in parts:
        assert trimesh.load(p, force="mesh").is_convex


def test_unknown_name_exits_2_and_lists_valid(tmp_path, capsys):
    assert main(["shapes", "export", "teapot", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "placebot: error: unknown shape name 'teapot'; valid names: 'plate', 'mug'" in err
    assert "'stemware-holder', or a mesh file (.obj, .stl, .ply)" in err
    assert list(tmp_path.iterdir()) == []


def test_dataset_build_bad_pair_exits_2(tmp_path, capsys):
    assert main(["dataset", "build", "--out", str(tmp_path / "d"), "--pairs", "plate:moon"]) == 2
    assert "unknown pair 'plate:moon'" in capsys.readouterr().err
    assert not (tmp_path / "d").exists()


def test_console_script_runs():
    r = subprocess.run([sys.executable, "-m", "placebot.cli.main", "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and "placebot 0.1.0" in r.stdout


def test_json_output_is_clean_for_pipes():
    r = subprocess.run(
        [sys.executable, "-m", "placebot.cli.main", "shapes", "list", "--json"], capture_output=True, text=True
    )
    assert r.returncode == 0
    assert [row["name"] for row in json.loads(r.stdout)][:2] == ["plate", "mug"]


def test_dataset_show_renders_a_picture(tmp_path, capsys):
    from placebot.candidates.config import CandidateConfig
    from placebot.dataset.build import build_dataset
    from placebot.dataset.label import LabelSettings
    from placebot.dataset.pairs import Pair

    build_dataset(
        tmp_path,
        [Pair("plate", "flat")],
        ["train"],
        workers=1,
        settings=LabelSettings(candidates=CandidateConfig(num_locations=3)),
        show_progress=False,
    )
    assert main(["dataset", "show", "--data", str(tmp_path), "--pair", "plate:flat", "--per-class", "1"]) == 0
    png = tmp_path / "plate__flat__train.png"
    assert capsys.readouterr().out.strip() == str(png)
    import cv2

    img = cv2.imread(str(png))
    assert img is not None and img.shape[0] >= 360 and img.std() > 5  # a real picture, not a blank
    assert main(["dataset", "show", "--data", str(tmp_path), "--pair", "plate:flat", "--split", "test"]) == 2
    assert "no pair file" in capsys.readouterr().err


def test_export_all(tmp_path, capsys):
    assert main(["shapes", "export", "all", "--out", str(tmp_path)]) == 0
    for name in OBJECT_NAMES + AREA_NAMES:
        assert (tmp_path / f"{name}.json").is_file() and (tmp_path / f"{name}_part_00.obj").is_file()
