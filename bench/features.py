"""Feature throughput: candidates per second on one core (issue 3's goal: 20,000/s, i.e. 1800
candidates in under 0.1 s), for an object of 1000 points and an area of 5000, the fast path
against the straightforward reference (``tests/features_reference.py``) in the same run.

    .venv/bin/python bench/features.py               # about two minutes
    .venv/bin/python bench/features.py --repeats 7

Per pair, 1800 distinct candidates: those ``generate_candidates`` keeps (collision-free and
lowered; 100 locations x 18 orientations each) for seeds 0, 1, 2, ... until there are 1800.
Times are CPU seconds of this one process (numpy and BLAS pinned to one thread), the median of
the repeats; the area's index is built once per pair beforehand (and timed on its own), as a
caller ranking many candidates in one area does. The loops compiled with numba are compiled
beforehand; what compiling costs is measured apart: the wall time of the first ``featurize``
call in a fresh process, with an empty numba cache (as in CI from a clean clone) and then with
the cache that call left. Prints a Markdown table and saves bench/results/features.json.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core: before numpy is imported

import argparse
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from placebot.candidates.generate import generate_candidates
from placebot.features import AreaIndex, FeatureConfig, featurize, point_clouds

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repo root: the test oracles in tests/
from placebot.io.atomic import write_json_atomic
from placebot.shapes.registry import get_shape
from tests.features_reference import featurize_reference

PAIRS = (("plate", "rack-1"), ("mug", "flat"), ("spoon", "pen-holder"), ("martini", "stemware-holder"))
CANDIDATES = 1800
COUNTS = np.r_[24:88]


def candidates(obj, area, n: int) -> np.ndarray:
    """``n`` distinct candidate placements (N,4,4): the kept ones of seeds 0, 1, 2, ..."""
    poses, seed = [], 0
    while sum(len(p) for p in poses) < n:
        poses.append(generate_candidates(obj, area, seed=seed).poses)
        seed += 1
    return np.concatenate(poses)[:n]


def cpu_median(repeats: int, fn, *args) -> float:
    """The median CPU time [s] of ``repeats`` calls ``fn(*args)``."""
    times = []
    for _ in range(repeats):
        t = time.process_time()
        fn(*args)
        times.append(time.process_time() - t)
    return statistics.median(times)


FIRST_CALL = """
import time
from placebot.features import FeatureConfig, featurize, point_clouds
from placebot.geometry.transforms import make_pose
from placebot.shapes.registry import get_shape
cfg = FeatureConfig()
op, ap = point_clouds(get_shape("mug", "object"), get_shape("flat", "area"), cfg, seed=0)
t = time.perf_counter()
featurize(op, ap, make_pose(t=[0.0, 0.0, 0.05]), cfg)
print(time.perf_counter() - t)
"""


def first_call_s() -> tuple[float, float]:
    """Wall time [s] of the first ``featurize`` call in a fresh process: with an empty numba
    cache (compiling), then with the cache it left."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        run = [sys.executable, "-c", FIRST_CALL]
        cold, warm = (
            float(subprocess.run(run, env=env, check=True, capture_output=True, text=True).stdout) for _ in range(2)
        )
    return cold, warm


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5, help="runs of the fast path per pair (median)")
    ap.add_argument("--reference-repeats", type=int, default=3, help="runs of the reference per pair (median)")
    args = ap.parse_args()
    cfg = FeatureConfig()
    jit_cold_s, jit_warm_s = first_call_s()
    print(
        f"  first featurize call: {jit_cold_s:.2f} s with an empty numba cache, {jit_warm_s:.2f} s cached",
        file=sys.stderr,
    )
    rows = []
    for o, a in PAIRS:
        obj, area = get_shape(o, "object"), get_shape(a, "area")
        poses = candidates(obj, area, CANDIDATES)
        op, apts = point_clouds(obj, area, cfg, seed=0)
        index_s = cpu_median(args.repeats, AreaIndex.build, apts, cfg.contact_cell_m)
        index = AreaIndex.build(apts, cfg.contact_cell_m)
        fast = featurize(op, apts, poses, cfg, index)
        ref = featurize_reference(op, apts, poses, cfg)
        same = bool(
            np.array_equal(fast[:, COUNTS], ref[:, COUNTS])
            and np.array_equal(fast == -1, ref == -1)
            and np.allclose(fast, ref, rtol=1e-6, atol=1e-5)
        )
        fast_s = cpu_median(args.repeats, featurize, op, apts, poses, cfg, index)
        ref_s = cpu_median(args.reference_repeats, featurize_reference, op, apts, poses, cfg)
        rows.append(
            {
                "pair": f"{o}:{a}",
                "candidates": len(poses),
                "rotations": len(np.unique(poses[:, :3, :3].reshape(-1, 9), axis=0)),
                "reference_cpu_s": ref_s,
                "reference_per_s": len(poses) / ref_s,
                "fast_cpu_s": fast_s,
                "fast_per_s": len(poses) / fast_s,
                "speedup": ref_s / fast_s,
                "index_build_cpu_s": index_s,
                "same_features": same,
                "bit_identical": bool(np.array_equal(fast, ref)),
                "max_abs_difference": float(np.abs(fast.astype(np.float64) - ref).max()),
            }
        )
        print(
            f"  {o}:{a}: reference {ref_s:.3f} s, fast {fast_s:.3f} s ({ref_s / fast_s:.1f}x), same: {same}",
            file=sys.stderr,
        )
    result = {
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"numpy {np.__version__}",
        "numba": numba.__version__,
        "repeats": args.repeats,
        "reference_repeats": args.reference_repeats,
        "first_call_empty_cache_s": jit_cold_s,
        "first_call_cached_s": jit_warm_s,
        "rows": rows,
    }
    out = Path(__file__).parent / "results"
    out.mkdir(exist_ok=True)
    write_json_atomic(out / "features.json", result)
    print(
        f"Feature throughput, one core ({result['machine']}, {result['date']}), CPU s, median of "
        f"{args.repeats} (reference: {args.reference_repeats}):\n"
    )
    print(
        "| pair | candidates | reference CPU s | reference / s | fast CPU s | fast / s | speed-up | index build CPU s |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['pair']} | {r['candidates']} | {r['reference_cpu_s']:.3f} | {r['reference_per_s']:.0f} | "
            f"{r['fast_cpu_s']:.3f} | {r['fast_per_s']:.0f} | {r['speedup']:.1f} | {r['index_build_cpu_s']:.3f} |"
        )
    print(
        f"\nFirst featurize call in a fresh process (wall s): {jit_cold_s:.2f} with an empty numba cache, "
        f"{jit_warm_s:.2f} with it filled."
    )
    return 0 if all(r["same_features"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
