"""``placebot experiment robot``: the paper's robot experiments (Table V) on the simulated cell.

The protocol (the edge: processes, Zenoh sessions, files; the metrics, the perturbation and
the report are the pure modules next to this one):

1. **Models** (:mod:`placebot.experiments.models`): SESO is the shipped model, NENO a
   shared-sparsity model trained at run time per test pair on its NENO pairs (``--data``),
   saved under ``OUT/models/``.
2. **Daemon**: ``placebot serve`` on a free loopback port with the model (``[ranking]
   model``), ``default_top_k`` 10, the Viper s850 planner and the Zenoh arm; one daemon for
   all SESO trials, one per pair for NENO (the model changes). The area poses of its
   configuration stay nominal: every request carries the trial's perturbed ``T_base_area``.
3. **Trial** (pair p, trial t; the same for both models): the perturbation
   (:mod:`placebot.experiments.perturbation`) seeded by ``(seed, index of p among the 27
   study pairs, t)``: the area shifted by up to ±2 cm in x and y and turned by up to ±10°
   about its z, the arm's initial joints offset by up to ±5° each from the ready pose. The
   cell (``placebot sim``) is started with a per-trial TOML holding that area pose
   (``[areas.NAME] T_base_area``) and ``[sim] initial_joints_deg``. The grasp (``grasps``):
   with ``choose`` (the default, the paper's "kinematically feasible grasping points are
   pre-calculated"), a plan-only request ``{object, area, top_k: 10, plan: true, execute:
   false, grasp: "any", T_base_area}`` asks the daemon which placement and grasp it can carry
   out from the arm's joints, the object is handed over into the gripper in that grasp
   (``{prefix}/sim/hold``, what an operator does at a real cell), and the request
   ``{..., execute: true, grasp: NAME}`` places it; with ``own`` the object stays in its own
   grasp and only the executing request is sent. The daemon ranks, verifies (PyBullet), plans
   from the arm's joints and executes; the cell's ground truth is read once the released
   object settled; the cell is stopped (SIGTERM, exit 0 checked).
   Its final scene is saved as ``OUT/pictures/<model>__<pair>.png`` for trial 0.
4. **Attempts**: an attempt succeeds when the placement was carried out and judged stable
   and preferred by the cell. A failed attempt is followed by the next-ranked eligible
   placement, in a fresh cell, up to ``max_attempts`` (the request field
   :data:`EXCLUDE_FIELD` leaves the candidates already tried out). Within an attempt, when
   none of the top_k passes verification (``no_placement``: the daemon says to ask for more),
   the next top_k are asked for, leaving the first out, up to ``pages`` pages (3 by default:
   the best 30); nothing moves for those, so they do not count as attempts. Another error
   reply (planning failed), or ``no_placement`` on the last page, ends a trial.
5. **Outputs**: ``OUT/robot.json`` (the configuration, every trial with its seed,
   perturbation, attempts with a reply summary and the ground truth, and the summary),
   ``OUT/robot.md`` (Table V's layout, ours beside the paper's), ``OUT/pictures/``, the
   process logs and TOML files under ``OUT/logs/`` and ``OUT/configs/``.

Note that ranking and verification do not depend on the area's pose (they work in the
area's frame, with the daemon's fixed candidate seed): the trials of one pair and model
differ in planning and in what the cell makes of the motion, not in the chosen candidate.
"""

from __future__ import annotations

import json
import logging
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from placebot.dataset.pairs import STUDY_PAIRS, Pair, parse_pairs
from placebot.errors import choices
from placebot.experiments.errors import ExperimentError
from placebot.experiments.metrics import attempt_succeeded, summarize
from placebot.experiments.models import (
    MODEL_KINDS,
    NENO_HYPER,
    NENO_TOL,
    seso_model,
    train_neno_model,
)
from placebot.experiments.paper import TABLE_V_PAIRS
from placebot.experiments.perturbation import Perturbation, PerturbationBounds, perturb
from placebot.experiments.report import table_markdown
from placebot.io.atomic import check_writable_dir, write_json_atomic, write_text_atomic
from placebot.system.cell_client import ask_place, ground_truth, place_handing_over
from placebot.system.process import PlacebotProcess, free_port, wait_token
from placebot.validation import check_int, check_nonnegative, check_positive

log = logging.getLogger(__name__)

EXCLUDE_FIELD = "exclude_candidates"
"""The place-request field a retry needs: candidate indices the daemon must not choose."""

GRASP_MODES: tuple[str, ...] = ("choose", "own")
"""``choose``: the daemon chooses the grasp (plan-only request, hand-over, then execution);
``own``: the object is held in its own grasp throughout."""
READY_JOINTS_DEG: tuple[float, ...] = (0.0, -90.0, 180.0, 0.0, 90.0, 0.0)
"""The ready pose [deg] (``sim_backend.config.READY_JOINTS_DEG``)."""


def retries_supported() -> bool:
    """Whether the daemon's place request has :data:`EXCLUDE_FIELD`."""
    from placebot.service.protocol import REQUEST_FIELDS

    return EXCLUDE_FIELD in REQUEST_FIELDS


@dataclass(frozen=True)
class RobotExperimentConfig:
    """What to run: ``pairs`` ("object:area" keys among the study pairs, Table V's ten by
    default), ``trials`` per pair and model, ``models`` (``seso``, ``neno``), the run
    ``seed``, the cell's ``realtime_factor`` (0: as fast as possible), ``top_k`` per request,
    ``max_attempts`` per trial, the perturbation ``bounds``, ``request_timeout_s`` [s] per
    request, ``settle_timeout_s`` [s] to wait for the cell's judgement, ``grasps`` (one of
    :data:`GRASP_MODES`), and ``pages``: when none of an attempt's top_k passes verification
    (``no_placement``), the next top_k are asked for, up to this many pages (1: no more)."""

    pairs: tuple[str, ...] = TABLE_V_PAIRS
    trials: int = 5
    models: tuple[str, ...] = MODEL_KINDS
    seed: int = 0
    realtime_factor: float = 0.0
    top_k: int = 10
    max_attempts: int = 5
    bounds: PerturbationBounds = field(default_factory=PerturbationBounds)
    request_timeout_s: float = 180.0
    settle_timeout_s: float = 30.0
    grasps: str = "choose"
    pages: int = 3

    def __post_init__(self) -> None:
        if not isinstance(self.pairs, tuple) or not self.pairs:
            raise ExperimentError(f"RobotExperimentConfig.pairs must be a non-empty tuple of pairs, got {self.pairs!r}")
        for p in self.pairs:
            parse_pairs(p)  # an unknown or malformed pair is a DatasetError that lists the pairs
        if len(set(self.pairs)) != len(self.pairs):
            raise ExperimentError(f"RobotExperimentConfig.pairs has repeated pairs: {list(self.pairs)!r}")
        if not isinstance(self.models, tuple) or not self.models or any(m not in MODEL_KINDS for m in self.models):
            raise ExperimentError(
                f"RobotExperimentConfig.models must be one or more of {choices(MODEL_KINDS)}, got {self.models!r}"
            )
        if len(set(self.models)) != len(self.models):
            raise ExperimentError(f"RobotExperimentConfig.models has repeated kinds: {list(self.models)!r}")
        if self.grasps not in GRASP_MODES:
            raise ExperimentError(
                f"RobotExperimentConfig.grasps {self.grasps!r} is unknown; valid: {choices(GRASP_MODES)}"
            )
        check_int(self, "trials", 1, ExperimentError, maximum=1000)
        check_int(self, "seed", 0, ExperimentError, maximum=2**32 - 1)
        check_int(self, "top_k", 1, ExperimentError, maximum=20)
        check_int(self, "max_attempts", 1, ExperimentError, maximum=20)
        check_int(self, "pages", 1, ExperimentError, maximum=20)
        check_nonnegative(self, "realtime_factor", error=ExperimentError)
        check_positive(
            self, "request_timeout_s", "settle_timeout_s", error=ExperimentError, what="a positive number of seconds"
        )


def _toml_value(v: Any) -> str:
    return json.dumps(v)  # strings, numbers and (nested) lists of them read back as TOML


def daemon_toml(port: int, prefix: str, model: Path, preload: list[str], top_k: int, realtime_factor: float) -> str:
    """The daemon's configuration: loopback Zenoh, the Zenoh arm, ``model``, nominal areas."""
    margin_s = 5.0 if realtime_factor == 0 or realtime_factor >= 1 else 5.0 / realtime_factor
    return (
        f'[zenoh]\nlisten = ["tcp/127.0.0.1:{port}"]\nprefix = "{prefix}"\n'
        f'[arm]\ndriver = "zenoh"\ntrajectory_margin_s = {margin_s}\n'
        f"[ranking]\nmodel = {_toml_value(str(model))}\npreload = {_toml_value(preload)}\n"
        f"default_top_k = {top_k}\nmax_top_k = {max(top_k, 20)}\n"
        f"[planning]\nmax_attempts = 10\n"
    )


def cell_toml(prefix: str, pair: Pair, pert: Perturbation, realtime_factor: float) -> str:
    """The cell's configuration for one trial: the perturbed area pose and initial joints."""
    return (
        f'[zenoh]\nprefix = "{prefix}"\n'
        f'[areas.{pair.area}]\nshape = "{pair.area}"\nT_base_area = {_toml_value(pert.T_base_area.tolist())}\n'
        f'[sim]\nrealtime_factor = {realtime_factor}\nobject = "{pair.object}"\narea = "{pair.area}"\n'
        f"initial_joints_deg = {_toml_value(pert.initial_joints_deg.tolist())}\n"
    )


def reply_summary(reply: dict) -> dict[str, Any]:
    """What a trial keeps of a place reply: the outcome or error, the model, the chosen
    candidate, how many of the top_k passed verification, plan attempts and timings."""
    if "error" in reply:
        return {"error": reply["error"], "timings_s": reply.get("timings_s")}
    ch = reply.get("chosen") or {}
    verified = [
        c
        for c in reply.get("candidates", [])
        if (c.get("verify") or {}).get("stable") and (c.get("verify") or {}).get("preferred")
    ]
    return {
        "outcome": reply.get("outcome"),
        "ranking": reply.get("ranking"),
        "chosen": {k: ch.get(k) for k in ("rank", "candidate", "score", "verify", "T_area_object", "T_base_object")},
        "top_k": len(reply.get("candidates", [])),
        "verified_in_top_k": len(verified),
        "plan_attempts": (reply.get("execution") or {}).get("plan_attempts"),
        "grasp": (reply.get("execution") or reply.get("plan") or {}).get("grasp"),
        "timings_s": reply.get("timings_s"),
    }


def attempt_record(number: int, reply: dict, truth: dict, plan_reply: dict | None = None) -> dict[str, Any]:
    """One attempt: ``placed``, the cell's ``stable`` and ``preferred``, the chosen ``rank``,
    ``candidate`` and ``grasp``, ``success``, the reply summary (and the plan-only request's,
    when the grasp was chosen) and the ground truth."""
    placed = "error" not in reply and reply.get("outcome") == "placed"
    outcome = truth.get("outcome", {}) if placed else {}
    settled = outcome.get("state") == "settled"
    ch = reply.get("chosen") or {}
    rec = {
        "attempt": number,
        "placed": placed,
        "settled": settled,
        "stable": outcome.get("stable") if settled else None,
        "preferred": outcome.get("preferred") if settled else None,
        "moved_m": outcome.get("moved_m"),
        "turned_deg": outcome.get("turned_deg"),
        "rank": ch.get("rank") if placed else None,
        "candidate": ch.get("candidate") if placed else None,
        "grasp": (reply.get("execution") or {}).get("grasp") if placed else None,
        "reply": reply_summary(reply),
        "ground_truth": truth,
    }
    if plan_reply is not None:
        rec["plan_reply"] = reply_summary(plan_reply)
    rec["success"] = attempt_succeeded(rec)
    return rec


class _Daemon:
    """A daemon process and our Zenoh session to it."""

    def __init__(self, out: Path, tag: str, model: Path, preload: list[str], cfg: RobotExperimentConfig) -> None:
        from placebot.service.config import ZenohSettings
        from placebot.service.zenoh_session import open_session

        self.port, self.client_port = free_port(), free_port()
        self.prefix = f"placebot-exp-{os.getpid()}-{tag}"
        path = out / "configs" / f"daemon_{tag}.toml"
        write_text_atomic(path, daemon_toml(self.port, self.prefix, model, preload, cfg.top_k, cfg.realtime_factor))
        self.proc = PlacebotProcess(
            f"the daemon ({tag})", ["serve", "--config", str(path)], out / "logs" / f"daemon_{tag}.log"
        )
        self.session = None
        try:
            self.session = open_session(
                ZenohSettings(
                    listen=(f"tcp/127.0.0.1:{self.client_port}",),
                    connect=(f"tcp/127.0.0.1:{self.port}",),
                    prefix=self.prefix,
                )
            )
            wait_token(self.session, f"{self.prefix}/daemon/alive", self.proc, 180.0)
        except BaseException:
            self.close(check=False)
            raise

    def close(self, check: bool = True) -> None:
        if self.session is not None:
            self.session.close()
            self.session = None
        if check:
            self.proc.stop_checked()
        else:
            self.proc.stop()


def _run_attempt(
    d: _Daemon,
    out: Path,
    cfg: RobotExperimentConfig,
    pair: Pair,
    pert: Perturbation,
    model: str,
    trial: int,
    number: int,
    exclude: list[int],
    picture: Path | None,
) -> dict[str, Any]:
    tag = f"{model}__{pair.stem}__t{trial}"
    cell_cfg = out / "configs" / f"cell_{tag}.toml"
    write_text_atomic(cell_cfg, cell_toml(d.prefix, pair, pert, cfg.realtime_factor))
    args = [
        "sim",
        "--config",
        str(cell_cfg),
        "--connect",
        f"tcp/127.0.0.1:{d.port}",
        "--connect",
        f"tcp/127.0.0.1:{d.client_port}",
    ]
    if picture is not None:
        args += ["--final-picture", str(picture)]
    sim = PlacebotProcess(
        f"the simulated cell ({tag}, attempt {number})", args, out / "logs" / f"cell_{tag}_a{number}.log"
    )
    try:
        wait_token(d.session, f"{d.prefix}/arm/alive", sim, 60.0)
        time.sleep(0.5)  # the daemon sees the node's token and its first joint states
        req: dict[str, Any] = {
            "request_id": f"{tag}-a{number}",
            "object": pair.object,
            "area": pair.area,
            "top_k": cfg.top_k,
            "execute": True,
            "T_base_area": pert.T_base_area.tolist(),
        }
        if exclude:
            req[EXCLUDE_FIELD] = list(exclude)
        skipped: list[int] = []  # candidates of the pages that had no verified placement
        for page in range(1, cfg.pages + 1):
            if skipped:
                req[EXCLUDE_FIELD] = list(exclude) + skipped
            planned = None
            if cfg.grasps == "choose":
                planned, reply = place_handing_over(d.session, d.prefix, req, cfg.request_timeout_s, d.proc)
            else:
                reply = ask_place(d.session, d.prefix, req, cfg.request_timeout_s, d.proc)
            if reply.get("error", {}).get("code") != "no_placement" or page == cfg.pages:
                break
            # none of this page's top_k verified: the next top_k, as an operator told "ask for more" would
            listed = ask_place(
                d.session,
                d.prefix,
                req | {"request_id": f"{tag}-a{number}-page{page}", "verify": False, "execute": False, "plan": False},
                cfg.request_timeout_s,
                d.proc,
            )
            skipped += [c["candidate"] for c in listed.get("candidates", [])]
        truth = ground_truth(d.session, d.prefix, cfg.settle_timeout_s) if "error" not in reply else {}
    except BaseException:
        sim.stop()
        raise
    rec = attempt_record(number, reply, truth, planned)
    rec["pages"] = page
    rec["skipped_candidates"] = skipped
    if rec["rank"] is not None:  # the reply ranks among the candidates left; every one left out ranked above
        rec["rank_among_remaining"] = rec["rank"]
        rec["rank"] += len(exclude) + len(skipped)
    code = sim.stop(60.0)
    if code != 0:  # the attempt's result stands; the cell's exit is recorded, not fatal to the run
        log.warning("%s exited with code %d after its attempt:\n%s", sim.name, code, sim.tail())
        rec["cell_exit_code"] = code
    return rec


def _run_trial(d: _Daemon, out: Path, cfg: RobotExperimentConfig, pair: Pair, model: str, trial: int) -> dict:
    from placebot.service.config import DaemonConfig

    seed = (cfg.seed, STUDY_PAIRS.index(pair), trial)
    pert = perturb(seed, DaemonConfig().area(pair.area).T_base_area, READY_JOINTS_DEG, cfg.bounds)
    picture = out / "pictures" / f"{model}__{pair.stem}.png" if trial == 0 else None
    attempts: list[dict] = []
    ended = "max_attempts"
    for number in range(1, cfg.max_attempts + 1):
        tried = [a["candidate"] for a in attempts if a["candidate"] is not None]
        if tried and not retries_supported():
            ended = f"no_retry: the place request has no {EXCLUDE_FIELD!r} field to skip the tried candidates"
            break
        a = _run_attempt(d, out, cfg, pair, pert, model, trial, number, tried, picture)
        attempts.append(a)
        if a["success"]:
            ended = "success"
            break
        if not a["placed"]:
            ended = f"error: {a['reply'].get('error', {}).get('code')}"
            break
    return {
        "model": model,
        "pair": pair.key,
        "trial": trial,
        "seed": list(seed),
        "perturbation": pert.to_json(),
        "attempts": attempts,
        "ended": ended,
    }


def _trial_line(t: dict, done: int, total: int, wall_s: float) -> str:
    a = t["attempts"][-1] if t["attempts"] else None
    if a is None or not a["placed"]:
        err = (a or {}).get("reply", {}).get("error", {})
        pages = (a or {}).get("pages", 1)
        after = f" after {pages} pages of candidates" if pages > 1 else ""
        what = f"not placed{after} ({err.get('code')}: {err.get('message', '')[:120]})"
    else:
        what = (
            f"rank {a['rank']}: {'stable' if a['stable'] else 'NOT stable'}, "
            f"{'preferred' if a['preferred'] else 'not preferred'} (moved {100 * (a['moved_m'] or 0):.1f} cm, "
            f"turned {a['turned_deg'] or 0:.0f} deg)"
        )
    return (
        f"[{done}/{total}] {t['model']} {t['pair']} trial {t['trial']}: {len(t['attempts'])} attempt(s), {what}; "
        f"{t['ended']} ({wall_s:.1f} s)"
    )


def run_robot_experiment(
    cfg: RobotExperimentConfig,
    out: str | Path,
    data: str | Path | None = None,
    progress: Callable[[str], None] = lambda line: None,
) -> dict[str, Any]:
    """Run the protocol of the module doc; write OUT/robot.json and OUT/robot.md; return the
    robot.json document. ``progress`` gets a line per trial (and per model trained)."""
    out = check_writable_dir(out)
    if "neno" in cfg.models:
        if data is None:
            raise ExperimentError(
                "the NENO models are trained at run time from a built dataset: give --data DIR "
                "(from 'placebot dataset build'), or --models seso"
            )
        if not Path(data).is_dir():
            raise ExperimentError(f"dataset folder {str(data)!r} does not exist")
    for sub in ("configs", "logs", "pictures", "models"):
        (out / sub).mkdir(exist_ok=True)
    pairs = [parse_pairs(p)[0] for p in cfg.pairs]
    t_start = time.perf_counter()
    runs: list[tuple[str, str, Path, list[Pair]]] = []
    for m in cfg.models:
        if m == "seso":
            runs.append((m, "seso", seso_model(), pairs))
        else:
            for p in pairs:
                t = time.perf_counter()
                path = train_neno_model(Path(data), p, out / "models")  # type: ignore[arg-type]
                progress(f"trained the NENO model of {p.key} in {time.perf_counter() - t:.1f} s: {path}")
                runs.append((m, f"neno__{p.stem}", path, [p]))
    total = sum(len(ps) for *_, ps in runs) * cfg.trials
    trials: list[dict] = []
    for model, tag, path, run_pairs in runs:
        d = _Daemon(out, tag, path, [p.key for p in run_pairs], cfg)
        try:
            for p in run_pairs:
                for k in range(cfg.trials):
                    t = time.perf_counter()
                    trial = _run_trial(d, out, cfg, p, model, k)
                    trial["model_file"] = str(path)
                    trial["wall_s"] = time.perf_counter() - t
                    trials.append(trial)
                    progress(_trial_line(trial, len(trials), total, trial["wall_s"]))
        except BaseException:
            d.close(check=False)
            raise
        d.close()
    summary = summarize(trials)
    doc = {
        "config": asdict(cfg) | {"data": None if data is None else str(data)},
        "protocol": {
            "neno_hyper": NENO_HYPER,
            "neno_tol": NENO_TOL,
            "retries_supported": retries_supported(),
            "exclude_field": EXCLUDE_FIELD,
            "seed_of_trial": "(seed, index among the 27 study pairs, trial)",
        },
        "wall_s": time.perf_counter() - t_start,
        "trials": trials,
        "summary": summary,
    }
    write_json_atomic(out / "robot.json", doc)
    header = (
        f"# Robot experiments (Table V) on the simulated cell\n\n{len(trials)} trials, "
        f"{cfg.trials} per pair and model, seed {cfg.seed}, realtime factor {cfg.realtime_factor:g}, "
        f"top_k {cfg.top_k}; {doc['wall_s']:.0f} s. R0: attempts to the first success; rank placed: the "
        f"model rank of that placement; P_s, P_p [%] over the first placements.\n"
    )
    write_text_atomic(out / "robot.md", table_markdown(summary, list(cfg.models), list(cfg.pairs), header))
    return doc
