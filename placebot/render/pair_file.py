"""A picture of a built pair file: some of its valid, stable-but-not-preferred and unstable
placements at their rest poses."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from placebot.dataset.pairs import Pair
from placebot.render.placements import render_placements
from placebot.shapes.registry import get_shape


def pick_examples(valid: np.ndarray, stable: np.ndarray, per_class: int = 4) -> list[tuple[int, str]]:
    """Up to ``per_class`` indices of valid, stable-not-preferred and unstable placements."""
    out: list[tuple[int, str]] = []
    for mask, lab in ((valid, "valid"), (stable & ~valid, "stable"), (~stable, "unstable")):
        idx = np.flatnonzero(mask)
        if len(idx) > per_class:  # spread over the list, not the first few of one location
            idx = idx[np.linspace(0, len(idx) - 1, per_class).round().astype(int)]
        out += [(int(i), lab) for i in idx]
    return out


def render_pair_file(npz: Path, pair: Pair, png: Path, per_class: int = 4) -> Path | None:
    """A contact sheet of a pair file's valid, stable-not-preferred and unstable placements."""
    with np.load(npz) as z:
        rest, valid, stable = z["rest_poses"], z["valid"], z["stable"]
        trans, rot = z["translation_m"], z["rotation_rad"]
    ex = pick_examples(valid, stable, per_class)
    if not ex:
        return None
    obj, area = get_shape(pair.object, "object"), get_shape(pair.area, "area")
    captions = [f"#{i} {lab} moved {100 * trans[i]:.1f} cm {np.degrees(rot[i]):.0f} deg" for i, lab in ex]
    return render_placements(obj, area, rest[[i for i, _ in ex]], [lab for _, lab in ex], captions, png)
