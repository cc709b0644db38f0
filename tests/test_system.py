"""The whole system as separate processes on loopback Zenoh: ``placebot serve`` (the daemon, with
the Viper s850 planner) and ``placebot sim`` (the simulated cell as the arm node)."""

import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from service_harness import DaemonProcess, ask, free_port, session, toml_config

from placebot.io.json_payload import loads
from placebot.labels.preferences import preferred
from placebot.shapes.registry import get_shape

pytestmark = pytest.mark.slow


def start_sim(tmp, cfg, ports, obj, area, factor):
    """The cell, connected to the daemon and to the test's session (``ports``): with gossip off
    (the secure default) a peer talks only to the peers it is linked to."""
    log = open(tmp / f"sim_{obj}.log", "w")
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "placebot.cli.main",
            "sim",
            "--config",
            str(cfg),
            "--object",
            obj,
            "--area",
            area,
            "--realtime-factor",
            str(factor),
            *[a for p in ports for a in ("--connect", f"tcp/127.0.0.1:{p}")],
            "--listen",
            f"tcp/127.0.0.1:{free_port()}",
        ],
        stdout=log,
        stderr=subprocess.STDOUT,
        env=dict(os.environ, PYTHONUNBUFFERED="1"),
    ), log


def wait_arm(s, prefix, proc, timeout_s=60.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        assert proc.poll() is None, "the cell exited while starting"
        if list(s.liveliness().get(f"{prefix}/arm/alive", timeout=1.0)):
            time.sleep(0.5)
            return
        time.sleep(0.1)
    raise AssertionError("the cell did not come up")


@pytest.fixture(scope="module")
def system(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("system")
    port, prefix = free_port(), f"pbsys-{os.getpid()}"
    cfg = toml_config(
        tmp / "placebot.toml",
        port,
        prefix,
        '[arm]\ndriver = "zenoh"\n[ranking]\npreload = ["plate:rack-1"]\ndefault_top_k = 10\n'
        "[planning]\nmax_attempts = 10\n",
    )
    d = DaemonProcess(tmp, cfg)
    d.wait_for("READY=1")
    sport = free_port()
    s = session(listen=[f"tcp/127.0.0.1:{sport}"], connect=[f"tcp/127.0.0.1:{port}"])
    yield tmp, cfg, d, s, prefix, (port, sport)
    s.close()
    assert d.stop() == 0


def test_a_plate_is_placed_in_rack_1_and_judged_in_the_cell(system):
    tmp, cfg, d, s, prefix, port = system
    sim, log = start_sim(tmp, cfg, port, "plate", "rack-1", 0)
    try:
        wait_arm(s, prefix, sim)
        r = ask(s, prefix, {"request_id": "p1", "object": "plate", "area": "rack-1", "execute": True}, 120)
        assert r["outcome"] == "placed", r
        ex = r["execution"]
        assert [st["name"] for st in ex["steps"]][0] == "approach" and ex["steps"][-1]["name"] == "retreat"
        assert (
            r["timings_s"]["plan_s"] > 0 and r["timings_s"]["to_first_trajectory_s"] > r["timings_s"]["to_planning_s"]
        )
        # verified two at a time in rank order (verify.batch = 2), up to the batch of the chosen one
        verified = [c["verify"] is not None for c in r["candidates"]]
        n = sum(verified)
        assert verified == [True] * n + [False] * (len(verified) - n) and n % 2 == 0 and n >= r["chosen"]["rank"]
        assert r["chosen"]["verify"]["stable"] and r["chosen"]["verify"]["preferred"]
        deadline, truth = time.monotonic() + 30, {}
        while time.monotonic() < deadline:
            truth = loads(list(s.get(f"{prefix}/sim/ground_truth", timeout=5))[0].ok.payload.to_bytes())
            if truth["outcome"]["state"] == "settled":
                break
            time.sleep(0.1)
        o = truth["outcome"]
        assert o["state"] == "settled" and o["stable"] and o["preferred"], o
        # the judgement agrees with the pair's rule applied to the rest pose in the area frame
        T_area_object = np.array(truth["T_area_object"])
        assert preferred(get_shape("plate", "object"), get_shape("rack-1", "area"), T_area_object[None])[0]
        # the object came to rest near where the daemon said it would put it
        assert (
            np.linalg.norm(np.array(truth["T_base_object"])[:3, 3] - np.array(r["chosen"]["T_base_object"])[:3, 3])
            < 0.03
        )
    finally:
        sim.terminate()
        assert sim.wait(20) == 0
        log.close()


def test_killing_the_arm_node_mid_motion_is_arm_lost(system):
    tmp, cfg, d, s, prefix, port = system
    sim, log = start_sim(tmp, cfg, port, "plate", "rack-1", 1.0)  # real time: the motion takes seconds
    try:
        wait_arm(s, prefix, sim)
        out = {}

        def request():
            out["r"] = ask(s, prefix, {"request_id": "k1", "object": "plate", "area": "rack-1", "execute": True}, 120)
            out["t"] = time.monotonic()

        t = threading.Thread(target=request)
        stages = []
        sub = s.declare_subscriber(
            f"{prefix}/status", lambda smp: stages.append(loads(smp.payload.to_bytes()).get("stage"))
        )
        t.start()
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and "execute" not in stages:  # wait for the motion to start
            time.sleep(0.02)
        sub.undeclare()
        assert "execute" in stages, stages
        time.sleep(0.3)
        t_kill = time.monotonic()
        sim.kill()  # no shutdown: the token and joint state just stop
        t.join(60)
        r = out["r"]
        assert r["error"]["code"] == "arm_lost", r
        assert r["request_id"] == "k1"
        assert out["t"] - t_kill < 1.0, f"the arm fault came {out['t'] - t_kill:.2f} s after the node died"
    finally:
        if sim.poll() is None:
            sim.kill()
        sim.wait(20)
        log.close()
    # the daemon keeps serving: no arm now, and it places again once a node is back
    r = ask(s, prefix, {"request_id": "after", "object": "plate", "area": "rack-1", "execute": True})
    assert r["error"]["code"] == "no_arm" and r["request_id"] == "after"
    sim, log = start_sim(tmp, cfg, port, "plate", "rack-1", 0)
    try:
        wait_arm(s, prefix, sim)
        r = ask(s, prefix, {"request_id": "again", "object": "plate", "area": "rack-1", "execute": True}, 120)
        assert r["outcome"] == "placed" and r["request_id"] == "again", r
    finally:
        sim.terminate()
        assert sim.wait(20) == 0
        log.close()
