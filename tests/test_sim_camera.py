"""The simulated Bumblebee2 (sim_backend/stereo_camera.py, camera_node.py): the camera's
geometry, rendering that OpenCV's stereo matcher can match, the same bytes for the same seed,
and the camera keys served by ``placebot sim``."""

import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
from service_harness import free_port, session

from placebot.devices.camera_protocol import CameraKeys, decode_capture_error, decode_frame
from placebot.perception.config import camera_config, look_at
from placebot.perception.errors import PerceptionConfigError
from sim_backend.camera_truth import decode_truth
from sim_backend.config import SimSetup, setup_from_dict
from sim_backend.errors import SimConfigError
from sim_backend.node import build_cell
from sim_backend.solid_texture import albedo
from sim_backend.stereo_camera import render_stereo, whiten

REPO = Path(__file__).resolve().parents[1]
SMALL = {"width_px": 324, "height_px": 244}


@pytest.fixture(scope="module")
def cell():
    c = build_cell(SimSetup().with_changes(area="flat", object="mug"))
    whiten(c.client_id)
    yield c
    c.close()


def test_the_camera_geometry_is_the_bumblebee2s():
    c = camera_config({})
    assert (c.width_px, c.height_px, c.baseline_m) == (648, 488, 0.12)
    assert c.fx_px == pytest.approx(324 / np.tan(np.radians(33.0)))  # 498.9 px at 648 wide
    assert camera_config({"width_px": 1032, "height_px": 776}).fx_px == pytest.approx(516 / np.tan(np.radians(33)))
    T = c.pose()
    assert np.allclose(T[:3, 3], c.position_m)
    axis = np.asarray(c.look_at_m) - T[:3, 3]
    assert np.allclose(T[:3, 2], axis / np.linalg.norm(axis))
    assert abs(T[2, 0]) < 1e-12  # image rows level
    T2 = camera_config({"T_base_camera": T.tolist()}).pose()
    assert np.allclose(T2, T)


def test_bad_camera_configuration_names_the_key():
    with pytest.raises(PerceptionConfigError, match=r"camera\.baseline_m: Input should be greater than 0"):
        camera_config({"baseline_m": 0})
    with pytest.raises(PerceptionConfigError, match=r"camera\.lens: Extra inputs are not permitted"):
        camera_config({"lens": "3.8mm"})
    with pytest.raises(PerceptionConfigError, match="must not be straight above or below"):
        look_at(np.zeros(3), np.array([0.0, 0.0, -1.0]))
    with pytest.raises(SimConfigError, match=r"camera\.sim\.seed: Input should be greater than or equal to 0"):
        setup_from_dict({"camera": {"sim": {"seed": -1}}})


def test_the_texture_is_solid_and_seeded():
    p = np.random.default_rng(0).random((1000, 3))
    a = albedo(p, 3)
    assert np.array_equal(a, albedo(p, 3)) and not np.array_equal(a, albedo(p, 4))
    assert 0.08 <= a.min() and a.max() <= 0.92 and a.std() > 0.15


def test_a_rendered_pair_matches_with_subpixel_disparity(cell):
    cfg = camera_config(SMALL)
    cap = render_stereo(cell.client_id, cfg, 0.0, 5)
    again = render_stereo(cell.client_id, cfg, 0.0, 5)
    other = render_stereo(cell.client_id, cfg, 0.0, 6)
    assert np.array_equal(cap.frame.left, again.frame.left) and np.array_equal(cap.frame.right, again.frame.right)
    assert not np.array_equal(cap.frame.left, other.frame.left)  # the noise of another frame
    k = cap.frame.intrinsics
    assert cap.frame.left.shape == (244, 324) and k.fx == pytest.approx(cfg.fx_px) and k.baseline_m == 0.12
    sgbm = cv2.StereoSGBM_create(0, 64, 5, P1=200, P2=800, uniquenessRatio=5, speckleWindowSize=50, speckleRange=2)
    d = sgbm.compute(cap.frame.left, cap.frame.right).astype(np.float32) / 16.0
    table = cap.uid == 0
    truth = k.fx * k.baseline_m / cap.depth_m
    ok = table & (d > 0)
    assert ok.sum() > 0.8 * table.sum()
    err = d[ok] - truth[ok]
    assert abs(np.median(err)) < 0.1 and np.median(np.abs(err)) < 0.3


@pytest.mark.slow
def test_placebot_sim_serves_the_camera_keys(tmp_path):
    port = free_port()
    cfg = tmp_path / "cell.toml"
    cfg.write_text(
        f'[zenoh]\nlisten = ["tcp/127.0.0.1:{port}"]\nprefix = "camtest"\n[sim]\narea = "flat"\nobject = "mug"\n'
        "[camera]\nwidth_px = 324\nheight_px = 244\n[camera.sim]\nstream_rate_hz = 2.0\nseed = 7\n"
    )
    k = CameraKeys(prefix="camtest")
    with session(listen=[f"tcp/127.0.0.1:{port}"]) as s:
        stream: list[bytes] = []
        sub = s.declare_subscriber(k.stereo, lambda sample: stream.append(sample.payload.to_bytes()))
        r = list(s.get(k.sim_ground_truth, timeout=1.0))
        argv = [sys.executable, "-m", "placebot.cli.main", "sim", "--config", str(cfg)]
        proc = subprocess.Popen(argv, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and not [x for x in s.liveliness().get(k.alive, timeout=1.0) if x.ok]:
                time.sleep(0.2)
            r = list(s.get(k.sim_ground_truth, timeout=5.0))
            assert decode_capture_error(r[0].err.payload.to_bytes()) == "fault: no frame has been rendered yet"
            t_ask = time.monotonic()
            rep = list(s.get(k.capture, timeout=60.0))
            frame = decode_frame(rep[0].ok.payload.to_bytes())
            assert frame.left.shape == (244, 324) and frame.rectified and frame.intrinsics.baseline_m == 0.12
            truth = decode_truth(list(s.get(k.sim_ground_truth, timeout=5.0))[0].ok.payload.to_bytes())
            assert truth.header["seq"] >= frame.seq and truth.header["area"] == "flat"
            assert truth.mask("area").sum() > 500 and truth.depth_m.shape == (244, 324)
            assert np.allclose(truth.pose("T_base_camera"), camera_config(SMALL).pose())
            while time.monotonic() < t_ask + 60 and not stream:
                time.sleep(0.1)
            assert stream and decode_frame(stream[0]).left.shape == (244, 324)
        finally:
            proc.terminate()
            assert proc.wait(30) == 0
            sub.undeclare()
