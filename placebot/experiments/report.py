"""OUT/robot.md: Table V's layout, ours beside the paper's (pure: text from the summary)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from placebot.experiments.paper import TABLE_V, TABLE_V_AVERAGE


def _num(v: float | None, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


def _cells(ours: Mapping[str, Any] | None, paper: tuple[float, float, float] | None) -> list[str]:
    o = ours or {}
    p = paper or (None, None, None)
    return [
        _num(o.get("r0"), ".1f"),
        _num(p[0], ".1f"),
        _num(o.get("rank"), ".1f"),
        _num(o.get("p_stability"), ".0f"),
        _num(p[1], ".0f"),
        _num(o.get("p_preference"), ".0f"),
        _num(p[2], ".0f"),
        f"{o.get('placed', 0)}/{o.get('trials', 0)}",
    ]


def table_markdown(summary: Mapping[str, Any], models: Sequence[str], pairs: Sequence[str], header: str = "") -> str:
    """The Markdown report: per model, a row per pair and the average row, with our R0, the
    placed candidate's model rank, P_s and P_p [%] beside the paper's."""
    lines = [header.rstrip() + "\n"] if header else []
    for m in models:
        per = summary["per_pair"].get(m, {})
        lines += [
            f"### {m.upper()}",
            "",
            (
                "| environment | object | R0 | paper R0 | rank placed | P_s % | paper P_s % | P_p % | paper P_p % "
                "| placed/trials |"
            ),
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for pair in pairs:
            obj, _, area = pair.partition(":")
            lines.append("| " + " | ".join([area, obj, *_cells(per.get(pair), TABLE_V.get(m, {}).get(pair))]) + " |")
        avg = summary["average"].get(m)
        lines.append("| **average** | | " + " | ".join(_cells(avg, TABLE_V_AVERAGE.get(m))) + " |")
        failed = (avg or {}).get("failed", 0)
        lines += [
            "",
            f"{failed} trial(s) without a successful placement (left out of R0 and rank)."
            if failed
            else "Every trial ended with a successful placement.",
            "",
        ]
    return "\n".join(lines) + "\n"
