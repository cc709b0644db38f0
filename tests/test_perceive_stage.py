"""The daemon places what it sees: a request with ``"perceive": true`` (or an area whose
``pose_source`` is ``"camera"``) captures a frame through the Zenoh camera client, locates the
area, and ranks in the perceived pose; every failure is ``perception_failed`` with its reason,
before anything is ranked, planned or moved. The camera node here is a stand-in on loopback
(the frames it sends are rendered by the simulated Bumblebee2, or corrupt, or raw)."""

import json
import time

import jsonschema
import numpy as np
import pytest
from service_harness import free_port, session

from placebot.devices.camera import StereoFrame, StereoIntrinsics
from placebot.devices.camera_protocol import encode_stereo_frame
from placebot.devices.zenoh_camera import ZenohCamera
from placebot.features import FEATURE_VERSION
from placebot.geometry.transforms import make_pose, rot_z
from placebot.learning.model import load_model
from placebot.perception.config import camera_config
from placebot.service.config import SHIPPED_MODEL, DaemonConfig, config_from_dict
from placebot.service.errors import RequestError
from placebot.service.pair_cache import PairCache
from placebot.service.pipeline import PlacePipeline
from placebot.service.protocol import parse_place_request
from placebot.service.schemas import PLACE_REPLY_SCHEMA
from placebot.service.stages.perceive import PerceptionSetup
from placebot.shapes.registry import get_shape
from sim_backend.camera_scene import still_scene

CAM = camera_config({})


@pytest.fixture(scope="module")
def model():
    return load_model(SHIPPED_MODEL, FEATURE_VERSION)


@pytest.fixture
def sessions():
    port = free_port()
    a = session(listen=[f"tcp/127.0.0.1:{port}"])
    b = session(connect=[f"tcp/127.0.0.1:{port}"])
    time.sleep(0.3)
    yield a, b
    b.close()
    a.close()


def stand_in(sess, prefix, payload: bytes):
    def answer(query):
        try:
            query.reply(f"{prefix}/camera/capture", payload)
        finally:
            query.drop()

    q = sess.declare_queryable(f"{prefix}/camera/capture", answer)
    time.sleep(0.3)
    return q


def pipeline_for(model, sess, prefix, cfg=None, timeout_s=3.0):
    cfg = cfg or DaemonConfig()
    cam_cfg = CAM.model_copy(update={"capture_timeout_s": timeout_s})
    setup = PerceptionSetup(
        ZenohCamera(sess, prefix=prefix), cam_cfg, cfg.perception.model_copy(update={"fit_parameters": False})
    )
    return PlacePipeline(cfg, PairCache(model, 0, 8), perception=setup)


def serve(p, **fields):
    req = parse_place_request(json.dumps({"request_id": "r", **fields}).encode(), p.limits)
    p.admit(req)
    return p.run(req, time.perf_counter())


def failure(p, **fields) -> RequestError:
    with pytest.raises(RequestError) as e:
        serve(p, **fields)
    assert e.value.code == "perception_failed"
    assert e.value.timings_s["rank_s"] is None  # nothing after perception ran: nothing was ranked or moved
    return e.value


def test_perceive_and_a_given_pose_exclude_each_other(model):
    p = PlacePipeline(DaemonConfig(), PairCache(model, 0, 8))
    with pytest.raises(RequestError, match="perceive and T_base_area exclude each other"):
        parse_place_request(
            json.dumps(
                {"object": "plate", "area": "rack-1", "perceive": True, "T_base_area": np.eye(4).tolist()}
            ).encode(),
            p.limits,
        )


def test_no_camera_configured(model):
    p = PlacePipeline(DaemonConfig(), PairCache(model, 0, 8))
    e = failure(p, object="plate", area="rack-1", perceive=True, verify=False)
    assert e.message.startswith("no_camera: area 'rack-1' is to be perceived but no camera is configured")


def test_a_camera_that_does_not_answer(model, sessions):
    p = pipeline_for(model, sessions[1], "silent", timeout_s=1.0)
    e = failure(p, object="plate", area="rack-1", perceive=True, verify=False)
    assert e.message.startswith("no_frame: no frame from silent/camera/capture within 1 s")


def test_a_corrupt_frame_and_a_raw_frame_without_calibration(model, sessions):
    q = stand_in(sessions[0], "junk", b"\x00\x00\x00\x08not json" + bytes(10))
    p = pipeline_for(model, sessions[1], "junk")
    assert failure(p, object="plate", area="rack-1", perceive=True).message.startswith(
        "no_frame: camera frame header is not JSON"
    )
    q.undeclare()
    img = np.zeros((24, 32), np.uint8)
    raw = StereoFrame(0.0, img, img, rectified=False, intrinsics=small_intrinsics())
    q = stand_in(sessions[0], "raw", encode_stereo_frame(raw))
    cfg = config_from_dict(
        {"areas": {"rack-1": {"shape": "rack-1", "position_m": [0.5, 0, 0], "pose_source": "camera"}}}
    )
    p = pipeline_for(model, sessions[1], "raw", cfg)
    e = failure(p, object="plate", area="rack-1", verify=False)  # pose_source camera: perceived unasked
    assert e.message.startswith("no_calibration: the camera sent raw (unrectified) images")
    q.undeclare()


def small_intrinsics():
    return StereoIntrinsics(fx=20.0, fy=20.0, cx=15.5, cy=11.5, baseline_m=0.12)


def rendered(items):
    scene = still_scene(items)
    try:
        return encode_stereo_frame(scene.render(CAM).frame)
    finally:
        scene.close()


@pytest.mark.slow
def test_the_daemon_ranks_in_the_perceived_pose_and_an_empty_table_is_no_area(model, sessions):
    T_true = make_pose(rot_z(np.radians(-5.0)), [0.53, 0.02, 0.0])
    q = stand_in(sessions[0], "seen", rendered([("rack", get_shape("rack-1", "area"), T_true)]))
    p = pipeline_for(model, sessions[1], "seen", timeout_s=10.0)
    reply = serve(p, object="plate", area="rack-1", perceive=True, verify=False, top_k=2)
    jsonschema.validate(reply, PLACE_REPLY_SCHEMA)
    T = np.asarray(reply["T_base_area"])
    assert np.linalg.norm(T[:3, 3] - T_true[:3, 3]) < 0.01
    per = reply["perception"]
    assert per["model"] == "rack-1" and per["area"] == "rack-1" and per["moved_m"] > 0.02
    assert np.allclose(per["T_base_area"], T, atol=1e-5) and per["timings_s"]["perceive_s"] > 0
    assert reply["chosen"]["T_base_object"] == (T @ np.asarray(reply["chosen"]["T_area_object"])).tolist()
    q.undeclare()
    q = stand_in(sessions[0], "empty", rendered([]))
    p = pipeline_for(model, sessions[1], "empty", timeout_s=10.0)
    e = failure(p, object="plate", area="rack-1", perceive=True)
    assert e.message.startswith("no_segment: no area: nothing stands on the table within 0.1 m of 'rack-1'")
    q.undeclare()
