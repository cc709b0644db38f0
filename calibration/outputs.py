"""Writing a calibration's files into its output folder (each atomically): ``stereo.yaml``
(OpenCV FileStorage), ``left.yaml`` and ``right.yaml`` (ROS camera_info), ``coverage.png``,
``report.json``; after hand-eye also ``camera.toml`` (the daemon's ``[camera]`` keys), or those
keys written into an existing configuration file."""

from __future__ import annotations

import os
from datetime import UTC, datetime
from pathlib import Path

from placebot.calibration.board import BoardSpec
from placebot.calibration.coverage import encode_png
from placebot.calibration.files.camera_info import camera_infos, write_camera_info
from placebot.calibration.files.camera_toml import CameraSection, write_camera_section
from placebot.calibration.files.stereo_yaml import HandEyeRecord, StereoFile, write_stereo_yaml
from placebot.calibration.hand_eye import HandEyeResult
from placebot.calibration.stereo import StereoCalibration
from placebot.calibration.views import ViewVerdict
from placebot.io.atomic import check_writable_dir, write_bytes_atomic, write_json_atomic

STEREO_FILE = "stereo.yaml"


def utc_now() -> str:
    return datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def describe_board(board: BoardSpec) -> str:
    extra = f", markers {board.marker_m * 1e3:g} mm {board.dictionary}" if board.kind == "charuco" else ""
    return f"{board.kind} {board.squares_x}x{board.squares_y} squares of {board.square_m * 1e3:g} mm{extra}"


def verdicts_json(verdicts: list[ViewVerdict]) -> list[dict]:
    return [
        {"view": v.name, "kept": v.kept, "reason": v.reason, "corners": v.corners, "sharpness": v.sharpness}
        for v in verdicts
    ]


def write_stereo_files(out: str | Path, content: StereoFile) -> Path:
    """``stereo.yaml``, ``left.yaml``, ``right.yaml`` in ``out``; the path of ``stereo.yaml``."""
    d = check_writable_dir(out)
    path = write_stereo_yaml(d / STEREO_FILE, content)
    for info in camera_infos(content.calibration):
        write_camera_info(d / f"{info.camera_name}.yaml", info)
    return path


def write_stereo_run(
    out: str | Path, cal: StereoCalibration, board: BoardSpec, verdicts: list[ViewVerdict], coverage_rgb
) -> Path:
    """The files of a stereo calibration (see the module)."""
    d = check_writable_dir(out)
    path = write_stereo_files(d, StereoFile(cal, utc_now(), describe_board(board)))
    write_bytes_atomic(d / "coverage.png", encode_png(coverage_rgb))
    report = {
        "rms_px": cal.rms_px,
        "rms_left_px": cal.left.rms_px,
        "rms_right_px": cal.right.rms_px,
        "baseline_m": cal.baseline_m,
        "fx_left_px": float(cal.left.K[0, 0]),
        "fy_left_px": float(cal.left.K[1, 1]),
        "views": verdicts_json(verdicts),
    }
    write_json_atomic(d / "report.json", report)
    return path


def write_hand_eye_run(
    out: str | Path,
    cal: StereoCalibration,
    calibrated_at: str,
    board: BoardSpec,
    result: HandEyeResult,
    verdicts: list[ViewVerdict],
    config: str | Path | None = None,
) -> tuple[Path, Path]:
    """The files of a hand-eye calibration: the stereo files with the hand-eye result, the
    ``[camera]`` keys (into ``config`` if given, else ``camera.toml`` in ``out``) and
    ``hand_eye.json`` (the residuals per pose); the paths of ``stereo.yaml`` and the TOML file."""
    d = check_writable_dir(out)
    he = HandEyeRecord(result.T_base_camera, result.T_tool_board, result.rms_px, utc_now())
    stereo_path = write_stereo_files(d, StereoFile(cal, calibrated_at, describe_board(board), he))
    toml_path = Path(config) if config is not None else d / "camera.toml"
    rel = os.path.relpath(stereo_path.resolve(), toml_path.resolve().parent)
    w, h = cal.image_size
    section = CameraSection(rel, w, h, result.T_base_camera)
    write_camera_section(toml_path, section, comment=f"written by placebot calibrate hand-eye, {he.solved_at}")
    report = {
        "T_base_camera": result.T_base_camera.tolist(),
        "T_tool_board": result.T_tool_board.tolist(),
        "rms_px": result.rms_px,
        "poses": [
            {
                "view": r.name,
                "translation_mm": r.translation_mm,
                "rotation_deg": r.rotation_deg,
                "reprojection_px": r.reprojection_px,
            }
            for r in result.residuals
        ],
        "views": verdicts_json(verdicts),
    }
    write_json_atomic(d / "hand_eye.json", report)
    return stereo_path, toml_path
