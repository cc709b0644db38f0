"""Executors: the process pool and Ray run the same jobs to the same bytes."""

from __future__ import annotations

import pytest

from placebot.candidates.config import CandidateConfig
from placebot.dataset.build import build_dataset
from placebot.dataset.label import LabelSettings
from placebot.dataset.pairs import parse_pairs
from placebot.executors.errors import ExecutorError
from placebot.executors.process_pool import ProcessPoolExecutorBackend
from placebot.executors.registry import make_executor

SMALL = LabelSettings(candidates=CandidateConfig(num_locations=4))
PAIRS = parse_pairs("disc:flat,spoon:flat")


def _square(x: int, report=None) -> int:
    if report is not None:
        report("seen", x)
    if x < 0:
        raise ValueError(f"negative {x}")
    return x * x


@pytest.fixture(scope="session")
def ray_executor():
    """One local Ray instance for the whole test session (its start-up takes seconds)."""
    import sys

    import ray
    from ray import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # tests/ is not on the workers' path
    ex = make_executor("ray", workers=2)
    yield ex
    ex.close()
    assert not ray.is_initialized()


def test_unknown_executor_and_address_without_ray():
    with pytest.raises(ExecutorError, match=r"unknown executor 'dask'; valid: 'process', 'ray'"):
        make_executor("dask")
    with pytest.raises(ExecutorError, match=r"--address is for --executor ray"):
        make_executor("process", address="ray://head:10001")
    with pytest.raises(ExecutorError, match=r"workers must be an integer >= 1"):
        ProcessPoolExecutorBackend(-1)


@pytest.mark.parametrize("which", ["process", "ray"])
def test_results_progress_and_errors(which, ray_executor):
    ex = ray_executor if which == "ray" else ProcessPoolExecutorBackend(2)
    got, seen = {}, []
    ex.run(_square, [(k,) for k in range(5)], got.__setitem__, lambda *m: seen.append(m))
    assert got == {k: k * k for k in range(5)}
    assert sorted(seen) == [("seen", k) for k in range(5)]
    with pytest.raises(Exception, match="negative -3"):
        ex.run(_square, [(1,), (-3,)], lambda i, r: None)


def test_ray_build_equals_process_build_byte_for_byte(tmp_path, ray_executor):
    a, b = tmp_path / "process", tmp_path / "ray"
    build_dataset(a, PAIRS, ("train",), seed=0, workers=2, settings=SMALL, show_progress=False)
    log = build_dataset(b, PAIRS, ("train",), seed=0, settings=SMALL, show_progress=False, executor=ray_executor)["run"]
    assert log["executor"].startswith("ray (2 CPUs, local)") and log["built"] == 2
    files = sorted(p.name for p in a.iterdir() if p.name != "build_log.json")
    assert files == ["disc__flat__train.npz", "spoon__flat__train.npz", "summary.json", "summary.md"]
    for f in files:
        assert (a / f).read_bytes() == (b / f).read_bytes(), f
    # resumable: a second Ray build skips both files
    again = build_dataset(b, PAIRS, ("train",), seed=0, settings=SMALL, show_progress=False, executor=ray_executor)
    assert again["run"]["built"] == 0 and again["run"]["skipped"] == 2
