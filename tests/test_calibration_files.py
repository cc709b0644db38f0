"""The calibration files: written atomically, read back with bit-identical numbers, and a
missing, malformed or stale calibration named clearly."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from placebot.calibration.errors import CalibrationFileError, StaleCalibrationError
from placebot.calibration.files.camera_info import camera_infos, read_camera_info, write_camera_info
from placebot.calibration.files.camera_toml import (
    CameraSection,
    check_camera_calibration,
    read_camera_section,
    write_camera_section,
)
from placebot.calibration.files.stereo_yaml import HandEyeRecord, StereoFile, read_stereo_yaml, write_stereo_yaml
from placebot.calibration.stereo import CameraModel, StereoCalibration
from placebot.geometry.transforms import make_pose, rot_z

SIZE = (648, 488)


def calibration(seed: int = 0) -> StereoCalibration:
    """A stereo calibration with awkward numbers (all 17 digits matter), rectified by OpenCV."""
    rng = np.random.default_rng(seed)
    K1 = np.array([[493.0 + rng.normal(), 0, 323.5 + rng.normal()], [0, 492.7 + rng.normal(), 243.5], [0, 0, 1]])
    K2 = K1 + np.diag([rng.normal(), rng.normal(), 0])
    D1, D2 = rng.normal(size=5) * 0.01, rng.normal(size=5) * 0.01
    R = cv2.Rodrigues(rng.normal(size=3) * 0.01)[0]
    T = (np.array([-0.12, 0.0, 0.0]) + rng.normal(size=3) * 1e-4).reshape(3, 1)
    R1, R2, P1, P2, Q, _, _ = cv2.stereoRectify(K1, D1, K2, D2, SIZE, R, T, flags=cv2.CALIB_ZERO_DISPARITY, alpha=0)
    E = rng.normal(size=(3, 3))
    F = rng.normal(size=(3, 3))
    left, right = CameraModel(K1, D1, SIZE, 0.123456789), CameraModel(K2, D2, SIZE, 0.1 + 1e-17)
    return StereoCalibration(left, right, R, T, E, F, R1, R2, P1, P2, Q, 1 / 7)


HAND_EYE = HandEyeRecord(
    make_pose(rot_z(1 / 3), [1.1 / 3, 0.2, 0.7]),
    make_pose(rot_z(-0.2), [0.0, 0.1, 1 / 30]),
    0.2,
    "2026-12-17T21:00:00Z",
)


def test_stereo_yaml_round_trips_bit_identically(tmp_path: Path) -> None:
    cal = calibration()
    content = StereoFile(cal, "2026-12-17T20:00:00Z", "charuco 7x5 40 mm", HAND_EYE)
    path = write_stereo_yaml(tmp_path / "stereo.yaml", content)
    back = read_stereo_yaml(path)
    for name in ("R", "T", "E", "F", "R1", "R2", "P1", "P2", "Q"):
        a, b = np.asarray(getattr(cal, name)), getattr(back.calibration, name)
        assert np.array_equal(a.reshape(b.shape), b), name
    for side in ("left", "right"):
        a, b = getattr(cal, side), getattr(back.calibration, side)
        assert np.array_equal(a.K, b.K) and np.array_equal(a.D, b.D) and a.rms_px == b.rms_px
    assert back.calibration.rms_px == 1 / 7 and back.calibration.image_size == SIZE
    assert np.array_equal(back.hand_eye.T_base_camera, HAND_EYE.T_base_camera)
    assert np.array_equal(back.hand_eye.T_tool_board, HAND_EYE.T_tool_board)
    assert (back.calibrated_at, back.board, back.hand_eye.solved_at) == (
        "2026-12-17T20:00:00Z",
        "charuco 7x5 40 mm",
        "2026-12-17T21:00:00Z",
    )
    # plain OpenCV reads it as well
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    assert np.array_equal(fs.getNode("Q").mat(), cal.Q)
    assert [p.name for p in tmp_path.iterdir()] == ["stereo.yaml"]  # no temporary file left behind


def test_camera_info_round_trips_bit_identically(tmp_path: Path) -> None:
    cal = calibration(1)
    for info in camera_infos(cal):
        back = read_camera_info(write_camera_info(tmp_path / f"{info.camera_name}.yaml", info))
        assert (back.camera_name, back.width, back.height) == (info.camera_name, 648, 488)
        for key in ("K", "D", "R", "P"):
            assert np.array_equal(getattr(back, key), getattr(info, key)), key
    text = (tmp_path / "left.yaml").read_text()
    assert text.startswith("image_width: 648\nimage_height: 488\ncamera_name: left\ncamera_matrix:\n  rows: 3\n")
    assert "distortion_model: plumb_bob\n" in text


def test_camera_section_round_trips_and_keeps_the_rest_of_the_config(tmp_path: Path) -> None:
    section = CameraSection("stereo.yaml", 648, 488, HAND_EYE.T_base_camera)
    alone = write_camera_section(tmp_path / "camera.toml", section, comment="from placebot calibrate")
    back = read_camera_section(alone)
    assert np.array_equal(back.T_base_camera, section.T_base_camera) and back.calibration == "stereo.yaml"
    config = tmp_path / "placebot.toml"
    config.write_text(
        '[zenoh]\nprefix = "placebot"\n\n[camera]\n# the camera node\ndriver = "zenoh"\n'
        "T_base_camera = [\n  [1, 0, 0, 0],\n  [0, 1, 0, 0],\n  [0, 0, 1, 0],\n  [0, 0, 0, 1],\n]  # measured\n"
        'width_px = 640\n\n[camera.sim]\nseed = 3\n\n[arm]\ndriver = "none"\n'
    )
    write_camera_section(config, section)
    text = config.read_text()
    import tomllib

    doc = tomllib.loads(text)
    assert doc["zenoh"] == {"prefix": "placebot"} and doc["arm"] == {"driver": "none"}
    assert doc["camera"]["driver"] == "zenoh" and doc["camera"]["sim"] == {"seed": 3}
    assert doc["camera"]["width_px"] == 648 and doc["camera"]["calibration"] == "stereo.yaml"
    assert np.array_equal(np.array(doc["camera"]["T_base_camera"]), section.T_base_camera)
    assert "# the camera node" in text and "measured" not in text
    fresh = tmp_path / "other.toml"
    fresh.write_text('[arm]\ndriver = "none"\n')
    write_camera_section(fresh, section)
    assert tomllib.loads(fresh.read_text())["camera"]["height_px"] == 488


def test_a_missing_or_stale_calibration_is_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "stereo.yaml"
    with pytest.raises(CalibrationFileError) as exc:
        check_camera_calibration(path, 648, 488, None)
    assert str(exc.value) == (
        f"stereo calibration file {str(path)!r} does not exist; run 'placebot calibrate stereo' (and then "
        "'hand-eye') first"
    )
    with pytest.raises(CalibrationFileError, match=r"^no stereo calibration is configured \(\[camera\] calibration"):
        check_camera_calibration("", 648, 488, None)
    write_stereo_yaml(path, StereoFile(calibration(), "2026-12-17T20:00:00Z", "b"))
    assert check_camera_calibration(path, 648, 488, None).hand_eye is None
    with pytest.raises(StaleCalibrationError) as exc:
        check_camera_calibration(path, 1032, 776, None)
    assert str(exc.value) == (
        f"the stereo calibration {str(path)!r} was made at 648x488 px but the camera is configured at 1032x776 px "
        "([camera] width_px, height_px); calibrate again in this video mode"
    )
    with pytest.raises(StaleCalibrationError, match="has no hand-eye result; rerun 'placebot calibrate hand-eye'"):
        check_camera_calibration(path, 648, 488, HAND_EYE.T_base_camera)
    write_stereo_yaml(path, StereoFile(calibration(), "2026-12-17T20:00:00Z", "b", HAND_EYE))
    assert check_camera_calibration(path, 648, 488, HAND_EYE.T_base_camera).hand_eye is not None
    moved = HAND_EYE.T_base_camera.copy()
    moved[0, 3] += 1e-6
    with pytest.raises(StaleCalibrationError, match=r"^\[camera\] T_base_camera differs from the hand-eye result"):
        check_camera_calibration(path, 648, 488, moved)


def test_malformed_files_name_the_key(tmp_path: Path) -> None:
    path = write_stereo_yaml(tmp_path / "s.yaml", StereoFile(calibration(), "t", "b"))
    text = path.read_text()
    path.write_text(text.replace("P1: !!opencv-matrix\n   rows: 3", "P1: !!opencv-matrix\n   rows: 3x"))
    with pytest.raises(CalibrationFileError):
        read_stereo_yaml(path)
    cut = text[: text.index("Q:")]
    path.write_text(cut)
    with pytest.raises(CalibrationFileError) as exc:
        read_stereo_yaml(path)
    assert str(exc.value) == f"{str(path)!r}: Q must be a 4x4 matrix, got missing"
    path.write_text("not: [yaml")
    with pytest.raises(CalibrationFileError):
        read_stereo_yaml(path)
    bad = tmp_path / "c.toml"
    bad.write_text(
        "[camera]\ncalibration = 's.yaml'\nwidth_px = 648\nheight_px = 488\nT_base_camera = [[1, 0], [0, 1]]\n"
    )
    with pytest.raises(CalibrationFileError, match=r"\[camera\] T_base_camera has shape \(2, 2\)"):
        read_camera_section(bad)


def test_not_yaml_is_named(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_text("not: [yaml")
    with pytest.raises(CalibrationFileError, match=r"^stereo calibration file '.*s.yaml' is not an OpenCV YAML file"):
        read_stereo_yaml(path)
