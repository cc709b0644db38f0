"""Writing a study's report: ``report.json`` (every number), ``scores.npz`` (the scores of every
ranked test candidate and the labels, so that anyone can recompute R0 and Pre@5),
``report.md`` (the tables beside the paper's), and checking a report against its scores."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from placebot import __version__
from placebot.evaluation import paper
from placebot.evaluation.diagnostics import TILTS_DEG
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
            cols[column_name(m, s)] = {
                "r0": a,
                "pre5": p5,
                "pairs": n,
                "unavailable": [r["pair"] for r in recs if not r["available"]],
            }
    return {
        "format": REPORT_FORMAT,
        "placebot": __version__,
        "data_digest": res.data_digest,
        "config": {
            "pairs": [p.key for p in cfg.pairs],
            "scenarios": list(cfg.scenarios),
            "methods": list(cfg.methods),
            "grid_C": list(cfg.grid_C),
            "grid_shared": [list(g) for g in cfg.grid_shared],
            "tol": cfg.tol,
            "random_draws": cfg.random_draws,
            "seed": cfg.seed,
        },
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
    L = [
        "# Placing study report",
        "",
        f"placebot {__version__}; data digest `{res.data_digest}`; {len(res.config.pairs)} test pairs; "
        f"every cell is **R0 / Pre@5** (R0: rank of the first valid placement, 1 is best; Pre@5: valid among the "
        f"top five). Ours first, the paper's in brackets. Ties: {rep['tie_rule']}. Hyper-parameters were chosen on "
        f"training splits only (leave-one-task-out, NENO rule); the test splits were used for nothing but these numbers.",
        "",
    ]
    # Table II
    t2 = [("chance", None, "all", "chance")] + [
        ("independent", "SESO", g, g) for g in ("contact", "caging", "signature", "all")
    ]
    row = []
    for m, s, f, name in t2:
        a, p5, n = mean_of(select(recs, m, s, f))
        pr = paper.TABLE2[name]
        row.append(f"{_pair_cell(a, p5)} ({pr[0]} / {pr[1]:.2f})")
    if any(select(recs, "independent", "SESO", "contact")):
        L += [
            "## Table II: features (SESO, independent SVM)",
            "",
            _table(["chance", "contact", "caging", "signature", "all"], [row]),
            "",
        ]
    # Table III
    row, have = [], False
    for m, s in (("chance", None), ("joint", "NENO"), ("independent", "NENO"), ("shared", "NENO")):
        a, p5, n = mean_of(select(recs, m, s))
        have |= n > 0 and m != "chance"
        pr = paper.TABLE3[m]
        row.append(f"{_pair_cell(a, p5)} ({pr[0]} / {pr[1]:.2f})")
    if have:
        L += [
            "## Table III: learning methods (NENO)",
            "",
            _table(["chance", "joint", "independent", "shared"], [row]),
            "",
        ]
    # Table IV
    cols = [(m, s) for m, s in COLUMNS if select(recs, m, s)]
    header = ["", ""] + [column_name(m, s) for m, s in cols]
    for by, title, ref in (
        ("area", "environment-wise, averaged over the objects", paper.TABLE4_BY_AREA),
        ("object", "object-wise, averaged over the environments", paper.TABLE4_BY_OBJECT),
    ):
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
    L += [
        "## Every test pair",
        "",
        "(valid / collision-free test candidates, then R0 / Pre@5 per column; '-': "
        "no training pair in that scenario, the paper's '-')",
        "",
        _table(["pair", "valid"] + [column_name(*c) for c in cols], rows),
        "",
    ]
    L += diagnostics_markdown(res, cols)
    # expectations
    L += ["## The paper's expectations (and issue 16's goals), checked on these numbers", ""]
    for o in rep["orderings"]:
        mark = {True: "holds", False: "**does not hold**", None: "not measured"}[o["holds"]]
        L.append(f"- {o['expectation']}: {mark}")
    L += ["", "## Reading: where and why ours differ from the paper's", ""] + reading(res)
    L += ["", "## Hyper-parameters (chosen on training splits)", ""]
    for m, sel in res.selection.items():
        L.append(
            f"- {m}: chose {sel['chosen']} from "
            + ", ".join(
                f"{g['hyper']} (Pre@5 {g['mean_pre5_train']:.2f}, R0 {g['mean_r0_train']:.1f})" for g in sel["grid"]
            )
        )
    L += ["", "## Timings", ""] + [f"- {k}: {v:.1f} s" for k, v in res.timings.items()]
    L += [
        "",
        "Plots: `r0_by_method.png`, `pre5_by_method.png`; pictures of top-5 placements: `top5_*.png`. "
        "A reading of these results beside the paper's is in `docs/study.md` of the repository.",
        "",
    ]
    return "\n".join(L)


def stable_pre5(res: StudyResult, rec: dict) -> float:
    """Pre@5 of a record's ranking counting every stable placement as a hit."""
    sc = res.scores[rec["scores_key"]]
    rows = sc if sc.ndim == 2 else sc[None]
    return float(np.mean([precision_at(x, res.stable[rec["pair"]], 5) for x in rows]))


def _top_tilt(res: StudyResult, rec: dict) -> str:
    sc = res.scores[rec["scores_key"]]
    s = sc[0] if sc.ndim == 2 else sc
    o = res.orientations.get(rec["pair"])
    if o is None:
        return ""
    return f"{TILTS_DEG[o[int(np.argsort(-s, kind='stable')[0])]]:.0f}"


def diagnostics_markdown(res: StudyResult, cols: list) -> list[str]:
    """Stable-only Pre@5 of every column, and the per-pair table of where each NENO ranking's
    first valid placement lands (with the tilt of its top placement)."""
    recs = res.records
    rows = []
    for c in cols:
        ok = [r for r in select(recs, *c) if r["available"] and r["pair"] in res.stable]
        if not ok:
            continue
        a, p5, n = mean_of(ok)
        rows.append([column_name(*c), _pair_cell(a, p5), f"{np.mean([stable_pre5(res, r) for r in ok]):.2f}", str(n)])
    L = [
        "## Diagnostics",
        "",
        "`orientation-prior/NENO` ranks by how often each of the 18 orientations was valid in the NENO training "
        "tasks (no geometry); `oracle-tilt/NENO` is independent/NENO with the candidates at the pair's preferred "
        "tilt (from its training split) moved first: diagnostics, not methods. `-raw`: voting by the paper's "
        "literal mean of raw scores, beside the standardised vote. Stable-only Pre@5 counts any stable placement "
        "in the top five as a hit.",
        "",
        _table(["column", "R0 / Pre@5 (valid)", "Pre@5 (stable only)", "pairs"], rows),
        "",
    ]
    neno = [
        c
        for c in (
            ("chance", None),
            ("orientation-prior", "NENO"),
            ("oracle-tilt", "NENO"),
            ("independent", "NENO"),
            ("independent-raw", "NENO"),
            ("shared", "NENO"),
            ("joint", "NENO"),
            ("boosted", "NENO"),
        )
        if select(recs, *c)
    ]
    rows = []
    for p in res.config.pairs:
        cells = []
        for c in neno:
            rr = [r for r in select(recs, *c) if r["pair"] == p.key]
            if not rr or not rr[0]["available"]:
                cells.append("-")
                continue
            tilt = _top_tilt(res, rr[0]) if c[0] != "chance" else ""
            cells.append(f"{rr[0]['r0']:.0f}" + (f" ({tilt})" if tilt else ""))
        pref = res.preferred_tilts.get(p.key)
        rows.append([p.key, "-" if pref is None else f"{pref:.0f}"] + cells)
    L += [
        "Where each NENO ranking's first valid placement lands (R0), with the tilt [deg] of its top-ranked "
        "placement in brackets; 'preferred' is the tilt valid most often in the pair's training split.",
        "",
        _table(["pair", "preferred tilt"] + [column_name(*c) for c in neno], rows),
        "",
    ]
    return L


def reading(res: StudyResult) -> list[str]:
    """A data-driven reading of the run: the gaps to the paper, whether what fails to transfer
    is stability or preference, and how rare the positives are. Every number is computed here."""
    recs, out = res.records, []
    # 1. the largest gaps to the paper, per column
    gaps = []
    for m, s in COLUMNS:
        name = column_name(m, s)
        pr = paper.TABLE4_AVERAGE.get(name) or (paper.TABLE3.get(m) if name == "joint/NENO" else None)
        a, p5, n = mean_of(select(recs, m, s))
        if pr and n:
            gaps.append((p5 - pr[1], name, p5, pr[1], a, pr[0]))
    if gaps:
        worse = [g for g in gaps if g[0] < -0.05]
        better = [g for g in gaps if g[0] > 0.05]
        out.append(
            "- Mean Pre@5 below the paper's by more than 0.05: "
            + (", ".join(f"{g[1]} {g[2]:.2f} vs {g[3]:.2f}" for g in sorted(worse)) or "none")
            + "; above it: "
            + (", ".join(f"{g[1]} {g[2]:.2f} vs {g[3]:.2f}" for g in sorted(better, reverse=True)) or "none")
            + "."
        )
    # 2. stability against preference: Pre@5 of the same rankings judged on the stable label only
    rows = []
    for m, s in COLUMNS:
        ok = [r for r in select(recs, m, s) if r["available"] and r["pair"] in res.stable]
        if not ok:
            continue
        st = []
        for r in ok:
            sc = res.scores[r["scores_key"]]
            rows_ = sc if sc.ndim == 2 else sc[None]
            st.append(float(np.mean([precision_at(x, res.stable[r["pair"]], 5) for x in rows_])))
        rows.append(f"{column_name(m, s)} {np.mean(st):.2f} stable / {np.mean([r['pre5'] for r in ok]):.2f} valid")
    if rows:
        out.append(
            "- Stability against preference (mean Pre@5 of the same rankings, counting a stable placement "
            "as a hit, then a valid one): " + "; ".join(rows) + ". Where a column finds stable placements "
            "well above chance but valid ones near chance, the models transfer stability and not the "
            "preferred orientation, which the per-pair rules change between tasks (e.g. a mug upright on a "
            "table but upside down in a rack)."
        )
    # 3. how rare positives are
    frac = {k: float(v.mean()) for k, v in res.labels.items() if len(v)}
    if frac:
        by_area: dict[str, list[float]] = {}
        for k, f in frac.items():
            by_area.setdefault(k.split(":")[1], []).append(f)
        out.append(
            "- Valid placements among the collision-free test candidates: "
            + ", ".join(f"{a} {100 * np.mean(v):.1f} %" for a, v in by_area.items())
            + f" (fewest: {min(frac, key=frac.get)} "
            f"{100 * min(frac.values()):.1f} %). The paper's chance R0 of 3.8-5.0 in the racks implies about a fifth "
            "of its rack candidates were valid; a task with a handful of positives teaches little that holds elsewhere."
        )
    out.append(
        "- Every candidate is lowered onto its support before it is labelled (docs/dataset.md), so the "
        "supporting-contact features, which tell resting from floating in the paper's data, carry less here "
        "(Table II's contact column)."
    )
    return out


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
    if hasattr(o, "to_json"):
        return o.to_json()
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
