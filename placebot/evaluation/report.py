"""Writing a study's report: ``report.json`` (every number), ``scores.npz`` (the scores of every
ranked test candidate and the labels, so that anyone can recompute R0 and Pre@5),
``report.md`` (the tables beside the paper's), and checking a report against its scores."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from placebot import __version__
from placebot.evaluation import paper
from placebot.evaluation.errors import EvaluationError
from placebot.evaluation.metrics import precision_at, r0
from placebot.evaluation.runner import StudyResult
from placebot.evaluation.tables import COLUMNS, column_name, grouped, mean_of, orderings, select
from placebot.io.atomic import write_npz_atomic, write_text_atomic

REPORT_FORMAT = 1


def _fmt(v: float | None, digits: int) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def _pair_cell(r0v: float | None, p5: float | None) -> str:
    return f"{_fmt(r0v, 1)} / {_fmt(p5, 2)}"


def report_dict(res: StudyResult) -> dict:
    cfg = res.config
    cols = {}
    for m, s in COLUMNS:
        recs = select(res.records, m, s)
        if recs:
            a, p5, n = mean_of(recs)
            cols[column_name(m, s)] = {"r0": a, "pre5": p5, "pairs": n, "unavailable": [r["pair"] for r in recs if not r["available"]]}
    return {
        "format": REPORT_FORMAT, "placebot": __version__, "data_digest": res.data_digest,
        "config": {"pairs": [p.key for p in cfg.pairs], "scenarios": list(cfg.scenarios), "methods": list(cfg.methods),
                   "grid_C": list(cfg.grid_C), "grid_shared": [list(g) for g in cfg.grid_shared], "tol": cfg.tol,
                   "random_draws": cfg.random_draws, "seed": cfg.seed},
        "tie_rule": "scores sorted high to low; equal scores keep the pair file's candidate order",
        "averages": cols,
        "selection": res.selection,
        "timings_s": res.timings,
        "orderings": [{"expectation": t, "holds": v} for t, v in orderings(res.records)],
        "records": res.records,
        "scores_file": "scores.npz",
    }


def _table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def report_markdown(res: StudyResult, rep: dict) -> str:
    recs = res.records
    L = ["# Placing study report", "",
         f"placebot {__version__}; data digest `{res.data_digest}`; {len(res.config.pairs)} test pairs; "
         f"every cell is **R0 / Pre@5** (R0: rank of the first valid placement, 1 is best; Pre@5: valid among the "
         f"top five). Ours first, the paper's in brackets. Ties: {rep['tie_rule']}. Hyper-parameters were chosen on "
         f"training splits only (leave-one-task-out, NENO rule); the test splits were used for nothing but these numbers.", ""]
    # Table II
    t2 = [("chance", None, "all", "chance")] + [("independent", "SESO", g, g) for g in ("contact", "caging", "signature", "all")]
    row = []
    for m, s, f, name in t2:
        a, p5, n = mean_of(select(recs, m, s, f))
        pr = paper.TABLE2[name]
        row.append(f"{_pair_cell(a, p5)} ({pr[0]} / {pr[1]:.2f})")
    if any(select(recs, "independent", "SESO", "contact")):
        L += ["## Table II: features (SESO, independent SVM)", "", _table(["chance", "contact", "caging", "signature", "all"], [row]), ""]
    # Table III
    row, have = [], False
    for m, s in (("chance", None), ("joint", "NENO"), ("independent", "NENO"), ("shared", "NENO")):
        a, p5, n = mean_of(select(recs, m, s))
        have |= n > 0 and m != "chance"
        pr = paper.TABLE3[m]
        row.append(f"{_pair_cell(a, p5)} ({pr[0]} / {pr[1]:.2f})")
    if have:
        L += ["## Table III: learning methods (NENO)", "", _table(["chance", "joint", "independent", "shared"], [row]), ""]
    # Table IV
    cols = [(m, s) for m, s in COLUMNS if select(recs, m, s)]
    header = ["", ""] + [column_name(m, s) for m, s in cols]
    for by, title, ref in (("area", "environment-wise, averaged over the objects", paper.TABLE4_BY_AREA),
                           ("object", "object-wise, averaged over the environments", paper.TABLE4_BY_OBJECT)):
        g = {c: grouped(recs, *c, by=by) for c in cols}
        keys = []
        for r in recs:
            if r[by] not in keys:
                keys.append(r[by])
        rows = []
        for k in keys:
            members = sorted({r["object" if by == "area" else "area"] for r in recs if r[by] == k})
            cells = []
            for c in cols:
                a, p5, n = g[c].get(k, (None, None, 0))
                pr = ref.get(k, {}).get(column_name(*c))
                cells.append(_pair_cell(a, p5) + (f" ({_pair_cell(*pr)})" if pr else ""))
            rows.append([k, ", ".join(members)] + cells)
        avg = []
        for c in cols:
            a, p5, n = mean_of(select(recs, *c))
            pr = paper.TABLE4_AVERAGE.get(column_name(*c))
            avg.append("**" + _pair_cell(a, p5) + "**" + (f" ({_pair_cell(*pr)})" if pr else ""))
        rows.append(["**Average**", "over pairs"] + avg)
        L += [f"## Table IV, {title}", "", _table(header, rows), ""]
    # per pair
    rows = []
    for p in res.config.pairs:
        cells = []
        for c in cols:
            rr = [r for r in select(recs, *c) if r["pair"] == p.key]
            cells.append(_pair_cell(rr[0].get("r0"), rr[0].get("pre5")) if rr and rr[0]["available"] else "-")
        n_valid = next(r["valid"] for r in recs if r["pair"] == p.key)
        n_c = next(r["candidates"] for r in recs if r["pair"] == p.key)
        rows.append([p.key, f"{n_valid}/{n_c}"] + cells)
    L += ["## Every test pair", "", "(valid / collision-free test candidates, then R0 / Pre@5 per column; '-': "
          "no training pair in that scenario, the paper's '-')", "",
          _table(["pair", "valid"] + [column_name(*c) for c in cols], rows), ""]
    # expectations
    L += ["## The paper's expectations, checked on these numbers", ""]
    for o in rep["orderings"]:
        mark = {True: "holds", False: "**does not hold**", None: "not measured"}[o["holds"]]
        L.append(f"- {o['expectation']}: {mark}")
    L += ["", "## Hyper-parameters (chosen on training splits)", ""]
    for m, sel in res.selection.items():
        L.append(f"- {m}: chose {sel['chosen']} from " + ", ".join(
            f"{g['hyper']} (Pre@5 {g['mean_pre5_train']:.2f}, R0 {g['mean_r0_train']:.1f})" for g in sel["grid"]))
    L += ["", "## Timings", ""] + [f"- {k}: {v:.1f} s" for k, v in res.timings.items()]
    L += ["", "Plots: `r0_by_method.png`, `pre5_by_method.png`; pictures of top-5 placements: `top5_*.png`. "
          "A reading of these results beside the paper's is in `docs/study.md` of the repository.", ""]
    return "\n".join(L)


def write_report(res: StudyResult, out: str | Path) -> dict:
    """Write ``report.json``, ``scores.npz`` and ``report.md`` into ``out`` (atomically)."""
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    rep = report_dict(res)
    arrays = {f"scores/{k}": v for k, v in res.scores.items()} | {f"valid/{k}": v for k, v in res.labels.items()}
    write_npz_atomic(d / "scores.npz", **arrays)
    write_text_atomic(d / "report.json", json.dumps(rep, indent=1, default=_json_default) + "\n")
    write_text_atomic(d / "report.md", report_markdown(res, rep))
    return rep


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, tuple):
        return list(o)
    raise TypeError(f"not JSON serializable: {type(o).__name__}")


def recompute(report_dir: str | Path) -> list[str]:
    """Recompute every record's R0 and Pre@5 from ``scores.npz``; return the mismatches."""
    d = Path(report_dir)
    try:
        rep = json.loads((d / "report.json").read_text())
        z = np.load(d / "scores.npz", allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise EvaluationError(f"{str(d)!r} holds no readable report (report.json and scores.npz): {exc}") from exc
    bad = []
    with z:
        for rec in rep["records"]:
            if not rec["available"]:
                continue
            s, v = z[f"scores/{rec['scores_key']}"], z[f"valid/{rec['pair']}"]
            rows = s if s.ndim == 2 else s[None]
            a = float(np.mean([r0(x, v) for x in rows]))
            p5 = float(np.mean([precision_at(x, v, 5) for x in rows]))
            if abs(a - rec["r0"]) > 1e-9 or abs(p5 - rec["pre5"]) > 1e-9:
                bad.append(f"{rec['scores_key']}: report {rec['r0']}/{rec['pre5']}, recomputed {a}/{p5}")
    return bad
