"""Plots of a study: mean R0 and Pre@5 by method and scenario, ours beside the paper's."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from placebot.evaluation import paper  # noqa: E402
from placebot.evaluation.tables import COLUMNS, column_name, mean_of, select  # noqa: E402
from placebot.io.atomic import write_bytes_atomic  # noqa: E402


def _save(fig, path: Path) -> Path:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    return write_bytes_atomic(path, buf.getvalue())


def plot_metrics(records: list[dict], out: str | Path) -> list[Path]:
    """``r0_by_method.png`` and ``pre5_by_method.png``: one bar per column of Table IV (ours,
    and the paper's where it has one)."""
    cols = [(m, s) for m, s in COLUMNS if select(records, m, s) and mean_of(select(records, m, s))[2] > 0]
    names = [column_name(m, s) for m, s in cols]
    ours = [mean_of(select(records, m, s)) for m, s in cols]
    ref = [paper.TABLE4_AVERAGE.get(n) for n in names]
    ref = [
        r if r is not None else (paper.TABLE3[n.split("/")[0]] if n == "joint/NENO" else None)
        for r, n in zip(ref, names)
    ]
    paths = []
    for idx, fname, ylabel, log in (
        (0, "r0_by_method.png", "mean R0 (lower is better)", True),
        (1, "pre5_by_method.png", "mean Pre@5 (higher is better)", False),
    ):
        fig, ax = plt.subplots(figsize=(max(6.0, 0.75 * len(cols) + 2), 4.0))
        x = np.arange(len(cols))
        ax.bar(x - 0.2, [o[idx] for o in ours], 0.4, label="placebot", color="#2b6cb0")
        ax.bar(x + 0.2, [r[idx] if r else 0 for r in ref], 0.4, label="paper", color="#bbbbbb")
        for i, r in enumerate(ref):
            if r is None:
                ax.text(x[i] + 0.2, 0, "n/a", ha="center", va="bottom", fontsize=7)
        ax.set_xticks(x, names, rotation=35, ha="right", fontsize=8)
        ax.set_ylabel(ylabel)
        if log:
            ax.set_yscale("log")
        else:
            ax.set_ylim(0, 1.05)
        ax.legend(fontsize=8)
        ax.set_title(
            f"{ylabel.split(' (')[0]} over {ours[0][2] if ours else 0} test pairs, by method and scenario", fontsize=9
        )
        paths.append(_save(fig, Path(out) / fname))
    return paths
