"""The daemon's ``[camera]`` section from a calibration: ``calibration`` (the stereo calibration
file, relative to the TOML file's folder), ``width_px``, ``height_px`` and ``T_base_camera``
(the left camera's optical frame in the robot's base frame [m]; perception's
``placebot.perception.config.CameraConfig`` reads these keys).

Written as a file of its own, or into an existing configuration file: only those keys of its
``[camera]`` table are replaced (a missing table is appended), comments and other keys are kept,
and the result must parse as TOML and read back with the same numbers before it replaces the
file (atomically). Floats are written with Python's shortest round-trip repr: bit-identical.

:func:`check_camera_calibration` is the start-up check of the daemon and the camera nodes: a
missing, malformed or stale calibration is an error that says what to rerun.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from placebot.calibration.errors import CalibrationFileError, StaleCalibrationError
from placebot.calibration.files.stereo_yaml import StereoFile, read_stereo_yaml
from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import validate_pose
from placebot.io.atomic import write_text_atomic

KEYS = ("calibration", "width_px", "height_px", "T_base_camera")
_HEADER = re.compile(r"^\s*\[\s*([A-Za-z0-9_.\-\"' ]+?)\s*\]\s*(#.*)?$")


@dataclass(frozen=True, eq=False)
class CameraSection:
    """The calibration's keys of ``[camera]``."""

    calibration: str
    width_px: int
    height_px: int
    T_base_camera: np.ndarray

    def lines(self) -> list[str]:
        rows = ", ".join("[" + ", ".join(repr(float(x)) for x in row) + "]" for row in self.T_base_camera)
        return [
            f"calibration = {_toml_string(self.calibration)}",
            f"width_px = {int(self.width_px)}",
            f"height_px = {int(self.height_px)}",
            f"T_base_camera = [{rows}]",
        ]


def _toml_string(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def camera_section_text(section: CameraSection, comment: str = "") -> str:
    """A TOML document holding only the ``[camera]`` table."""
    head = [f"# {line}" for line in comment.splitlines()] if comment else []
    return "\n".join([*head, "[camera]", *section.lines()]) + "\n"


def _key_of(line: str) -> str | None:
    m = re.match(r"^\s*([A-Za-z0-9_\-]+)\s*=", line)
    return m.group(1) if m else None


def _value_end(lines: list[str], start: int) -> int:
    """The index after the last line of the (possibly multi-line array) value starting at ``start``."""
    depth, i = 0, start
    while i < len(lines):
        text = re.sub(r'"(?:\\.|[^"\\])*"', '""', lines[i]).split("#", 1)[0]
        depth += text.count("[") - text.count("]")
        i += 1
        if depth <= 0:
            return i
    return i


def replace_camera_keys(text: str, section: CameraSection) -> str:
    """``text`` (a TOML document) with the calibration keys of its ``[camera]`` table replaced."""
    lines = text.splitlines()
    start = next((i for i, ln in enumerate(lines) if (m := _HEADER.match(ln)) and m.group(1) == "camera"), None)
    if start is None:
        return text.rstrip("\n") + ("\n\n" if text.strip() else "") + "[camera]\n" + "\n".join(section.lines()) + "\n"
    end = next((i for i in range(start + 1, len(lines)) if _HEADER.match(lines[i])), len(lines))
    body, i = [], start + 1
    while i < end:
        if _key_of(lines[i]) in KEYS:
            i = _value_end(lines, i)
            continue
        body.append(lines[i])
        i += 1
    while body and not body[-1].strip():
        body.pop()
    new = [*lines[: start + 1], *section.lines(), *body, *([""] if end < len(lines) else []), *lines[end:]]
    return "\n".join(new) + "\n"


def write_camera_section(path: str | Path, section: CameraSection, comment: str = "") -> Path:
    """Write ``section`` to ``path``: into its ``[camera]`` table if the file exists, else as a
    new file; atomically, and only once the result reads back with the same values."""
    p = Path(path)
    if p.exists():
        try:
            text = replace_camera_keys(p.read_text(encoding="utf-8"), section)
        except (OSError, UnicodeDecodeError) as exc:
            raise CalibrationFileError(f"configuration file {str(p)!r} cannot be read: {exc}") from exc
    else:
        text = camera_section_text(section, comment)
    back = parse_camera_section(text, str(p))
    same = (
        back.calibration == section.calibration
        and (back.width_px, back.height_px) == (section.width_px, section.height_px)
        and np.array_equal(back.T_base_camera, section.T_base_camera)
    )
    if not same:  # pragma: no cover - a bug of the writer, never silently written
        raise CalibrationFileError(f"the [camera] section written to {str(p)!r} does not read back the same")
    return write_text_atomic(p, text)


def parse_camera_section(text: str, source: str) -> CameraSection:
    """The calibration keys of the ``[camera]`` table of a TOML document."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CalibrationFileError(f"{source} is not valid TOML: {exc}") from exc
    table = doc.get("camera")
    if not isinstance(table, dict):
        raise CalibrationFileError(f"{source} has no [camera] table")
    missing = [k for k in KEYS if k not in table]
    if missing:
        raise CalibrationFileError(f"{source}: [camera] lacks {', '.join(missing)} (written by placebot calibrate)")
    try:
        T = validate_pose(table["T_base_camera"], "[camera] T_base_camera")
    except PoseError as exc:
        raise CalibrationFileError(f"{source}: {exc}") from exc
    return CameraSection(str(table["calibration"]), int(table["width_px"]), int(table["height_px"]), T)


def read_camera_section(path: str | Path) -> CameraSection:
    """The calibration keys of the ``[camera]`` table of the TOML file at ``path``."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise CalibrationFileError(f"configuration file {str(p)!r} does not exist") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise CalibrationFileError(f"configuration file {str(p)!r} cannot be read: {exc}") from exc
    return parse_camera_section(text, f"configuration file {str(p)!r}")


def check_camera_calibration(
    calibration_path: str | Path,
    width_px: int,
    height_px: int,
    T_base_camera: np.ndarray | None,
) -> StereoFile:
    """The stereo calibration file the ``[camera]`` section names, checked against it: the file
    exists and is well formed (else :class:`CalibrationFileError`), was made at the camera's
    image size, and (when ``T_base_camera`` is given) holds the same hand-eye result (else
    :class:`StaleCalibrationError`). Called at start by the daemon and the camera nodes."""
    p = Path(calibration_path)
    if not str(calibration_path):
        raise CalibrationFileError(
            "no stereo calibration is configured ([camera] calibration is empty); run 'placebot calibrate stereo' "
            "and 'placebot calibrate hand-eye', which write it"
        )
    content = read_stereo_yaml(p)
    size = content.calibration.image_size
    if size != (width_px, height_px):
        raise StaleCalibrationError(
            f"the stereo calibration {str(p)!r} was made at {size[0]}x{size[1]} px but the camera is configured "
            f"at {width_px}x{height_px} px ([camera] width_px, height_px); calibrate again in this video mode"
        )
    if T_base_camera is not None:
        he = content.hand_eye
        if he is None:
            raise StaleCalibrationError(
                f"[camera] T_base_camera is from an earlier calibration: the stereo calibration {str(p)!r} "
                f"(made {content.calibrated_at}) has no hand-eye result; rerun 'placebot calibrate hand-eye'"
            )
        if not np.array_equal(np.asarray(T_base_camera, dtype=np.float64), he.T_base_camera):
            raise StaleCalibrationError(
                f"[camera] T_base_camera differs from the hand-eye result in {str(p)!r} (solved {he.solved_at}); "
                "write the [camera] section of that calibration again, or rerun 'placebot calibrate hand-eye'"
            )
    return content
