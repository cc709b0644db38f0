"""``placebot serve`` as a separate process, with real Zenoh sessions on loopback: requests,
their error codes, the busy queue, the stop key, the status, the client CLI and SIGTERM."""

import os
import subprocess
import sys
import threading
import time

import jsonschema
import numpy as np
import pytest
from service_harness import DaemonProcess, ask, free_port, session, toml_config

from placebot.geometry.transforms import validate_pose
from placebot.io.json_payload import dumps, loads
from placebot.service.schemas import ERROR_REPLY_SCHEMA, PLACE_REPLY_SCHEMA, STATUS_SCHEMA

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def daemon(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("daemon")
    port, prefix = free_port(), f"pbtest-{os.getpid()}"
    cfg = toml_config(
        tmp / "placebot.toml",
        port,
        prefix,
        '[service]\nqueue_size = 1\n[ranking]\npreload = ["martini:stemware-holder"]\n'
        '[arm]\ndriver = "zenoh"\n[planning]\nplanner = "none"\n'
        "[areas.stemware-holder]\nposition_m = [0.45, -0.1, 0.02]\nrpy_deg = [0, 0, 90]\n"
        "[areas.flat]\n[areas.rack-1]\n[areas.pen-holder]\n",
    )
    d = DaemonProcess(tmp, cfg)
    d.wait_for("READY=1")
    s = session(connect=[f"tcp/127.0.0.1:{port}"])
    yield d, s, prefix, port
    s.close()
    assert d.stop() == 0


def test_ready_liveliness_and_status(daemon):
    d, s, prefix, _ = daemon
    assert any(n.startswith("STATUS=loading the model") for n in d.notifications)
    assert "STATUS=serving" in d.wait_for("READY=1")
    assert [str(r.ok.key_expr) for r in s.liveliness().get(f"{prefix}/daemon/alive", timeout=2)] == [
        f"{prefix}/daemon/alive"
    ]
    got = []
    sub = s.declare_subscriber(f"{prefix}/status", lambda smp: got.append(loads(smp.payload.to_bytes())))
    deadline = time.monotonic() + 3
    while not got and time.monotonic() < deadline:
        time.sleep(0.05)
    sub.undeclare()
    assert got, "no status within 3 s"
    jsonschema.validate(got[0], STATUS_SCHEMA)
    assert (
        got[0]["arm"] == "lost" and got[0]["queue_size"] == 1
    )  # configured, but no arm node runs and got[0]["state"] in ("idle", "working")


def test_a_request_is_ranked_and_verified(daemon):
    _, s, prefix, _ = daemon
    r = ask(s, prefix, {"request_id": "r-1", "object": "martini", "area": "stemware-holder", "top_k": 6})
    jsonschema.validate(r, PLACE_REPLY_SCHEMA)
    assert r["request_id"] == "r-1" and r["outcome"] == "verified" and r["execution"] is None
    # the pair is preloaded: scored, and its best 10 verified before READY
    assert r["ranking"] == {
        "method": "shared",
        "scored_by": "the pair's own model",
        "num_candidates": 532,
        "cached": True,
        "verified_from_cache": 6,
    }
    ranks = [c["rank"] for c in r["candidates"]]
    assert ranks == [1, 2, 3, 4, 5, 6]
    scores = [c["score"] for c in r["candidates"]]
    assert scores == sorted(scores, reverse=True)
    assert all(c["verify"] is not None for c in r["candidates"])
    # the chosen one is the best-ranked that is stable and preferred
    valid = [c for c in r["candidates"] if c["verify"]["stable"] and c["verify"]["preferred"]]
    ch = r["chosen"]
    assert valid and ch["rank"] == valid[0]["rank"]
    # T_base_object = T_base_area @ T_area_object, with the configured area pose (90 deg about z)
    T_ba = np.array(r["T_base_area"])
    assert np.allclose(T_ba[:3, 3], [0.45, -0.1, 0.02]) and np.allclose(T_ba[:3, :2], [[0, -1], [1, 0], [0, 0]])
    assert np.allclose(validate_pose(ch["T_base_object"]), T_ba @ np.array(ch["T_area_object"]))
    t = r["timings_s"]
    assert t["rank_s"] < 0.05 and t["verify_s"] > 0 and t["plan_s"] is None and t["to_first_trajectory_s"] is None
    assert t["queue_s"] <= t["to_planning_s"] <= t["total_s"]


def test_verify_false_and_area_override(daemon):
    _, s, prefix, _ = daemon
    T = np.eye(4)
    T[:3, 3] = [0.6, 0.2, 0.1]
    r = ask(
        s,
        prefix,
        {"object": "martini", "area": "stemware-holder", "top_k": 2, "verify": False, "T_base_area": T.tolist()},
    )
    jsonschema.validate(r, PLACE_REPLY_SCHEMA)
    assert r["request_id"].startswith("auto-") and r["outcome"] == "ranked"
    assert r["chosen"]["rank"] == 1 and r["chosen"]["verify"] is None and r["timings_s"]["verify_s"] is None
    assert np.allclose(r["T_base_area"], T)


BAD = [
    (b"{not json", "bad_json", None, "the payload is not JSON"),
    (b"\xff\xfe", "bad_json", None, "not UTF-8"),
    (b"", "bad_json", None, "the request is empty"),
    (b"[1, 2]", "bad_request", None, "must be a JSON object, got an array"),
    (
        b'{"request_id": "b1", "object": "martini", "area": "flat", "speed": 3}',
        "bad_request",
        "b1",
        "unknown field\\(s\\) 'speed'; accepted fields: 'request_id', 'object'",
    ),
    (b'{"request_id": "b2", "area": "flat"}', "bad_request", "b2", "misses the field 'object'"),
    (
        b'{"request_id": "b3", "object": 7, "area": "flat"}',
        "bad_request",
        "b3",
        "object must be a string, got an integer",
    ),
    (
        b'{"request_id": "b4", "object": "plate", "area": "flat", "top_k": 0}',
        "bad_request",
        "b4",
        "top_k must be an integer in \\[1, 20\\], got an integer 0",
    ),
    (
        b'{"request_id": "b5", "object": "plate", "area": "flat", "execute": "yes"}',
        "bad_request",
        "b5",
        "execute must be true or false",
    ),
    (
        b'{"request_id": "b6", "object": "teapot", "area": "flat"}',
        "unknown_object",
        "b6",
        "unknown object 'teapot'; valid objects: 'plate', 'mug', 'martini'",
    ),
    (
        b'{"request_id": "b7", "object": "plate", "area": "hook"}',
        "unknown_area",
        "b7",
        "unknown area 'hook'; configured areas: 'stemware-holder', 'flat', 'rack-1', 'pen-holder'",
    ),
    (b'{"request_id": "b8", "object": "plate", "area": "flat", "top_k": NaN}', "non_finite", "b8", "top_k holds NaN"),
    (
        b'{"request_id": "b9", "object": "plate", "area": "flat", "top_k": 1e400}',
        "non_finite",
        "b9",
        "top_k holds NaN or an infinite",
    ),
    (
        b'{"request_id": "b10", "object": "plate", "area": "flat", "T_base_area": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}',
        "bad_pose",
        "b10",
        "T_base_area rotation is not rigid",
    ),
    (
        b'{"request_id": "b11", "object": "plate", "area": "flat", "execute": true}',
        "no_arm",
        "b11",
        "the arm node is not alive",
    ),
    (
        b'{"request_id": "b12", "object": "plate", "area": "flat", "pad": "' + b"x" * 70000 + b'"}',
        "payload_too_large",
        None,
        "the request is 70\\d+ bytes; the limit is 65536 bytes",
    ),
]


@pytest.mark.parametrize("payload,code,rid,message", BAD, ids=[f"{b[1]}-{i}" for i, b in enumerate(BAD)])
def test_bad_requests_get_their_error_code(daemon, payload, code, rid, message):
    import re

    _, s, prefix, _ = daemon
    r = ask(s, prefix, payload, timeout_s=10)
    jsonschema.validate(r, ERROR_REPLY_SCHEMA)
    assert r["error"]["code"] == code
    assert re.search(message, r["error"]["message"]), r["error"]["message"]
    if rid is not None:
        assert r["request_id"] == rid


def test_execute_with_an_arm_node_but_no_planner(daemon):
    from arm_node_double import ArmNodeDouble

    _, s, prefix, _ = daemon
    node = ArmNodeDouble(s, prefix)
    try:
        req = {"request_id": "x1", "object": "martini", "area": "stemware-holder", "execute": True}
        deadline = time.monotonic() + 5
        while (r := ask(s, prefix, req))["error"]["code"] == "no_arm" and time.monotonic() < deadline:
            time.sleep(0.05)  # the daemon sees the node's token within milliseconds
        assert (
            r["error"]
            == {
                "code": "planning_unavailable",
                "message": 'execute was asked but no motion planner is configured (planning.planner = "none")',
            }
            and r["request_id"] == "x1"
        )
        node.drop_token()
        time.sleep(0.2)
        assert ask(s, prefix, req)["error"]["code"] == "no_arm"
    finally:
        node.close()


def _concurrent(s, prefix, payloads, timeout_s=60.0):
    """Send every payload at once from its own thread; the replies in order."""
    out = [None] * len(payloads)

    def go(i):
        out[i] = ask(s, prefix, payloads[i], timeout_s)

    threads = [threading.Thread(target=go, args=(i,)) for i in range(len(payloads))]
    for t in threads:
        t.start()
        time.sleep(0.02)
    for t in threads:
        t.join()
    return out


def test_busy_when_the_queue_is_full(daemon):
    _, s, prefix, _ = daemon
    # each verifies 20 placements (about a second); queue_size = 1: one more waits, the rest are busy
    reqs = [{"request_id": f"q{i}", "object": "plate", "area": "rack-1", "top_k": 20} for i in range(4)]
    t0 = time.monotonic()
    replies = _concurrent(s, prefix, reqs)
    assert [r["request_id"] for r in replies] == ["q0", "q1", "q2", "q3"]
    codes = [r.get("error", {}).get("code", r.get("outcome")) for r in replies]
    assert codes[0] == "verified" and codes.count("busy") >= 2 and set(codes) <= {"verified", "busy"}, codes
    busy = next(r for r in replies if "error" in r)
    assert "the queue is full: 1 request(s) wait behind" in busy["error"]["message"]
    assert time.monotonic() - t0 < 30


def test_stop_ends_the_request_in_flight_and_the_waiting_one(daemon):
    _, s, prefix, _ = daemon
    out = {}

    def go(name, obj):
        out[name] = ask(s, prefix, {"request_id": name, "object": obj, "area": "pen-holder", "top_k": 20})

    first = threading.Thread(target=go, args=("s1", "spoon"))  # a new pair, 20 to verify: a second or two
    first.start()
    time.sleep(0.3)
    second = threading.Thread(target=go, args=("s2", "tuning-fork"))
    second.start()
    time.sleep(0.2)
    s.put(f"{prefix}/stop", dumps({"reason": "test"}))
    first.join(30)
    second.join(30)
    assert out["s1"]["error"]["code"] == "stopped" and "a stop arrived" in out["s1"]["error"]["message"]
    assert out["s2"]["error"]["code"] == "stopped"
    assert out["s1"]["timings_s"]["rank_s"] > 0  # it was stopped after its rank stage
    # a stop does not poison the next request
    r = ask(s, prefix, {"request_id": "s3", "object": "spoon", "area": "pen-holder", "top_k": 1})
    assert r["outcome"] in ("verified", "no_verified_placement") and r["ranking"]["cached"]


def test_place_cli_prints_the_reply(daemon):
    _, _, prefix, port = daemon
    env = dict(os.environ)
    cfg = ["--connect", f"tcp/127.0.0.1:{port}"]
    # the prefix comes from a configuration file; --connect overrides its endpoint
    import tempfile

    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as fh:
        fh.write(f'[zenoh]\nprefix = "{prefix}"\nlisten = ["tcp/127.0.0.1:1"]\n')
    try:
        ok = subprocess.run(
            [
                sys.executable,
                "-m",
                "placebot.cli.main",
                "place",
                "--object",
                "martini",
                "--area",
                "stemware-holder",
                "--config",
                fh.name,
                *cfg,
                "--json",
                "--top-k",
                "2",
            ],
            capture_output=True,
            check=False,
            text=True,
            env=env,
            timeout=60,
        )
        assert ok.returncode == 0, ok.stderr
        jsonschema.validate(loads(ok.stdout), PLACE_REPLY_SCHEMA)
        text = subprocess.run(
            [
                sys.executable,
                "-m",
                "placebot.cli.main",
                "place",
                "--object",
                "martini",
                "--area",
                "stemware-holder",
                "--config",
                fh.name,
                *cfg,
                "--no-verify",
                "--top-k",
                "1",
            ],
            capture_output=True,
            check=False,
            text=True,
            env=env,
            timeout=60,
        )
        assert text.returncode == 0, text.stderr
        assert "martini:stemware-holder" in text.stdout and "outcome: ranked: rank 1" in text.stdout
        bad = subprocess.run(
            [
                sys.executable,
                "-m",
                "placebot.cli.main",
                "place",
                "--object",
                "martini",
                "--area",
                "attic",
                "--config",
                fh.name,
                *cfg,
            ],
            capture_output=True,
            check=False,
            text=True,
            env=env,
            timeout=60,
        )
        assert bad.returncode == 1 and "unknown_area: unknown area 'attic'" in bad.stderr
        # --plan and --grasp reach the daemon (which has no planner here)
        plan = subprocess.run(
            [
                sys.executable,
                "-m",
                "placebot.cli.main",
                "place",
                "--object",
                "martini",
                "--area",
                "stemware-holder",
                "--config",
                fh.name,
                *cfg,
                "--plan",
                "--grasp",
                "any",
            ],
            capture_output=True,
            check=False,
            text=True,
            env=env,
            timeout=60,
        )
        assert plan.returncode == 1 and "planning_unavailable: plan was asked but no motion planner" in plan.stderr
        grasp = subprocess.run(
            [
                sys.executable,
                "-m",
                "placebot.cli.main",
                "place",
                "--object",
                "martini",
                "--area",
                "stemware-holder",
                "--config",
                fh.name,
                *cfg,
                "--grasp",
                "handle",
            ],
            capture_output=True,
            check=False,
            text=True,
            env=env,
            timeout=60,
        )
        assert grasp.returncode == 1 and "unknown_grasp: object 'martini' has no grasp 'handle'" in grasp.stderr
    finally:
        os.unlink(fh.name)


def test_place_cli_without_a_daemon_says_so(tmp_path):
    port = free_port()
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "placebot.cli.main",
            "place",
            "--object",
            "plate",
            "--area",
            "flat",
            "--connect",
            f"tcp/127.0.0.1:{port}",
            "--timeout",
            "1",
        ],
        capture_output=True,
        check=False,
        text=True,
        timeout=60,
    )
    assert r.returncode == 2 and "placebot: error:" in r.stderr, r.stderr


def test_sigterm_answers_everything_and_exits_cleanly(tmp_path):
    port, prefix = free_port(), f"pbterm-{os.getpid()}"
    cfg = toml_config(tmp_path / "placebot.toml", port, prefix, "[service]\nqueue_size = 2\nshutdown_grace_s = 10\n")
    d = DaemonProcess(tmp_path, cfg, watchdog_usec=400_000)
    try:
        d.wait_for("READY=1")
        d.wait_for("WATCHDOG=1", timeout_s=5)
        s = session(connect=[f"tcp/127.0.0.1:{port}"])
        out = {}

        def go(name, obj):
            out[name] = ask(s, prefix, {"request_id": name, "object": obj, "area": "flat", "top_k": 20}, timeout_s=60)

        threads = [threading.Thread(target=go, args=(n, o)) for n, o in (("t1", "bowl"), ("t2", "mug"))]
        for t in threads:
            t.start()
            time.sleep(0.3)
        d.proc.send_signal(15)
        for t in threads:
            t.join(60)
        assert d.proc.wait(timeout=30) == 0
        s.close()
        assert "STOPPING=1" in d.wait_for("STOPPING=1").split("\n")
        assert out["t2"]["error"]["code"] == "shutting_down"
        assert "not started" in out["t2"]["error"]["message"]
        assert out["t1"]["error"]["code"] == "shutting_down", out["t1"]
        log = d.output()
        assert "shutting down (SIGTERM)" in log and "placebot daemon stopped" in log and "Traceback" not in log
    finally:
        d.stop()


def test_excluded_candidates_are_left_out_of_the_ranking(daemon):
    _, s, prefix, _ = daemon
    base = {"object": "martini", "area": "stemware-holder", "top_k": 3, "verify": False}
    r = ask(s, prefix, base)
    first, second = r["candidates"][0]["candidate"], r["candidates"][1]["candidate"]
    r2 = ask(s, prefix, base | {"exclude_candidates": [first]})
    assert [c["rank"] for c in r2["candidates"]] == [1, 2, 3]
    assert r2["candidates"][0]["candidate"] == second and first not in [c["candidate"] for c in r2["candidates"]]
