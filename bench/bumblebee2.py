"""De-interleaving and debayering one Bumblebee2 frame: a 1024x768 RAW16 pair (random bytes,
seed 0, GRBG tile) into two RGB images with drivers.bumblebee2.images.pair_images, and mono.

    .venv/bin/python bench/bumblebee2.py [--repeats 200] [--no-save]

Median and p90 of ``--repeats`` calls, OpenCV on one thread and on its default thread count:
wall time (``time.perf_counter``) and, on one thread, the process's CPU time
(``time.process_time``), which a shared machine's queue for the CPU does not inflate. Writes bench/results/bumblebee2.json (unless ``--no-save``).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import cv2
import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from drivers.bumblebee2.images import pair_images
from placebot.io.atomic import write_json_atomic

W, H = 1024, 768


def timed(fn, repeats: int, clock=time.perf_counter) -> tuple[float, float]:
    """Median and p90 [ms] of ``repeats`` calls on ``clock``."""
    fn()
    ts = []
    for _ in range(repeats):
        t0 = clock()
        fn()
        ts.append((clock() - t0) * 1000)
    return float(np.median(ts)), float(np.percentile(ts, 90))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=200)
    ap.add_argument("--no-save", action="store_true")
    args = ap.parse_args()
    raw = np.random.default_rng(0).integers(0, 256, size=(H, 2 * W), dtype=np.uint8)
    res = {
        "machine": f"{platform.node()} {platform.machine()}, {os.cpu_count()} cores",
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "load_average_at_start": [round(x, 1) for x in os.getloadavg()],
        "opencv": cv2.__version__,
    }
    threads = cv2.getNumThreads()
    runs = (("1 thread, CPU time", 1, time.process_time), ("1 thread, wall", 1, time.perf_counter))
    runs += ((f"{threads} threads, wall", threads, time.perf_counter),)
    for label, n, clock in runs:
        cv2.setNumThreads(n)
        rgb = timed(lambda: pair_images(raw, W, H, "GRBG", "right"), args.repeats, clock)
        mono = timed(lambda: pair_images(raw, W, H, None, "right"), args.repeats, clock)
        res[label] = {"rgb_ms": [round(x, 3) for x in rgb], "mono_ms": [round(x, 3) for x in mono]}
        print(f"| {label} | {rgb[0]:.2f} ms (p90 {rgb[1]:.2f}) | {mono[0]:.2f} ms (p90 {mono[1]:.2f}) | <= 10 ms |")
    print(res["machine"], res["date"], "load", res["load_average_at_start"])
    if not args.no_save:
        write_json_atomic(REPO / "bench" / "results" / "bumblebee2.json", res)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
