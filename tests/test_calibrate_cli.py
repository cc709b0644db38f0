"""``placebot calibrate``: stereo from recorded pairs, hand-eye from recorded pose/image pairs
(the manual mode), the files they write and the start-up check that reads them back."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from calibration.recorded import PoseView, write_view
from calibration.synthetic import BoardRenderer, PinholeCamera, random_board_poses
from placebot.calibration.board import BoardSpec
from placebot.calibration.files.camera_toml import check_camera_calibration, read_camera_section
from placebot.calibration.stereo_views import StereoPair
from placebot.cli.main import main
from placebot.geometry.transforms import invert, make_pose, rotation_angle

K = np.array([[493.0, 0.0, 324.0], [0.0, 493.0, 244.0], [0.0, 0.0, 1.0]])
CAM = PinholeCamera(K, np.zeros(5), (648, 488))
T_RIGHT_LEFT = make_pose(t=[-0.12, 0.0, 0.0])
T_BASE_CAMERA = make_pose(np.array([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]), [1.2, 0.0, 0.5])
T_TOOL_BOARD = make_pose(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]), [-0.14, -0.003, 0.245])


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """12 recorded views of the board (rectified ideal pair) with their tool poses."""
    d = tmp_path_factory.mktemp("views")
    board = BoardSpec()
    r = BoardRenderer(board)
    for i, T in enumerate(random_board_poses(CAM, board, 12, seed=3, distance_m=(0.5, 0.8), max_tilt_deg=35)):
        pair = StereoPair(
            f"pose-{i:02d}",
            r.render(CAM, T, supersample=2, noise_std=1.0, seed=2 * i),
            r.render(CAM, T_RIGHT_LEFT @ T, supersample=2, noise_std=1.0, seed=2 * i + 1),
        )
        write_view(d, PoseView(pair, T_BASE_CAMERA @ T @ invert(T_TOOL_BOARD)))
    return d


def test_stereo_then_hand_eye_from_recorded_views(recorded: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "cal"
    assert main(["calibrate", "stereo", "--views", str(recorded), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "12 of 12 views kept; RMS " in printed
    assert sorted(p.name for p in out.iterdir()) == [
        "coverage.png",
        "left.yaml",
        "report.json",
        "right.yaml",
        "stereo.yaml",
    ]
    report = json.loads((out / "report.json").read_text())
    assert report["rms_px"] < 0.3 and abs(report["baseline_m"] - 0.12) < 0.5e-3
    config = tmp_path / "placebot.toml"
    config.write_text('[camera]\ndriver = "zenoh"\n')
    args = ["calibrate", "hand-eye", "--views", str(recorded), "--stereo", str(out / "stereo.yaml")]
    assert main([*args, "--rectified", "--out", str(out), "--write-config", str(config)]) == 0
    printed = capsys.readouterr().out
    assert "pose-00" in printed and "T_base_camera: position " in printed
    section = read_camera_section(config)
    assert section.calibration == "cal/stereo.yaml" and (section.width_px, section.height_px) == (648, 488)
    T = section.T_base_camera
    assert np.linalg.norm(T[:3, 3] - T_BASE_CAMERA[:3, 3]) < 2e-3
    assert np.rad2deg(rotation_angle(T[:3, :3], T_BASE_CAMERA[:3, :3])) < 0.2
    # what the daemon checks at start: the file exists, the size fits, T_base_camera is the file's
    content = check_camera_calibration(tmp_path / section.calibration, 648, 488, T)
    assert np.array_equal(content.hand_eye.T_base_camera, T)
    residuals = json.loads((out / "hand_eye.json").read_text())["poses"]
    assert len(residuals) == 12 and all(r["reprojection_px"] < 1.0 for r in residuals)
    # a new stereo calibration makes the hand-eye result stale
    assert main(["calibrate", "stereo", "--views", str(recorded), "--out", str(out)]) == 0
    assert main(["calibrate", "board", "--out", str(tmp_path / "b.png")]) == 0
    from placebot.calibration.errors import StaleCalibrationError

    with pytest.raises(StaleCalibrationError):
        check_camera_calibration(tmp_path / section.calibration, 648, 488, T)


def test_bad_input_is_a_clear_error(tmp_path: Path, capsys) -> None:
    assert main(["calibrate", "stereo", "--views", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err == (
        f"placebot: error: the views folder {str(tmp_path)!r} has no NAME_left.png / NAME_right.png pairs; "
        "record views first\n"
    )
    assert main(["calibrate", "stereo", "--views", str(tmp_path), "--squares", "7by5"]) == 2
    assert "--squares must be like 7x5" in capsys.readouterr().err
    assert main(["calibrate", "hand-eye", "--views", str(tmp_path)]) == 2
    assert capsys.readouterr().err == (
        "placebot: error: manual hand-eye needs the camera's intrinsics: give --stereo FILE\n"
    )
