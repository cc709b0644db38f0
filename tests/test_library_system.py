"""A mesh object from the library, end to end: added once, ranked by name (from the cache),
planned in one of its antipodal grasps, handed over into the simulated cell's gripper and
placed through the daemon, then judged by the cell."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from service_harness import DaemonProcess, free_port, session, toml_config
from test_library import FAST, handled_box

from placebot.cli.main import main
from placebot.library.config import LibraryConfig
from placebot.library.entry import AddRequest
from placebot.library.store import Library
from placebot.shapes.library_shape import LIBRARY_ENV
from placebot.system.cell_client import ask_place, ground_truth, place_handing_over

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def library_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("lib")
    src = handled_box(tmp_path_factory.mktemp("mesh") / "handled.obj")
    Library(LibraryConfig(dir=root, **FAST)).add(AddRequest(name="handled", mesh=src, mass_kg=0.2))
    old = os.environ.get(LIBRARY_ENV)
    os.environ[LIBRARY_ENV] = str(root)  # the daemon and the cell started below inherit it
    yield root
    if old is None:
        os.environ.pop(LIBRARY_ENV, None)
    else:
        os.environ[LIBRARY_ENV] = old


def test_rank_a_library_object_by_name(library_dir, capsys):
    assert main(["rank", "--object", "handled", "--area", "flat", "--json", "--top", "3"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["object"] == "handled" and out["candidates"] > 0 and len(out["top"]) == 3


@pytest.mark.xfail(
    strict=True,
    reason="issue 17, open: with the retrained model every top-10 placement of this mesh on 'flat' fails to plan "
    "(its antipodal grasps bring the gripper's body within the 5 mm clearance of the table), and before that "
    "model the cell still reported the placed object 'held'",
)
def test_a_library_object_is_planned_handed_over_and_placed(library_dir, tmp_path):
    port, prefix = free_port(), f"pblib-{os.getpid()}"
    cfg = toml_config(
        tmp_path / "placebot.toml",
        port,
        prefix,
        '[arm]\ndriver = "zenoh"\n[ranking]\ndefault_top_k = 10\n[planning]\nmax_attempts = 10\n',
    )
    d = DaemonProcess(tmp_path, cfg)
    d.wait_for("READY=1", timeout_s=300)
    log = open(tmp_path / "sim.log", "w")
    sim = subprocess.Popen(
        [sys.executable, "-m", "placebot.cli.main", "sim", "--config", str(cfg), "--object", "handled"]
        + ["--area", "flat", "--realtime-factor", "0", "--connect", f"tcp/127.0.0.1:{port}"]
        + ["--listen", f"tcp/127.0.0.1:{free_port()}"],
        stdout=log,
        stderr=subprocess.STDOUT,
        env=dict(os.environ, PYTHONUNBUFFERED="1"),
    )
    s = session(listen=[f"tcp/127.0.0.1:{free_port()}"], connect=[f"tcp/127.0.0.1:{port}"])
    try:
        import time

        deadline = time.monotonic() + 90
        while not list(s.liveliness().get(f"{prefix}/arm/alive", timeout=1.0)):
            assert sim.poll() is None and time.monotonic() < deadline, (tmp_path / "sim.log").read_text()
            time.sleep(0.2)
        bad = ask_place(s, prefix, {"object": "handled", "area": "flat", "grasp": "nope", "plan": True}, 30)
        assert bad["error"]["code"] == "unknown_grasp" and "'ap00'" in bad["error"]["message"]
        planned, r = place_handing_over(
            s, prefix, {"request_id": "lib1", "object": "handled", "area": "flat", "execute": True}, 180
        )
        assert "error" not in planned, planned
        assert planned["plan"]["grasp"].startswith("ap")
        assert r.get("outcome") == "placed", r
        assert r["execution"]["grasp"] == planned["plan"]["grasp"]
        truth = ground_truth(s, prefix, 30)
        o = truth["outcome"]
        assert o["state"] == "settled" and o["stable"], o
        moved = np.linalg.norm(np.array(truth["T_base_object"])[:3, 3] - np.array(r["chosen"]["T_base_object"])[:3, 3])
        assert moved < 0.03
    finally:
        s.close()
        sim.terminate()
        assert sim.wait(20) == 0
        log.close()
        assert d.stop() == 0
