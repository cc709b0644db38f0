"""``placebot robot info`` and ``placebot plan``: output, exit codes and error messages."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from placebot.cli.main import main
from placebot.motion.limits import VIPER_S850_JOINT_NAMES
from placebot.motion.robot_model import VIPER_S850_READY_Q

FLAT_POSE = json.dumps([[1, 0, 0, 0.6], [0, 1, 0, 0], [0, 0, 1, 0.03], [0, 0, 0, 1]])  # the flat area on the table
UPRIGHT = json.dumps([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.0005], [0, 0, 0, 1]])  # standing, 0.5 mm above it


def _plan(*extra: str) -> list[str]:
    return ["plan", "--object", "mug", "--area", "flat", "--area-pose", FLAT_POSE, "--placement", UPRIGHT, *extra]


def test_robot_info_json(capsys):
    assert main(["robot", "info", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert [j["name"] for j in info["joints"]] == list(VIPER_S850_JOINT_NAMES)
    j2 = info["joints"][1]
    assert (j2["lower_deg"], j2["upper_deg"]) == pytest.approx((-190.0, 45.0))
    assert (j2["lower_rad"], j2["upper_rad"]) == pytest.approx((math.radians(-190.0), math.radians(45.0)))
    assert [round(j["velocity_deg_s"]) for j in info["joints"]] == [250, 250, 250, 375, 375, 600]
    assert info["joints"][0]["velocity_rad_s"] == pytest.approx(math.radians(250.0))
    assert set(info["frames"]) == {"tool0", "tcp"}
    assert np.allclose(np.asarray(info["T_tool0_tcp"])[:3, 3], [0.0, 0.0, 0.12])
    assert info["gripper"]["max_opening_m"] == 0.05
    assert Path(info["urdf"]).name == "viper_s850_gripper.urdf" and Path(info["urdf"]).is_file()
    c = info["collision"]
    assert "finger_left_0" in c["objects"] and len(c["self_pairs_checked"]) == 45
    assert {"pair": ["link_6_0", "gripper_base_0"], "because": "same body"} in c["self_pairs_excluded"]
    assert c["cell"]["table_thickness_m"] == 0.05 and c["cell"]["table_size_m"] == [1.2, 1.0]


def test_robot_info_text(capsys):
    assert main(["robot", "info"]) == 0
    out = capsys.readouterr().out
    assert "joint_6" in out and "-360.0" in out and "600.0" in out and "viper_s850_gripper.urdf" in out
    assert "T_tool0_tcp: translation [0.0, 0.0, 0.12] m" in out and "gripper: opening 0 .. 5 cm" in out
    assert "self-collision pairs: 45 checked, 21 excluded" in out


def test_plan_json(capsys):
    assert main(_plan("--json", "--rate-hz", "100")) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["object"] == "mug" and d["area"] == "flat" and d["rate_hz"] == 100.0
    assert [s["name"] for s in d["segments"]] == ["approach", "descent", "release", "retreat"]
    seg = d["segments"][0]
    assert np.allclose(seg["q"][0], VIPER_S850_READY_Q) and np.allclose(np.diff(seg["t"])[:-1], 0.01)
    assert np.allclose(d["segments"][-1]["q"][-1], d["q_final"])
    assert d["insertion_direction"] == [0.0, 0.0, 1.0]


def test_plan_text(capsys):
    assert main(_plan("--rate-hz", "20", "--q0", json.dumps(VIPER_S850_READY_Q.tolist()))) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("mug into flat: ") and "inserted along [0.0, 0.0, 1.0] (area frame)" in out[0]
    assert out[1].split() == ["segment", "kind", "start", "s", "duration", "s", "samples"]
    assert [line.split()[0] for line in out[2:6]] == ["approach", "descent", "release", "retreat"]
    rows = [line.split() for line in out[8:]]
    assert rows[0][:2] == ["0.000", "approach"] and len(rows[0]) == 2 + 18
    assert sum(int(line.split()[-1]) for line in out[2:6]) == len(rows)


def test_plan_with_a_named_or_any_grasp(capsys):
    plate = ["plan", "--object", "plate", "--area", "flat", "--area-pose", FLAT_POSE, "--placement", UPRIGHT]
    assert main(plate) == 3  # lying flat: its own grasp (the rim from the side) cannot
    assert "placebot: no plan: descent: unreachable" in capsys.readouterr().err
    assert main([*plate, "--grasp", "any", "--json"]) == 0
    chosen = json.loads(capsys.readouterr().out)["grasp"]
    assert chosen.startswith("rim-az") and "-t+" in chosen
    assert main([*plate, "--grasp", chosen]) == 0
    assert f"grasp {chosen} at " in capsys.readouterr().out.splitlines()[0]
    assert main([*plate, "--grasp", "handle"]) == 2
    assert (
        "placebot: error: object 'plate' has no grasp 'handle'; valid: rim, rim-az000-t+30" in capsys.readouterr().err
    )


def test_plan_file_inputs(tmp_path, capsys):
    pose = tmp_path / "flat.json"
    pose.write_text(FLAT_POSE)
    row = tmp_path / "rank_row.json"
    row.write_text(json.dumps({"rank": 1, "T_area_object": json.loads(UPRIGHT)}))
    assert (
        main(
            [
                "plan",
                "--object",
                "mug",
                "--area",
                "flat",
                "--area-pose",
                str(pose),
                "--placement",
                str(row),
                "--json",
                "--rate-hz",
                "50",
            ]
        )
        == 0
    )
    assert json.loads(capsys.readouterr().out)["segments"][1]["kind"] == "cartesian"


@pytest.mark.parametrize(
    "args, message",
    [
        (
            ["--area-pose", "[[1,0,0,NaN],[0,1,0,0],[0,0,1,0.03],[0,0,0,1]]"],
            "--area-pose has non-finite entries (NaN or inf); expected finite numbers",
        ),
        (
            ["--placement", "[[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]"],
            "--placement rotation is not rigid (|R^T R - I| = 3.00e+00, det = 2.000); expected an orthonormal rotation",
        ),
        (
            ["--placement", "[[1,0,0],[0,1,0],[0,0,1]]"],
            "--placement has shape (3, 3); expected a 4x4 homogeneous matrix",
        ),
        (["--placement", "[[1,0,0,0],[0,1,0"], "--placement is not valid JSON (Expecting"),
        (["--placement", '{"rank": 1}'], "--placement is a JSON object without 'T_area_object'"),
        (["--placement", "missing.json"], "--placement: cannot read 'missing.json': No such file or directory"),
        (["--q0", "[0, 0, 0]"], "--q0 has 3 values; expected 6 joint angles [rad] for 'joint_1', 'joint_2'"),
        (
            ["--q0", "[0, 1.2, 3.1, 0, 1.5, 0]"],
            "--q0: joint 'joint_2' = 68.75 deg is outside its limits [-190.00, 45.00] deg",
        ),
        (["--q0", '"ready"'], "--q0 must be a JSON list of 6 joint angles [rad], got '\"ready\"'"),
        (["--object", "teapot"], "unknown object name 'teapot'; valid names: 'plate', 'mug', 'martini'"),
        (["--area", "shelf"], "unknown area name 'shelf'; valid names: 'rack-1', 'rack-2'"),
        (["--rate-hz", "0"], "MotionLimits.rate_hz must be a finite number > 0 [Hz], got 0.0"),
    ],
)
def test_plan_bad_input_exits_2(args, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    opts = {"--object": "mug", "--area": "flat", "--area-pose": FLAT_POSE, "--placement": UPRIGHT}
    opts.update(zip(args[::2], args[1::2]))
    assert main(["plan", *[x for kv in opts.items() for x in kv]]) == 2
    err = capsys.readouterr().err
    assert err.startswith("placebot: error: ") and message in err, err


def test_unreachable_or_colliding_plan_exits_3(capsys):
    far = json.dumps([[1, 0, 0, 1.6], [0, 1, 0, 0], [0, 0, 1, 0.03], [0, 0, 0, 1]])
    assert main(["plan", "--object", "mug", "--area", "flat", "--area-pose", far, "--placement", UPRIGHT]) == 3
    err = capsys.readouterr().err
    assert err.startswith("placebot: no plan: descent: unreachable: the placement puts the tool out of reach")
    sunk = json.dumps([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -0.01], [0, 0, 0, 1]])  # 1 cm into the flat area
    assert main(["plan", "--object", "mug", "--area", "flat", "--area-pose", FLAT_POSE, "--placement", sunk]) == 3
    assert "placebot: no plan: descent: collision between held:mug:" in capsys.readouterr().err


def test_missing_urdf_is_a_clear_error(tmp_path, monkeypatch, capsys):
    import placebot.motion.robot_model as rm

    monkeypatch.setattr(rm, "URDF_DIR", tmp_path)
    assert main(["robot", "info"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(
        f"placebot: error: URDF 'viper_s850_gripper.urdf' not found in {str(tmp_path)!r}; the robot "
        "description ships in the repository's robot/urdf/ folder, found relative to the installed "
        "package, so placebot must be installed from a clone of the repository (pip install -e .)"
    )
