"""End to end: `placebot demo` (what `make demo` runs) starts the daemon and the simulated cell
as processes on loopback Zenoh, places objects, and judges them in the cell."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest


@pytest.mark.slow
def test_demo_places_and_judges_in_the_simulated_cell(tmp_path):
    exe = Path(sys.executable).with_name("placebot")
    cmd = [str(exe)] if exe.exists() else [shutil.which("placebot") or "placebot"]
    # a plate lying on a table cannot be placed in its own grasp (the rim from the side): the daemon
    # chooses another, the cell is handed the plate in it, then the daemon places it
    r = subprocess.run(
        cmd + ["demo", "--out", str(tmp_path), "--place", "plate:flat"], capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    lines = r.stdout.splitlines()
    assert lines[0].startswith("placebot demo: daemon and simulated cell on tcp/127.0.0.1:")
    assert lines[1].startswith("plate:flat: placed rank ") and ", held in grasp rim-az" in lines[1]
    assert "came to rest stable and preferred" in lines[1]
    assert lines[-1].startswith("all processes stopped cleanly")
    summary = json.loads((tmp_path / "demo.json").read_text())
    assert summary[0]["ok"] and summary[0]["stable"] and summary[0]["preferred"]
    saved = json.loads((tmp_path / "plate__flat_reply.json").read_text())
    assert saved["reply"]["outcome"] == "placed" and saved["ground_truth"]["outcome"]["state"] == "settled"
    assert summary[0]["grasp"] == saved["reply"]["execution"]["grasp"] == saved["reply"]["plan"]["grasp"] != "rim"
    steps = [s["name"] for s in saved["reply"]["execution"]["steps"]]
    assert steps[0] == "approach" and "release" in steps and steps[-1] == "retreat"
    assert (tmp_path / "plate__flat.png").stat().st_size > 10_000


def test_demo_refuses_unknown_pairs(tmp_path):
    from placebot.cli.main import main

    assert main(["demo", "--out", str(tmp_path), "--place", "plate:hook"]) == 2
