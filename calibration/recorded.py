"""Recorded views on disk, as ``placebot calibrate`` reads and writes them: in one folder, for each
view NAME, ``NAME_left.png`` and ``NAME_right.png`` (8-bit grey or colour), and for hand-eye
``NAME.json`` with the arm's joints ``q_rad`` (6) when the image was taken (or the tool's pose
``T_base_tool``, 4x4, when the joints are not known)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from placebot.calibration.errors import CalibrationFileError
from placebot.calibration.stereo_views import StereoPair
from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import validate_pose
from placebot.io.atomic import write_bytes_atomic, write_json_atomic
from placebot.motion.errors import JointError
from placebot.motion.robot_model import RobotModel


@dataclass(frozen=True, eq=False)
class PoseView:
    """A view with the tool's pose ``T_base_tool`` [m] (and the joints ``q_rad``, when known)."""

    pair: StereoPair
    T_base_tool: np.ndarray
    q_rad: np.ndarray | None = None


def _read_png(path: Path) -> np.ndarray:
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise CalibrationFileError(f"cannot read the image {str(path)!r} (a PNG or another 8-bit image OpenCV reads)")
    if img.dtype != np.uint8:
        raise CalibrationFileError(f"the image {str(path)!r} is {img.dtype}; 8-bit images are accepted")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB) if img.ndim == 3 else img


def read_pairs(folder: str | Path) -> list[StereoPair]:
    """Every ``NAME_left.png`` / ``NAME_right.png`` pair of ``folder``, by name."""
    d = Path(folder)
    if not d.is_dir():
        raise CalibrationFileError(f"the views folder {str(d)!r} does not exist")
    lefts = sorted(d.glob("*_left.png"))
    if not lefts:
        raise CalibrationFileError(
            f"the views folder {str(d)!r} has no NAME_left.png / NAME_right.png pairs; record views first"
        )
    pairs = []
    for left in lefts:
        name = left.name.removesuffix("_left.png")
        right = d / f"{name}_right.png"
        if not right.exists():
            raise CalibrationFileError(f"view {name!r} has {left.name} but no {right.name} in {str(d)!r}")
        pairs.append(StereoPair(name, _read_png(left), _read_png(right)))
    return pairs


def read_pose_views(folder: str | Path, robot: RobotModel, frame: str = "tcp") -> list[PoseView]:
    """The recorded pairs of ``folder`` with each one's ``NAME.json`` (joints or tool pose)."""
    d = Path(folder)
    out = []
    for pair in read_pairs(d):
        path = d / f"{pair.name}.json"
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError as exc:
            raise CalibrationFileError(
                f"view {pair.name!r} has no {path.name} in {str(d)!r}; hand-eye needs the arm's q_rad or T_base_tool "
                "at each view"
            ) from exc
        except (OSError, ValueError) as exc:
            raise CalibrationFileError(f"{str(path)!r} is not readable JSON: {exc}") from exc
        if not isinstance(doc, dict) or not ("q_rad" in doc or "T_base_tool" in doc):
            raise CalibrationFileError(f"{str(path)!r} must be a JSON object with 'q_rad' (6 joints) or 'T_base_tool'")
        try:
            if "q_rad" in doc:
                q = robot.check_joints(doc["q_rad"], f"{path.name} q_rad")
                out.append(PoseView(pair, robot.fk(q, frame), q))
            else:
                out.append(PoseView(pair, validate_pose(doc["T_base_tool"], f"{path.name} T_base_tool")))
        except (PoseError, JointError, ValueError) as exc:
            raise CalibrationFileError(str(exc)) from exc
    return out


def _png(img: np.ndarray) -> bytes:
    ok, buf = cv2.imencode(".png", cv2.cvtColor(img, cv2.COLOR_RGB2BGR) if img.ndim == 3 else img)
    if not ok:  # pragma: no cover - OpenCV always encodes uint8 images
        raise CalibrationFileError("OpenCV could not encode an image as PNG")
    return buf.tobytes()


def write_view(folder: str | Path, view: PoseView) -> None:
    """Record one view (its pair, and its joints and tool pose) in ``folder``, atomically."""
    d = Path(folder)
    d.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(d / f"{view.pair.name}_left.png", _png(view.pair.left))
    write_bytes_atomic(d / f"{view.pair.name}_right.png", _png(view.pair.right))
    doc: dict = {"T_base_tool": view.T_base_tool.tolist()}
    if view.q_rad is not None:
        doc = {"q_rad": [float(x) for x in view.q_rad], **doc}
    write_json_atomic(d / f"{view.pair.name}.json", doc)
