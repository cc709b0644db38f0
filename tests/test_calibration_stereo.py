"""Board detection, view rejection and stereo calibration on rendered views with known truth."""

from __future__ import annotations

import numpy as np
import pytest

from calibration.synthetic import BoardRenderer, PinholeCamera, random_board_poses
from placebot.calibration.board import BoardSpec, board_from_dict
from placebot.calibration.detection import BoardDetector
from placebot.calibration.errors import BoardError, DegenerateInputError
from placebot.calibration.stereo_views import StereoPair, stereo_from_pairs
from placebot.calibration.views import ViewFilter

K = np.array([[493.0, 0.0, 324.0], [0.0, 493.0, 244.0], [0.0, 0.0, 1.0]])
D = np.array([-0.04, 0.01, 0.0, 0.0, 0.0])
LEFT = PinholeCamera(K, D, (648, 488))
RIGHT = PinholeCamera(K, D, (648, 488))
T_RIGHT_LEFT = np.eye(4)
T_RIGHT_LEFT[0, 3] = -0.12
BOARD = BoardSpec()


def render_pairs(board: BoardSpec, count: int, seed: int, **kw: float) -> list[StereoPair]:
    renderer = BoardRenderer(board)
    pairs = []
    for i, T in enumerate(random_board_poses(LEFT, board, count, seed, distance_m=(0.45, 0.8))):
        left = renderer.render(LEFT, T, supersample=2, seed=2 * i, **kw)
        right = renderer.render(RIGHT, T_RIGHT_LEFT @ T, supersample=2, seed=2 * i + 1, **kw)
        pairs.append(StereoPair(f"view-{i:02d}", left, right))
    return pairs


@pytest.fixture(scope="module")
def pairs() -> list[StereoPair]:
    return render_pairs(BOARD, 10, seed=0, noise_std=1.0)


def test_charuco_corners_are_found_where_they_project(pairs: list[StereoPair]) -> None:
    import cv2

    T = random_board_poses(LEFT, BOARD, 1, seed=0, distance_m=(0.45, 0.8))[0]
    det = BoardDetector(BOARD).detect(pairs[0].left)
    assert det.count == BOARD.num_corners
    uv, _ = cv2.projectPoints(det.object_points, cv2.Rodrigues(T[:3, :3])[0], T[:3, 3], K, D)
    assert np.abs(uv.reshape(-1, 2) - det.image_points).max() < 0.5


def test_chessboard_fallback_finds_every_corner() -> None:
    board = BoardSpec(kind="chessboard", squares_x=8, squares_y=6)
    T = random_board_poses(LEFT, board, 1, seed=1)[0]
    det = BoardDetector(board).detect(BoardRenderer(board).render(LEFT, T, supersample=2))
    assert det.count == board.num_corners
    assert np.array_equal(det.ids, np.arange(board.num_corners))


def test_stereo_calibration_recovers_the_truth(pairs: list[StereoPair]) -> None:
    run = stereo_from_pairs(pairs, BOARD)
    cal = run.calibration
    assert run.kept == len(pairs)
    assert cal.rms_px < 0.3
    assert abs(cal.baseline_m - 0.12) < 0.5e-3
    assert abs(cal.left.K[0, 0] / 493.0 - 1) < 0.005 and abs(cal.right.K[1, 1] / 493.0 - 1) < 0.005
    assert np.allclose(cal.left.D[:2], D[:2], atol=0.01)
    # rectified: the right camera's projection carries the baseline, Q turns disparity into depth
    assert abs(-cal.P2[0, 3] / cal.P2[0, 0] - cal.baseline_m) < 1e-9
    assert run.coverage.shape == (488, 2 * 648, 3)


def test_views_are_rejected_with_their_reason(pairs: list[StereoPair]) -> None:
    blurred = render_pairs(BOARD, 1, seed=5, blur_sigma_px=1.4, noise_std=1.0)[0]
    blank = StereoPair("blank", np.full((488, 648), 110, np.uint8), np.full((488, 648), 110, np.uint8))
    views = [
        *pairs[:4],
        StereoPair("again", pairs[0].left, pairs[0].right),
        StereoPair("blurred", blurred.left, blurred.right),
        blank,
    ]
    run = stereo_from_pairs(views, BOARD)
    reasons = {v.name: v.reason for v in run.verdicts if not v.kept}
    assert set(reasons) == {"again", "blurred", "blank"}
    assert reasons["again"] == "near-duplicate pose of view 'view-00' (corners within 4 px)"
    assert reasons["blurred"].startswith("blur: sharpness ") and reasons["blurred"].endswith(
        " below 0.15 (Laplacian variance / contrast)"
    )
    assert reasons["blank"] == "too few corners: 0 found, at least 8 needed"


def test_degenerate_views_say_what_to_do(pairs: list[StereoPair]) -> None:
    blank = np.full((488, 648), 110, np.uint8)
    with pytest.raises(DegenerateInputError) as exc:
        stereo_from_pairs([StereoPair(f"b{i}", blank, blank) for i in range(3)], BOARD)
    assert str(exc.value) == (
        "the board was never seen in any of the 3 views; check that the board definition (charuco, 7x5 squares "
        "of 40 mm, DICT_4X4_50) matches the printed board, that it is lit and in view of both cameras"
    )
    small = StereoPair("small", pairs[1].left[:480, :640], pairs[1].right[:480, :640])
    with pytest.raises(DegenerateInputError) as exc:
        stereo_from_pairs([pairs[0], pairs[2], small], BOARD)
    assert str(exc.value) == (
        "inconsistent image sizes: most views are 648x488 px but 'small (left)' (640x480), 'small (right)' "
        "(640x480) differ; every view must come from the same camera in the same video mode"
    )
    strict = ViewFilter(min_corners=30)
    with pytest.raises(DegenerateInputError) as exc:
        stereo_from_pairs(pairs[:2], BOARD, strict)
    assert str(exc.value) == (
        "all 2 views were rejected ('view-00': too few corners: 24 found, at least 30 needed; "
        "'view-01': too few corners: 24 found, at least 30 needed)"
    )


def test_board_definition_errors_name_the_key() -> None:
    with pytest.raises(BoardError) as exc:
        board_from_dict({"dictionary": "DICT_9X9"})
    assert "unknown dictionary 'DICT_9X9'; choose one of 'DICT_4X4_50'" in str(exc.value)
    with pytest.raises(BoardError) as exc:
        board_from_dict({"squares": 5})
    assert str(exc.value) == "[calibration.board].squares: Extra inputs are not permitted"
