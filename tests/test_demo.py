"""End to end: the console script builds, labels and pictures one pair, as `make demo` does."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest


@pytest.mark.slow
def test_demo_end_to_end(tmp_path):
    exe = Path(sys.executable).with_name("placebot")
    cmd = [str(exe)] if exe.exists() else [shutil.which("placebot") or "placebot"]
    r = subprocess.run(cmd + ["demo", "--out", str(tmp_path), "--pair", "martini:stemware-holder", "--workers", "2"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    lines = r.stdout.splitlines()
    assert lines[0] == "placebot demo: martini:stemware-holder (seed 0)"
    train = next(ln for ln in lines if ln.startswith("train"))
    candidates, free, stable, preferred, valid = map(int, train.split()[1:])
    assert candidates == 1800 and 0 < valid <= stable <= free <= candidates
    assert (tmp_path / "martini__stemware-holder__train.png").stat().st_size > 10_000
    assert (tmp_path / "dataset" / "summary.md").read_text().startswith("# Dataset summary")
