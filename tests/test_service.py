"""The daemon's parts in one process: the TOML configuration, the ranking library and its
cache, the queue and worker over the real pipeline, planners, and ``placebot serve`` errors."""

import dataclasses
import itertools
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from placebot.cli.main import main
from placebot.features import FEATURE_VERSION
from placebot.learning.errors import LearningError
from placebot.learning.model import load_model
from placebot.ranking import score_candidates, verify_placements
from placebot.service.config import SHIPPED_MODEL, DaemonConfig, config_from_dict, load_config
from placebot.service.errors import RequestError, ServiceConfigError
from placebot.service.job import Job
from placebot.service.pair_cache import PairCache
from placebot.service.pipeline import PlacePipeline
from placebot.service.planner import GripperStep, PlaceMotion
from placebot.service.planner_registry import make_planner, planner_names, register_planner
from placebot.service.protocol import parse_place_request
from placebot.service.worker import Worker
from placebot.shapes.registry import AREA_NAMES, get_shape

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def model():
    return load_model(SHIPPED_MODEL, FEATURE_VERSION)


# --- configuration ---------------------------------------------------------------------------
def test_the_shipped_file_is_the_defaults():
    shipped, default = load_config(ROOT / "config" / "placebot.toml"), DaemonConfig()
    for section in ("zenoh", "service", "ranking", "verify", "arm", "planning", "client"):
        assert getattr(shipped, section) == getattr(default, section), section
    assert shipped.area_names == default.area_names == AREA_NAMES
    for a, b in zip(shipped.areas, default.areas):
        assert a.shape == b.shape and np.array_equal(a.T_base_area, b.T_base_area)
    z = default.zenoh
    assert z.listen == ("tcp/127.0.0.1:7447",) and not z.multicast_scouting and z.prefix == "placebot"
    assert default.arm.driver == "none" and default.planning.planner == "viper-s850"
    assert np.allclose(default.area("flat").T_base_area[:3, 3], [0.5, 0.0, 0.03])  # its frame is its top face
    for a in default.areas:  # every area stands on (or, the hook, above) the table the base stands on
        lo = get_shape(a.shape, "area").bounds[0]
        assert (a.T_base_area[:3, :3] @ lo + a.T_base_area[:3, 3])[2] >= -1e-9


def test_area_poses(tmp_path):
    cfg = config_from_dict(
        {
            "areas": {
                "left": {"shape": "flat", "position_m": [0.4, 0.3, 0.05], "rpy_deg": [0, 0, 90]},
                "calibrated": {
                    "shape": "hook",
                    "T_base_area": [[0, -1, 0, 0.5], [1, 0, 0, 0], [0, 0, 1, 0.1], [0, 0, 0, 1]],
                },
                "rack-1": {},
            }
        }
    )
    assert cfg.area_names == ("left", "calibrated", "rack-1")
    assert np.allclose(cfg.area("left").T_base_area, [[0, -1, 0, 0.4], [1, 0, 0, 0.3], [0, 0, 1, 0.05], [0, 0, 0, 1]])
    assert cfg.area("rack-1").shape == "rack-1" and np.allclose(cfg.area("rack-1").T_base_area[:3, 3], [0.5, 0, 0])
    with pytest.raises(ServiceConfigError, match="unknown area 'attic'; configured: 'left', 'calibrated', 'rack-1'"):
        cfg.area("attic")


@pytest.mark.parametrize(
    "doc,message",
    [
        ({"zenho": {}}, "unknown section\\(s\\) 'zenho' in a dictionary; valid sections: 'zenoh', 'service'"),
        (
            {"service": {"queue": 3}},
            "unknown key\\(s\\) 'queue' in \\[service\\]; valid keys: 'queue_size', 'max_request_bytes'",
        ),
        ({"service": {"queue_size": 0}}, r"ServiceSettings.queue_size must be an integer in \[1, 1000\], got 0"),
        (
            {"service": {"status_period_s": float("nan")}},
            "ServiceSettings.status_period_s must be a positive number of seconds, got nan",
        ),
        (
            {"zenoh": {"listen": ["tcp/127.0.0.1"]}},
            "ZenohSettings.listen\\[0\\] 'tcp/127.0.0.1' needs an address 'host:port'",
        ),
        ({"zenoh": {"listen": ["serial/dev/ttyS0"]}}, "has the unknown protocol 'serial'; valid: 'tcp', 'udp'"),
        ({"zenoh": {"listen": "tcp/127.0.0.1:7447"}}, "ZenohSettings.listen must be a list of endpoints"),
        ({"zenoh": {"prefix": "placebot/*"}}, "ZenohSettings.prefix must be a key expression like 'placebot'"),
        ({"zenoh": {"mode": "router"}}, "ZenohSettings.mode must be one of 'peer', 'client', got 'router'"),
        ({"zenoh": {"multicast_scouting": "no"}}, "ZenohSettings.multicast_scouting must be true or false, got 'no'"),
        ({"ranking": {"default_top_k": 30}}, r"RankingSettings.default_top_k must be an integer in \[1, 20\], got 30"),
        ({"ranking": {"model": "nowhere.npz"}}, "ranking.model '.*nowhere.npz' does not exist"),
        ({"ranking": {"preload": ["martini:attic"]}}, "ranking.preload entry 'martini:attic' must be 'object:area'"),
        ({"arm": {"driver": "ur5"}}, "ArmSettings.driver must be one of 'none', 'zenoh', got 'ur5'"),
        (
            {"arm": {"joint_state_timeout_s": 0}},
            "ArmSettings.joint_state_timeout_s must be a positive number of seconds",
        ),
        ({"planning": {"max_attempts": 0}}, r"PlanningSettings.max_attempts must be an integer in \[1, 100\], got 0"),
        ({"areas": {}}, "the configuration has no placing areas"),
        ({"areas": {"a": {"shape": "attic"}}}, "areas.a.shape 'attic' is unknown; valid: 'rack-1'"),
        ({"areas": {"a": {"shape": "box.stl"}}}, "areas.a.shape: mesh file 'box.stl' does not exist"),
        ({"areas": {"a": {"shape": "flat", "position_m": [0, 0]}}}, "areas.a.position_m must be a list of 3 numbers"),
        (
            {"areas": {"a": {"shape": "flat", "position_m": [0, float("inf"), 0]}}},
            "areas.a.position_m has non-finite entries",
        ),
        (
            {
                "areas": {
                    "a": {"shape": "flat", "T_base_area": [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}
                }
            },
            "areas.a.T_base_area rotation is not rigid",
        ),
        (
            {"areas": {"a": {"shape": "flat", "T_base_area": np.eye(4).tolist(), "rpy_deg": [0, 0, 0]}}},
            "gives both T_base_area and position_m/rpy_deg",
        ),
        (
            {"areas": {"a": {"size": 1}}},
            "unknown key\\(s\\) 'size' in \\[areas.a\\]; valid keys: 'shape', 'position_m'",
        ),
    ],
)
def test_bad_configuration(doc, message):
    with pytest.raises(ServiceConfigError, match=message):
        config_from_dict(doc)


def test_config_files(tmp_path):
    with pytest.raises(ServiceConfigError, match="configuration file '.*missing.toml' does not exist"):
        load_config(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[service\nqueue_size = 1\n")
    with pytest.raises(ServiceConfigError, match="is not valid TOML"):
        load_config(bad)
    bad.write_text("[service]\nqueue_size = 'four'\n")
    with pytest.raises(
        ServiceConfigError, match=r"bad.toml: ServiceSettings.queue_size must be an integer in \[1, 1000\], got 'four'"
    ):
        load_config(bad)
    # a relative model path is relative to the file
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "m.npz").write_bytes(SHIPPED_MODEL.read_bytes())
    ok = tmp_path / "ok.toml"
    ok.write_text('[ranking]\nmodel = "models/m.npz"\n')
    assert load_config(ok).model_path == tmp_path / "models" / "m.npz"


def test_serve_with_a_bad_configuration_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[arm]\ndriver = 'ur5'\n")
    assert main(["serve", "--config", str(bad)]) == 2
    assert "ArmSettings.driver must be one of 'none', 'zenoh', got 'ur5'" in capsys.readouterr().err
    assert main(["serve", "--listen", "tcp/localhost"]) == 2
    assert "--listen 'tcp/localhost' needs an address 'host:port'" in capsys.readouterr().err


# --- ranking ----------------------------------------------------------------------------------
def test_ranking_is_deterministic_and_matches_verification(model):
    obj, area = get_shape("plate", "object"), get_shape("flat", "area")
    a, b = score_candidates(obj, area, model, seed=0), score_candidates(obj, area, model, seed=0)
    assert np.array_equal(a.scores, b.scores) and np.array_equal(a.order, b.order) and len(a) > 100
    top = a.top(4)
    assert [r.rank for r in top] == [1, 2, 3, 4] and top[0].score == a.scores.max()
    assert all(x.score >= y.score for x, y in itertools.pairwise(top))
    assert a.scored_by == "the pair's own model" and a.method == "shared"
    assert set(a.timings_s) == {"candidates_s", "features_and_scores_s"}
    v = verify_placements(obj, area, np.stack([r.T_area_object for r in top]))
    assert (
        len(v) == 4
        and all(isinstance(x.stable, bool) for x in v)
        and verify_placements(obj, area, np.zeros((0, 4, 4))) == []
    )
    assert len(a.top(10_000)) == len(a)
    with pytest.raises(LearningError, match="the number of placements to rank must be an integer >= 1, got 0"):
        a.top(0)


def test_pair_cache_hits_and_evicts(model):
    cache = PairCache(model, seed=0, capacity=1)
    plate, flat, rack = get_shape("plate", "object"), get_shape("flat", "area"), get_shape("rack-1", "area")
    first, cached = cache.get(plate, flat, "flat")
    again, cached2 = cache.get(plate, flat, "flat")
    assert not cached and cached2 and again is first
    cache.get(plate, rack, "rack-1")
    assert ("plate", "flat") not in cache and ("plate", "rack-1") in cache and len(cache) == 1
    assert (cache.hits, cache.misses) == (1, 2)


# --- the queue and the worker over the real pipeline -----------------------------------------
class Replies:
    def __init__(self):
        self.got, self.cond = {}, threading.Condition()

    def job(self, pipeline, rid, obj, area, t=None, **kw):
        req = parse_place_request(
            __import__("json").dumps({"request_id": rid, "object": obj, "area": area, **kw}).encode(), pipeline.limits
        )
        return Job(req, respond=lambda reply, rid=rid: self.put(rid, reply), t_received=t or time.perf_counter())

    def put(self, rid, reply):
        with self.cond:
            assert rid not in self.got, f"{rid} answered twice"
            self.got[rid] = reply
            self.cond.notify_all()

    def wait(self, *rids, timeout_s=30.0):
        deadline = time.monotonic() + timeout_s
        with self.cond:
            while not all(r in self.got for r in rids):
                assert self.cond.wait(deadline - time.monotonic()), f"no reply for {set(rids) - set(self.got)}"
        return [self.got[r] for r in rids]


@pytest.fixture
def pipeline(model):
    cfg = DaemonConfig()
    return PlacePipeline(cfg, PairCache(model, 0, 8))


def test_worker_serves_one_at_a_time_and_is_busy_when_full(pipeline):
    rep = Replies()
    changes = []
    w = Worker(pipeline, queue_size=1, on_change=lambda: changes.append(1)).start()
    try:
        w.submit(rep.job(pipeline, "a", "mug", "flat", top_k=20))  # a new pair, 20 to verify: a second or two
        deadline = time.monotonic() + 5
        while w.snapshot()[0] != "a" and time.monotonic() < deadline:
            time.sleep(0.005)
        assert w.snapshot()[0] == "a"
        w.submit(rep.job(pipeline, "b", "mug", "flat", top_k=1, verify=False))
        with pytest.raises(
            RequestError, match=r"the queue is full: 1 request\(s\) wait behind a; try again later"
        ) as e:
            w.submit(rep.job(pipeline, "c", "mug", "flat"))
        assert e.value.code == "busy" and e.value.request_id == "c"
        a, b = rep.wait("a", "b")
        assert a["outcome"] in ("verified", "no_verified_placement") and not a["ranking"]["cached"]
        assert b["outcome"] == "ranked" and b["ranking"]["cached"] and b["timings_s"]["queue_s"] > 0.1
        assert w.served == 2 and changes
    finally:
        w.shutdown(1.0)


def test_stop_and_shutdown_answer_every_request_once(pipeline):
    rep = Replies()
    w = Worker(pipeline, queue_size=3).start()
    w.submit(rep.job(pipeline, "x1", "bowl", "flat", top_k=20))
    deadline = time.monotonic() + 5
    while w.snapshot()[0] != "x1" and time.monotonic() < deadline:
        time.sleep(0.005)
    w.submit(rep.job(pipeline, "x2", "bowl", "flat"))
    assert w.stop("test") == 1
    x1, x2 = rep.wait("x1", "x2")
    assert x1["error"]["code"] == "stopped" and "a stop arrived" in x1["error"]["message"] and "timings_s" in x1
    assert x2["error"] == {"code": "stopped", "message": "a stop arrived before the request started (test)"}
    w.submit(rep.job(pipeline, "x3", "bowl", "flat", top_k=1))  # after the stop: served
    assert "outcome" in rep.wait("x3")[0]
    w.submit(rep.job(pipeline, "y1", "disc", "flat", top_k=20))  # a new pair again
    while w.snapshot()[0] != "y1" and time.monotonic() < deadline + 5:
        time.sleep(0.005)
    w.submit(rep.job(pipeline, "y2", "disc", "flat"))
    w.shutdown(grace_s=10.0)
    y1, y2 = rep.wait("y1", "y2")
    assert y1["error"]["code"] == "shutting_down" and "ended" in y1["error"]["message"]
    assert y2["error"] == {
        "code": "shutting_down",
        "message": "the daemon is shutting down; the request was not started",
    }
    with pytest.raises(RequestError, match="the daemon is shutting down and takes no new requests"):
        w.submit(rep.job(pipeline, "z", "disc", "flat"))
    assert w.served == 5  # x1, x2, x3, y1, y2


def test_execute_needs_an_arm_and_a_planner(pipeline):
    req = parse_place_request(
        b'{"request_id": "e", "object": "plate", "area": "flat", "execute": true}', pipeline.limits
    )
    with pytest.raises(RequestError, match='no arm is configured \\(arm.driver = "none"\\)') as e:
        pipeline.admit(req)
    assert e.value.code == "no_arm" and e.value.request_id == "e"
    pipeline.admit(dataclasses.replace(req, execute=False, plan=False))  # ranking and verification need neither
    with pytest.raises(
        RequestError,
        match=r"^plan was asked but no motion planner is configured \(planning.planner = "
        r'"none"\)$',
    ) as e:
        pipeline.admit(dataclasses.replace(req, execute=False))  # plan only: a planner, no arm
    assert e.value.code == "planning_unavailable"


@pytest.fixture(scope="module")
def planning_pipeline(model):
    """A pipeline with the Viper s850 planner and no arm: plan-only requests plan from
    planning.start_joints_deg."""
    return PlacePipeline(DaemonConfig(), PairCache(model, 0, 8), planner=make_planner("viper-s850", None))


def _serve(pipeline, **fields):
    import json

    req = parse_place_request(json.dumps({"request_id": "p", **fields}).encode(), pipeline.limits)
    pipeline.admit(req)
    return pipeline.run(req, time.perf_counter())


def test_plan_only_with_any_grasp_chooses_one_the_own_grasp_cannot(planning_pipeline):
    import jsonschema

    from placebot.service.schemas import PLACE_REPLY_SCHEMA

    # a plate lying on the flat area: its own grasp (the rim from the side) brings the gripper's
    # body into the table or out of reach; a rim grasp tilted over the plate can
    with pytest.raises(RequestError, match=r"^no placement could be planned \(5 tried\): rank ") as e:
        _serve(planning_pipeline, object="plate", area="flat", top_k=10, plan=True)
    assert e.value.code == "planning_failed"
    reply = _serve(planning_pipeline, object="plate", area="flat", top_k=10, plan=True, grasp="any")
    jsonschema.validate(reply, PLACE_REPLY_SCHEMA)
    plan = reply["plan"]
    assert reply["outcome"] == "planned" and reply["execution"] is None and reply["chosen"] is not None
    assert plan["grasp"].startswith("rim-az") and plan["grasp"] == plan["summary"]["grasp"]
    assert plan["q_start_from"] == "start_joints_deg" and np.allclose(
        np.degrees(plan["q_start_rad"]), [0, -90, 180, 0, 90, 0]
    )
    assert reply["chosen"]["verify"]["stable"] and reply["chosen"]["verify"]["preferred"]
    assert reply["timings_s"]["plan_s"] > 0 and reply["timings_s"]["to_first_trajectory_s"] is None
    # the grasp it chose, named, plans the same placement
    again = _serve(planning_pipeline, object="plate", area="flat", top_k=10, plan=True, grasp=plan["grasp"])
    assert again["plan"]["grasp"] == plan["grasp"] and again["chosen"]["candidate"] == reply["chosen"]["candidate"]


def test_verifications_are_cached_per_pair_and_equal_fresh_ones(model):
    cached = PlacePipeline(DaemonConfig(), PairCache(model, 0, 8))
    first = _serve(cached, object="mug", area="flat", top_k=6)
    again = _serve(cached, object="mug", area="flat", top_k=8)
    assert first["ranking"]["verified_from_cache"] == 0 and again["ranking"]["verified_from_cache"] == 6
    assert [c["verify"] for c in again["candidates"][:6]] == [c["verify"] for c in first["candidates"]]
    # the same judgement as simulating all eight together without the cache (the rest poses can
    # differ by ~1e-7 m in other company: placebot.physics.stability)
    fresh = PlacePipeline(config_from_dict({"verify": {"cache": False}}), PairCache(model, 0, 8))
    alone = _serve(fresh, object="mug", area="flat", top_k=8)
    again2 = _serve(fresh, object="mug", area="flat", top_k=8)
    assert alone["ranking"]["verified_from_cache"] == again2["ranking"]["verified_from_cache"] == 0
    assert [c["verify"] for c in alone["candidates"]] == [c["verify"] for c in again2["candidates"]]
    for a, b in zip(alone["candidates"], again["candidates"]):
        va, vb = a["verify"], b["verify"]
        assert (va["stable"], va["preferred"]) == (vb["stable"], vb["preferred"])
        assert abs(va["moved_m"] - vb["moved_m"]) < 1e-5 and abs(va["turned_deg"] - vb["turned_deg"]) < 1e-2
    # preloading verifies the best verify.preload_top_k
    pre = PlacePipeline(config_from_dict({"verify": {"preload_top_k": 3}}), PairCache(model, 0, 8))
    pre.preload("mug:flat")
    assert _serve(pre, object="mug", area="flat", top_k=5)["ranking"]["verified_from_cache"] == 3
    with pytest.raises(
        ServiceConfigError,
        match=r"^VerifySettings.preload_top_k must be an integer in \[0, 20\], "
        r"got 30$",
    ):
        config_from_dict({"verify": {"preload_top_k": 30}})


def test_grasp_field_errors(planning_pipeline):
    limits = planning_pipeline.limits
    assert limits.grasps["plate"][0] == "rim" and "rim-az090" in limits.grasps["plate"]
    cases = [
        (
            {"grasp": "handle"},
            "unknown_grasp",
            "object 'plate' has no grasp 'handle'; valid: 'any' (plan only), 'rim', 'rim-az000-t+30', ",
        ),
        ({"grasp": 3}, "bad_request", "grasp must be a grasp's name or 'any', got an integer '3'"),
        (
            {"grasp": "any", "execute": True},
            "bad_request",
            "grasp 'any' cannot be executed: the daemon places the "
            "object in the grasp it is held in and cannot regrasp",
        ),
        ({"grasp": "any"}, "bad_request", "grasp 'any' asks the planner to choose: send it with \"plan\": true"),
        (
            {"plan": False, "execute": True},
            "bad_request",
            "plan false with execute true: an executed placement is always planned",
        ),
        ({"plan": "yes"}, "bad_request", "plan must be true or false, got a string 'yes'"),
    ]
    import json

    for fields, code, start in cases:
        with pytest.raises(RequestError) as e:
            parse_place_request(
                json.dumps({"request_id": "g", "object": "plate", "area": "flat", **fields}).encode(), limits
            )
        assert e.value.code == code and e.value.request_id == "g" and e.value.message.startswith(start), e.value.message
    r = parse_place_request(b'{"object": "plate", "area": "flat", "execute": true, "grasp": "rim-az090"}', limits)
    assert r.plan and r.grasp == "rim-az090" and r.to_json()["grasp"] == "rim-az090"


def test_planners():
    assert make_planner("none", None) is None and planner_names()[0] == "none"
    with pytest.raises(
        ServiceConfigError, match="unknown planner 'rrt'; valid: 'none', 'viper-s850', or 'module:attribute'"
    ):
        make_planner("rrt", None)
    assert make_planner("viper-s850", None).name == "viper-s850"  # the shipped planner, imported on use
    with pytest.raises(ServiceConfigError, match="planning.planner 'nowhere.mod:Planner' cannot be imported"):
        make_planner("nowhere.mod:Planner", None)
    with pytest.raises(ServiceConfigError, match="planning.planner 'builtins:str' made a str, not a Planner"):
        make_planner("builtins:str", None)
    with pytest.raises(ServiceConfigError, match="planning.planner 'builtins:dict' could not be made: TypeError"):
        make_planner("builtins:dict", None)
    with pytest.raises(ServiceConfigError, match="cannot be registered as 'none'"):
        register_planner("none", dict)
    with pytest.raises(ServiceConfigError, match="a place motion must start with a trajectory step"):
        PlaceMotion((GripperStep("release", "open"),))
    with pytest.raises(ServiceConfigError, match="gripper action 'grab' is unknown; valid: 'open', 'close'"):
        GripperStep("x", "grab")


def test_the_systemd_unit():
    import configparser
    import shlex

    unit = configparser.ConfigParser(strict=True, interpolation=None)
    unit.optionxform = str
    unit.read(ROOT / "systemd" / "placebot.service")
    svc = unit["Service"]
    assert svc["Type"] == "notify" and svc["NotifyAccess"] == "main" and svc["Restart"] == "on-failure"
    assert int(svc["WatchdogSec"]) > 0 and svc["KillSignal"] == "SIGTERM"
    argv = shlex.split(svc["ExecStart"])
    assert argv[0].endswith("/placebot") and argv[1:3] == ["serve", "--config"]
    # the daemon's shutdown grace fits in systemd's stop timeout
    assert int(svc["TimeoutStopSec"]) > DaemonConfig().service.shutdown_grace_s
    assert unit["Install"]["WantedBy"] == "multi-user.target"


def test_only_verified_placements_are_eligible_best_first():
    from placebot.ranking import RankedPlacement, Verification
    from placebot.service.stages.verify import eligible

    ranked = [RankedPlacement(k + 1, k, 1.0 - k, np.eye(4)) for k in range(4)]
    checks = [
        Verification(True, False, 0.0, 0.0),
        Verification(False, True, 0.1, 30.0),
        Verification(True, True, 0.0, 1.0),
        Verification(True, True, 0.0, 2.0),
    ]
    assert eligible(ranked, checks) == [2, 3]  # the top-scored one is stable but not preferred
    assert eligible(ranked, None) == [0, 1, 2, 3]  # without verification, all in rank order
