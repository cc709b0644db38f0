"""Pictures of the top-5 test placements of a few pairs, rendered headless; valid ones green."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from placebot.dataset.pairs import Pair
from placebot.evaluation.metrics import ranking
from placebot.evaluation.study_data import cached_split
from placebot.render.placements import render_placements
from placebot.shapes.registry import get_shape

PREFERENCE = (("shared", "NENO"), ("independent", "NENO"), ("shared", "SESO"), ("independent", "SESO"))
"""Which ranking to picture: the first of these that the run has for the pair."""


def render_top5(data: str | Path, res, pairs: list[Pair], out: str | Path) -> list[Path]:
    paths = []
    for p in pairs:
        rec = next(
            (
                r
                for m, s in PREFERENCE
                for r in res.records
                if r["pair"] == p.key
                and r["method"] == m
                and r["scenario"] == s
                and r["features"] == "all"
                and r["available"]
            ),
            None,
        )
        if rec is None:
            continue
        d = cached_split(data, p, "test")
        top = ranking(res.scores[rec["scores_key"]])[:5]
        labels = ["valid" if d.valid[i] else ("stable" if d.stable[i] else "unstable") for i in top]
        captions = [f"#{k + 1} ({rec['method']} {rec['scenario']}): {lab}" for k, lab in enumerate(labels)]
        png = Path(out) / f"top5_{p.stem}.png"
        paths.append(
            render_placements(
                get_shape(p.object, "object"),
                get_shape(p.area, "area"),
                np.asarray(d.candidates.poses)[top],
                labels,
                captions,
                png,
                columns=5,
            )
        )
    return paths
