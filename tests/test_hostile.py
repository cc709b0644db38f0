"""Hostile load on a real daemon over loopback Zenoh: a fuzz of >= 10,000 malformed requests of
many kinds, each answered with its documented code (never ``internal``), the log kept short;
and 1,000 client sessions sending 4 KB payloads that leave the daemon's memory flat."""

from __future__ import annotations

import json
import os
import random
import time
from concurrent.futures import ThreadPoolExecutor

import pytest
from service_harness import DaemonProcess, free_port, session, toml_config

from placebot.io.json_payload import dumps, loads

pytestmark = pytest.mark.slow

FUZZ_REQUESTS = 10_000
IN_FLIGHT = 200
LEAK_SESSIONS = 1000
LEAK_LIMIT_MB = 50.0
SESSION_THREADS = 8
EYE = [[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]]


def _ok(**kw) -> dict:
    return {"object": "plate", "area": "rack-1", **kw}


def _j(d) -> bytes:
    return json.dumps(d).encode()


def hostile_kinds() -> list[tuple[str, bytes, str, bool]]:
    """(kind, payload, expected code, the request id "h" is echoed)."""
    big_int = b"1" * 5000

    def pose_with(x: bytes) -> bytes:
        head = b'{"request_id": "h", "object": "plate", "area": "rack-1", "T_base_area": [['
        return head + x + b", 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}"

    k = [
        ("not json", b"{not json", "bad_json", False),
        ("not utf-8", b'{"object": "\xff\xfe"}', "bad_json", False),
        ("empty", b"", "bad_json", False),
        ("blank", b"   \n", "bad_json", False),
        ("nested 1000", b"[" * 1000 + b"]" * 1000, "bad_json", False),
        ("nested object 950", b'{"a":' * 950 + b"1" + b"}" * 950, "bad_json", False),
        ("truncated", b'{"object": "plate", "area": ', "bad_json", False),
        ("NaN token", b'{"request_id": "h", "object": "plate", "area": "rack-1", "top_k": NaN}', "non_finite", True),
        (
            "Infinity",
            b'{"request_id": "h", "object": "plate", "area": "rack-1", "top_k": -Infinity}',
            "non_finite",
            True,
        ),
        ("1e400 in the pose", pose_with(b"1e400"), "non_finite", True),
        ("10^400 in the pose", pose_with(b"1" + b"0" * 400), "non_finite", True),
        ("5000 digits in the pose", pose_with(big_int), "non_finite", True),
        (
            "5000 digits top_k",
            b'{"request_id": "h", "object": "plate", "area": "rack-1", "top_k": ' + big_int + b"}",
            "non_finite",
            True,
        ),
        ("array", b"[1, 2]", "bad_request", False),
        ("string", b'"plate"', "bad_request", False),
        ("number", b"42", "bad_request", False),
        ("null", b"null", "bad_request", False),
        ("duplicate key", b'{"object": "plate", "object": "mug", "area": "rack-1"}', "bad_request", False),
        ("unknown field", _j(_ok(request_id="h", speed=3)), "bad_request", True),
        ("missing area", _j({"request_id": "h", "object": "plate"}), "bad_request", True),
        ("object int", _j({"request_id": "h", "object": 3, "area": "rack-1"}), "bad_request", True),
        ("unknown object", _j({"request_id": "h", "object": "anvil", "area": "rack-1"}), "unknown_object", True),
        ("unknown area", _j({"request_id": "h", "object": "plate", "area": "moon"}), "unknown_area", True),
        ("top_k 0", _j(_ok(request_id="h", top_k=0)), "bad_request", True),
        ("top_k bool", _j(_ok(request_id="h", top_k=True)), "bad_request", True),
        ("top_k float", _j(_ok(request_id="h", top_k=2.5)), "bad_request", True),
        ("top_k huge", _j(_ok(request_id="h", top_k=10**300)), "bad_request", True),
        ("verify string", _j(_ok(request_id="h", verify="yes")), "bad_request", True),
        ("plan false execute", _j(_ok(request_id="h", plan=False, execute=True)), "bad_request", True),
        ("unknown grasp", _j(_ok(request_id="h", grasp="teeth")), "unknown_grasp", True),
        ("any grasp executed", _j(_ok(request_id="h", grasp="any", execute=True)), "bad_request", True),
        ("pose 3x4", _j(_ok(request_id="h", T_base_area=EYE[:3])), "bad_request", True),
        ("pose strings", _j(_ok(request_id="h", T_base_area=[["a"] * 4] * 4)), "bad_request", True),
        ("pose skew", _j(_ok(request_id="h", T_base_area=[[2.0, 0, 0, 0], *EYE[1:]])), "bad_pose", True),
        ("exclude negative", _j(_ok(request_id="h", exclude_candidates=[-1])), "bad_request", True),
        ("exclude repeated", _j(_ok(request_id="h", exclude_candidates=[1, 1])), "bad_request", True),
        ("exclude too many", _j(_ok(request_id="h", exclude_candidates=list(range(1001)))), "bad_request", True),
        ("request_id too long", _j(_ok(request_id="x" * 200)), "bad_request", False),
        ("request_id control", _j(_ok(request_id="a\nb")), "bad_request", False),
        ("request_id number", _j(_ok(request_id=7)), "bad_request", False),
        ("too large", _j(_ok(request_id="h", pad="x" * 70000)), "payload_too_large", False),
        ("execute without arm", _j(_ok(request_id="h", execute=True)), "no_arm", True),
    ]
    return k


@pytest.fixture(scope="module")
def daemon(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("hostile")
    port, prefix = free_port(), f"hostile-{os.getpid()}"
    cfg = toml_config(tmp / "placebot.toml", port, prefix, "[security]\nrate_limit_per_s = 0\n")
    d = DaemonProcess(tmp, cfg)
    try:
        d.wait_for("READY=1", 180.0)
        yield d, port, prefix, tmp
    finally:
        assert d.stop() == 0, d.output()[-3000:]


def _rss_mb(pid: int) -> float:
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise AssertionError("no VmRSS")


def test_a_fuzz_of_10000_hostile_requests(daemon):
    d, port, prefix, tmp = daemon
    kinds = hostile_kinds()
    rng = random.Random(14)
    plan = [kinds[i % len(kinds)] for i in range(FUZZ_REQUESTS)]
    rng.shuffle(plan)
    sess = session(connect=[f"tcp/127.0.0.1:{port}"])
    wrong: list[tuple[str, dict]] = []
    lost = 0
    t0 = time.monotonic()
    try:
        time.sleep(0.5)
        for start in range(0, len(plan), IN_FLIGHT):
            batch = plan[start : start + IN_FLIGHT]
            handlers = [sess.get(f"{prefix}/place", payload=p, timeout=30.0) for _, p, _, _ in batch]
            for (kind, _, code, echoed), h in zip(batch, handlers, strict=True):
                replies = [loads(r.ok.payload.to_bytes()) for r in h if r.ok is not None]
                if len(replies) != 1:
                    lost += 1
                    continue
                r = replies[0]
                got = r.get("error", {}).get("code")
                if got != code or (echoed and r["request_id"] != "h") or (not echoed and r["request_id"] is not None):
                    wrong.append((kind, r))
    finally:
        sess.close()
    elapsed = time.monotonic() - t0
    print(f"{FUZZ_REQUESTS} hostile requests of {len(kinds)} kinds in {elapsed:.1f} s; lost {lost}; wrong {len(wrong)}")
    assert lost == 0 and wrong == [], wrong[:5]
    assert elapsed < 60.0
    log_bytes = os.path.getsize(tmp / "daemon.log")
    print(f"daemon log after the fuzz: {log_bytes} bytes")
    assert log_bytes < 200_000 and "Traceback" not in d.output()


def test_1000_client_sessions_with_4_kb_payloads_keep_memory_flat(daemon):
    d, port, prefix, _ = daemon
    payload = dumps({"request_id": "leak", "object": "plate", "area": "rack-1", "pad": "x" * 4100})
    assert len(payload) > 4096

    def one() -> None:
        s = session(connect=[f"tcp/127.0.0.1:{port}"])
        try:
            replies = list(s.get(f"{prefix}/place", payload=payload, timeout=10.0))
            assert loads(replies[0].ok.payload.to_bytes())["error"]["code"] == "bad_request"
        finally:
            s.close()

    with ThreadPoolExecutor(SESSION_THREADS) as pool:  # sessions open and close 8 at a time
        list(pool.map(lambda _: one(), range(40)))  # warm-up: the daemon's first sessions allocate what stays
        rss0 = _rss_mb(d.proc.pid)
        t0 = time.monotonic()
        list(pool.map(lambda _: one(), range(LEAK_SESSIONS)))
    growth = _rss_mb(d.proc.pid) - rss0
    print(
        f"{LEAK_SESSIONS} client sessions with {len(payload)} B payloads in {time.monotonic() - t0:.1f} s: "
        f"daemon RSS {rss0:.0f} MB -> {rss0 + growth:.0f} MB ({growth:+.1f} MB)"
    )
    assert growth <= LEAK_LIMIT_MB
