import json

import numpy as np

from placebot.cli.main import main
from placebot.geometry.transforms import validate_pose


def test_rank_with_the_shipped_model_verifies(capsys):
    assert main(["rank", "--object", "plate", "--area", "rack-1", "--verify", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "shared" and out["scored_by"] == "the pair's own model"
    top = out["top"]
    assert [r["rank"] for r in top] == [1, 2, 3, 4, 5]
    assert all(a["score"] >= b["score"] for a, b in zip(top, top[1:]))
    for r in top:
        validate_pose(np.array(r["T_area_object"]))
        assert set(r["verify"]) == {"stable", "preferred", "moved_m", "turned_deg"}
    # the shipped model puts a valid placement of a seen pair first
    assert top[0]["verify"]["stable"] and top[0]["verify"]["preferred"]


def test_rank_a_new_pair_votes(capsys, tmp_path):
    import trimesh

    mesh = tmp_path / "brick.stl"
    trimesh.creation.box((0.08, 0.05, 0.03)).export(mesh)
    assert main(["rank", "--object", str(mesh), "--area", "flat", "--top", "3"]) == 0
    text = capsys.readouterr().out
    assert "brick:flat" in text and "scored by voting over the training tasks" in text
    assert text.count("\n#") == 3


def test_rank_bad_input(capsys, tmp_path):
    assert main(["rank", "--object", "teapot", "--area", "flat"]) == 2
    assert "unknown object name 'teapot'" in capsys.readouterr().err
    other = tmp_path / "other.npz"
    np.savez(other, x=np.zeros(3))
    assert main(["rank", "--object", "plate", "--area", "flat", "--model", str(other)]) == 2
    assert "is not a placebot model file" in capsys.readouterr().err
    assert main(["rank", "--object", "plate", "--area", "flat", "--top", "0"]) == 2
    assert "--top must be at least 1, got 0" in capsys.readouterr().err
