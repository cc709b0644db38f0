"""The Bumblebee2 node: registers decoded, synthetic interleaved Bayer frames for all four
tiles (and mono) de-interleaved and debayered and checked pixel by pixel, the replay backend
served on the camera keys by the real node process, and a clear exit without a camera."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
from arm_backends import REPO
from service_harness import free_port, session

from drivers.bumblebee2 import registers
from drivers.bumblebee2.images import BAYER_TILES, deinterleave, interleave, pair_images
from drivers.bumblebee2.replay import ReplaySource, record
from drivers.bumblebee2.source import CameraNotFoundError, SourceInfo
from placebot.devices.camera_protocol import CameraKeys, decode_frame

CHANNEL = {"R": 0, "G": 1, "B": 2}
H, W = 48, 64


def scene(seed: int) -> np.ndarray:
    """An RGB image of uniform 8x8 blocks of random colours (H, W, 3) uint8."""
    rng = np.random.default_rng(seed)
    blocks = rng.integers(0, 256, size=(H // 8, W // 8, 3), dtype=np.uint8)
    return np.repeat(np.repeat(blocks, 8, axis=0), 8, axis=1)


def mosaic(rgb: np.ndarray, tile: str) -> np.ndarray:
    """What a sensor with ``tile`` records of ``rgb``: one channel per pixel."""
    out = np.empty(rgb.shape[:2], dtype=np.uint8)
    for dy in (0, 1):
        for dx in (0, 1):
            out[dy::2, dx::2] = rgb[dy::2, dx::2, CHANNEL[tile[2 * dy + dx]]]
    return out


@pytest.mark.parametrize("first", ["right", "left"])
@pytest.mark.parametrize("tile", sorted(BAYER_TILES))
def test_interleaved_bayer_pairs_of_every_tile_pixel_by_pixel(tile, first):
    left_rgb, right_rgb = scene(1), scene(2)
    left_m, right_m = mosaic(left_rgb, tile), mosaic(right_rgb, tile)
    raw = interleave(left_m, right_m, first)
    assert raw.shape == (H, 2 * W)
    even = raw.reshape(-1)[0::2].reshape(H, W)
    assert np.array_equal(even, right_m if first == "right" else left_m)  # even bytes: the first camera
    l_m, r_m = deinterleave(raw, W, H, first)
    assert np.array_equal(l_m, left_m) and np.array_equal(r_m, right_m)
    left, right = pair_images(raw, W, H, tile, first)
    for got, truth, m in ((left, left_rgb, left_m), (right, right_rgb, right_m)):
        assert got.shape == (H, W, 3) and got.dtype == np.uint8
        # every pixel keeps its own sample in the channel its tile measured
        for dy in (0, 1):
            for dx in (0, 1):
                c = CHANNEL[tile[2 * dy + dx]]
                assert np.array_equal(got[dy::2, dx::2, c][1:-1, 1:-1], m[dy::2, dx::2][1:-1, 1:-1])
        # inside a uniform block (two pixels from its edges) the colour is exact
        inner = np.zeros((H, W), bool)
        for y0 in range(0, H, 8):
            for x0 in range(0, W, 8):
                inner[y0 + 2 : y0 + 6, x0 + 2 : x0 + 6] = True
        assert np.array_equal(got[inner], truth[inner])


def test_a_wrong_tile_swaps_the_colours():
    rgb = np.zeros((H, W, 3), np.uint8)
    rgb[..., 0] = 200  # pure red
    m = mosaic(rgb, "RGGB")
    assert tuple(pair_images(interleave(m, m), W, H, "RGGB")[0][10, 10]) == (200, 0, 0)
    assert tuple(pair_images(interleave(m, m), W, H, "BGGR")[0][10, 10]) == (0, 0, 200)


def test_mono_pairs_are_not_debayered():
    left, right = scene(3)[..., 0], scene(4)[..., 1]
    got_l, got_r = pair_images(interleave(left, right, "left"), W, H, None, "left")
    assert np.array_equal(got_l, left) and np.array_equal(got_r, right)


def test_deinterleave_refuses_a_wrong_size():
    with pytest.raises(ValueError, match="an interleaved 64x48 pair has 6144 bytes, got 6142"):
        deinterleave(np.zeros(6142, np.uint8), W, H)
    with pytest.raises(ValueError, match="first must be one of right, left, got 'up'"):
        deinterleave(np.zeros(6144, np.uint8), W, H, "up")


def test_registers():
    assert registers.decode_bayer_tile(0x47524247) == "GRBG"
    assert registers.decode_bayer_tile(0x52474742) == "RGGB"
    assert registers.decode_bayer_tile(0x59595959) is None
    for t in BAYER_TILES:
        assert registers.decode_bayer_tile(registers.encode_bayer_tile(t)) == t
    with pytest.raises(registers.RegisterError, match=r"BAYER_TILE_MAPPING 0x41424344 \('ABCD'\) is not a Bayer tile"):
        registers.decode_bayer_tile(0x41424344)
    s = registers.decode_sensor_info(0x0000000C)
    assert (s.color, s.width, s.height, s.coding) == (True, 1024, 768, "RAW16")
    s = registers.decode_sensor_info(0x1230000F)
    assert (s.color, s.width, s.height, s.coding) == (False, 1280, 960, "MONO16")
    with pytest.raises(registers.RegisterError, match="sensor code 0x3 is not a Bumblebee2 sensor"):
        registers.decode_sensor_info(0x3)
    assert registers.image_data_format("right") == 0x80000001 and registers.image_data_format("left") == 0x80000000


def make_recording(path: Path, tile: str | None = "GRBG", first: str = "right", n: int = 3) -> list[np.ndarray]:
    scenes = [scene(10 + i) for i in range(n)]
    frames = []
    for s in scenes:
        m = mosaic(s, tile) if tile else s[..., 1]
        frames.append(interleave(m, m[:, ::-1].copy(), first))
    record(
        path, np.stack(frames), SourceInfo("00b09d0100abcdef", "Bumblebee2 BB2-08S2C", "11259375", W, H, tile, first)
    )
    return frames


def test_the_replay_source(tmp_path):
    frames = make_recording(tmp_path / "rec.npz")
    src = ReplaySource(tmp_path / "rec.npz", rate_hz=100.0)
    info = src.open()
    assert (info.width, info.height, info.tile, info.first, info.guid) == (W, H, "GRBG", "right", "00b09d0100abcdef")
    got = [src.grab(1.0).data for _ in range(4)]
    assert all(np.array_equal(g, f) for g, f in zip(got, frames + frames[:1]))  # in a loop
    src.close()
    with pytest.raises(CameraNotFoundError, match="replay file '.*none.npz' does not exist"):
        ReplaySource(tmp_path / "none.npz").open()


def node_config(tmp: Path, port: int, prefix: str, table: str) -> Path:
    cfg = tmp / "placebot.toml"
    cfg.write_text(f'[zenoh]\nlisten = ["tcp/127.0.0.1:{port}"]\nprefix = "{prefix}"\n[bumblebee2]\n{table}\n')
    return cfg


def run_node(cfg: Path, log: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    argv = [sys.executable, "-m", "drivers.bumblebee2", "--config", str(cfg)]
    with open(log, "w") as out:  # the child holds its own descriptor
        return subprocess.Popen(argv, cwd=REPO, env=env, stdout=out, stderr=subprocess.STDOUT)


@pytest.mark.slow
def test_the_node_serves_replayed_frames_on_the_camera_keys(tmp_path):
    frames = make_recording(tmp_path / "rec.npz")
    port, prefix = free_port(), f"bb2-{os.getpid()}"
    cfg = node_config(
        tmp_path, port, prefix, f'source = "replay"\nreplay_path = "{tmp_path / "rec.npz"}"\nstream_rate_hz = 5'
    )
    sess = session(listen=[f"tcp/127.0.0.1:{port}"])
    keys = CameraKeys(prefix=prefix)
    published = []
    sub = sess.declare_subscriber(keys.stereo, lambda s: published.append(s.payload.to_bytes()))
    proc = run_node(cfg, tmp_path / "node.log")
    try:
        deadline = time.monotonic() + 120  # imports take 15 s at the load this shared machine sees
        while not [r for r in sess.liveliness().get(keys.alive, timeout=1.0) if r.ok is not None]:
            assert proc.poll() is None and time.monotonic() < deadline, (tmp_path / "node.log").read_text()
            time.sleep(0.1)
        replies = list(sess.get(keys.capture, timeout=10.0))
        assert len(replies) == 1 and replies[0].ok is not None
        frame = decode_frame(replies[0].ok.payload.to_bytes())
        assert frame.rectified is False and frame.left.shape == (H, W, 3)
        truth = [pair_images(f, W, H, "GRBG", "right") for f in frames]
        assert any(np.array_equal(frame.left, lt) and np.array_equal(frame.right, rt) for lt, rt in truth)
        assert frame.intrinsics.baseline_m == 0.12
        time.sleep(1.0)
        assert len(published) >= 2
        seqs = [decode_frame(p).seq for p in published]
        assert seqs == sorted(seqs)
        proc.terminate()
        assert proc.wait(timeout=30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
        sub.undeclare()
        sess.close()
    out = (tmp_path / "node.log").read_text()
    assert "shutting down (SIGTERM)" in out and "Bumblebee2 node stopped" in out, out


def test_without_a_camera_the_node_exits_3_and_placebot_still_imports(tmp_path):
    cfg = node_config(tmp_path, free_port(), "nocam", 'source = "dc1394"')
    r = subprocess.run(
        [sys.executable, "-m", "drivers.bumblebee2", "--config", str(cfg)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 3, r.stderr
    assert r.stderr.splitlines()[-1].startswith("error: no IEEE-1394 camera found"), r.stderr
    r = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys, placebot, drivers.bumblebee2.node; print('ctypes' in sys.modules and any('dc1394' in m for m in sys.modules))",
        ],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0 and r.stdout.strip() == "False", r.stderr


def test_bad_configuration_exits_2(tmp_path):
    cfg = node_config(tmp_path, free_port(), "badcam", 'source = "replay"')
    r = subprocess.run(
        [sys.executable, "-m", "drivers.bumblebee2", "--config", str(cfg)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert (
        r.returncode == 2
        and r.stderr == "error: [bumblebee2] source = 'replay' needs replay_path, the recording to play\n"
    )
    cfg = node_config(tmp_path, free_port(), "badcam", "colour = true")
    r = subprocess.run(
        [sys.executable, "-m", "drivers.bumblebee2", "--config", str(cfg)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert (
        r.returncode == 2
        and "[bumblebee2] colour: Extra inputs are not permitted; valid keys: camera, source" in r.stderr
    )


def test_opencv_agrees_with_the_tile_names():
    """The conversion codes are OpenCV's explicit tile names (not its shifted legacy ones)."""
    assert BAYER_TILES["RGGB"] == cv2.COLOR_BayerRGGB2RGB and BAYER_TILES["GRBG"] == cv2.COLOR_BayerGRBG2RGB
