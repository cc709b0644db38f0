"""The Zenoh camera client (placebot.devices.zenoh_camera) against camera nodes on loopback:
a stand-in node that sends good, corrupt, truncated or refused frames (the node side is a
double; the client is real), and the simulated Bumblebee2 of ``placebot sim``: a rack moved
5 cm is located through it, and a camera that stops answering mid-request is a clear error."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from service_harness import free_port, session

from placebot.devices.camera import StereoFrame, StereoIntrinsics
from placebot.devices.camera_protocol import encode_capture_error, encode_stereo_frame
from placebot.devices.errors import CameraError, CameraProtocolError
from placebot.devices.registry import device_types, make_device
from placebot.devices.zenoh_camera import ZenohCamera
from placebot.geometry.transforms import make_pose
from placebot.perception.config import PerceptionConfig, camera_config
from placebot.perception.errors import PerceptionError
from placebot.perception.locate import capture, locate_area

REPO = Path(__file__).resolve().parents[1]
K = StereoIntrinsics(fx=50.0, fy=50.0, cx=3.5, cy=2.5, baseline_m=0.12)


@pytest.fixture
def pair():
    port = free_port()
    a = session(listen=[f"tcp/127.0.0.1:{port}"])
    b = session(connect=[f"tcp/127.0.0.1:{port}"])
    time.sleep(0.3)
    yield a, b
    b.close()
    a.close()


def node(sess, prefix, reply):
    """A stand-in camera node whose capture queryable answers with ``reply(query)``."""

    def answer(query):
        try:
            reply(query)
        finally:
            query.drop()

    q = sess.declare_queryable(f"{prefix}/camera/capture", answer)
    time.sleep(0.3)  # the declaration reaches the other session
    return q


def frame_bytes(seq=4):
    img = np.arange(48, dtype=np.uint8).reshape(6, 8)
    return encode_stereo_frame(StereoFrame(1.0, img, img[::-1].copy(), seq=seq, intrinsics=K))


def test_the_zenoh_camera_is_registered(pair):
    assert "zenoh" in device_types("camera")
    cam = make_device("camera", "zenoh", session=pair[1], prefix="p", node="cam")
    assert isinstance(cam, ZenohCamera) and cam.keys.capture == "p/cam/capture"


def test_a_frame_arrives_whole(pair):
    q = node(pair[0], "good", lambda query: query.reply("good/camera/capture", frame_bytes()))
    f = ZenohCamera(pair[1], prefix="good").capture(5.0)
    assert f.seq == 4 and f.left.shape == (6, 8) and f.intrinsics == K and f.rectified
    q.undeclare()


@pytest.mark.parametrize(
    "payload,message",
    [
        (lambda: frame_bytes()[:-3], r"^camera frame is truncated: \d+ bytes, its header says \d+"),
        (lambda: b"\x00\x00\x00\x05{oops" + bytes(96), "^camera frame header is not JSON"),
        (lambda: b"\x01", "^camera frame is truncated: 1 bytes, shorter than its 4-byte header length"),
    ],
)
def test_corrupt_and_truncated_payloads_are_clear_errors(pair, payload, message):
    q = node(pair[0], "bad", lambda query: query.reply("bad/camera/capture", payload()))
    with pytest.raises(CameraProtocolError, match=message):
        ZenohCamera(pair[1], prefix="bad").capture(5.0)
    q.undeclare()


def test_a_refusal_and_no_camera(pair):
    q = node(pair[0], "busy", lambda query: query.reply_err(encode_capture_error("busy", "one at a time")))
    with pytest.raises(CameraError, match="refused the capture: busy: one at a time"):
        ZenohCamera(pair[1], prefix="busy").capture(5.0)
    q.undeclare()
    with pytest.raises(
        CameraError, match=r"no frame from none/camera/capture within 0.5 s \(the camera node is not alive"
    ):
        ZenohCamera(pair[1], prefix="none").capture(0.5)
    with pytest.raises(PerceptionError) as e:
        capture(ZenohCamera(pair[1], prefix="none"), 0.5)
    assert e.value.reason == "no_frame"
    with pytest.raises(CameraError, match="capture timeout_s must be a positive number of seconds, got nan"):
        ZenohCamera(pair[1]).capture(float("nan"))


@pytest.mark.slow
def test_a_moved_rack_through_the_simulated_camera_and_a_camera_that_stops(tmp_path):
    port = free_port()
    cfg = tmp_path / "cell.toml"
    cfg.write_text(
        f'[zenoh]\nlisten = ["tcp/127.0.0.1:{port}"]\nprefix = "seen"\n[sim]\narea = "rack-1"\nobject = "plate"\n'
        '[areas.rack-1]\nshape = "rack-1"\nposition_m = [0.55, 0.0, 0.0]\nrpy_deg = [0.0, 0.0, 0.0]\n'
    )
    with session(listen=[f"tcp/127.0.0.1:{port}"]) as s:
        argv = [sys.executable, "-m", "placebot.cli.main", "sim", "--config", str(cfg)]
        log = open(tmp_path / "sim.log", "w")
        proc = subprocess.Popen(argv, cwd=REPO, stdout=log, stderr=subprocess.STDOUT)
        try:
            cam = ZenohCamera(s, prefix="seen")
            deadline = time.monotonic() + 90
            while time.monotonic() < deadline and not cam.alive():
                time.sleep(0.2)
            frame = capture(cam, 300.0)  # the first frame starts the renderer (slow on a loaded machine)
            located = locate_area(
                frame,
                "rack-1",
                make_pose(None, [0.5, 0.0, 0.0]),
                camera_config({}),
                PerceptionConfig(fit_parameters=False),
            )
            assert np.linalg.norm(located.T_base_area[:3, 3] - [0.55, 0.0, 0.0]) < 0.01
            assert located.to_json()["model"] == "rack-1"
            os.kill(proc.pid, signal.SIGSTOP)  # the camera stops answering
            t0 = time.monotonic()
            with pytest.raises(PerceptionError, match=r"no frame from seen/camera/capture within 2 s") as e:
                capture(cam, 2.0)
            assert e.value.reason == "no_frame" and time.monotonic() - t0 < 6.0
            os.kill(proc.pid, signal.SIGCONT)
        finally:
            os.kill(proc.pid, signal.SIGCONT)
            proc.terminate()
            rc = proc.wait(30)
            log.close()
            assert rc == 0, (tmp_path / "sim.log").read_text()[-3000:]
