"""One place request through the stages: rank, verify, plan, execute; the reply with the
chosen placement, the verification, the plan (and the grasp it holds the object in), the
outcome and the time of every stage.

The pipeline owns no thread: the daemon's worker calls :meth:`PlacePipeline.run` for one
request at a time, with an ``abort()`` that names the reason (``stopped``,
``shutting_down``) once the request should end; it is polled between stages and during
motion.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from placebot.devices.arm import Arm
from placebot.devices.errors import ArmLostError, ArmUntrustedError
from placebot.devices.gripper import Gripper
from placebot.physics.config import StabilityConfig
from placebot.ranking import RankedPlacement, ScoredCandidates, Verification
from placebot.service.config import DaemonConfig
from placebot.service.errors import PlanningFailedError, RequestError
from placebot.service.pair_cache import PairCache
from placebot.service.planner import PlaceMotion, Planner
from placebot.service.protocol import ANY_GRASP, PlaceRequest, RequestLimits
from placebot.service.schemas import TIMING_KEYS
from placebot.service.stages.execute import execute_stage
from placebot.service.stages.perceive import PerceptionSetup, perceive_stage
from placebot.service.stages.plan import plan_stage
from placebot.service.stages.rank import rank_stage
from placebot.service.stages.verify import eligible, verify_stage
from placebot.shapes.base import Grasp, Shape
from placebot.shapes.registry import all_names, get_shape

log = logging.getLogger(__name__)

ABORT_MESSAGES = {"stopped": "a stop arrived", "shutting_down": "the daemon is shutting down"}


@dataclass(eq=False)
class RequestContext:
    """What the stages of one request share: the request, its clock and timings, the abort
    poll, the scene, and what each stage leaves for the next (the ranking, the checks, the
    chosen placement and its motion, the replies' parts)."""

    req: PlaceRequest
    t_received: float
    timings: dict[str, float | None]
    abort: Callable[[], str | None]
    on_stage: Callable[[str | None], None]
    checkpoint: Callable[[], None]
    obj: Shape
    area: Shape
    area_key: str
    T_base_area: np.ndarray
    lazy: bool
    """Verify batch by batch while planning (a request that plans, with ``verify.batch`` > 0)."""
    scored: ScoredCandidates | None = None
    ranked: list[RankedPlacement] = field(default_factory=list)
    pair_cached: bool = False
    checks: list[Verification | None] | None = None
    verified_from_cache: int = 0
    order: list[int] = field(default_factory=list)
    chosen_i: int | None = None
    grasps: tuple[Grasp, ...] = ()
    q: np.ndarray | None = None
    motion: PlaceMotion | None = None
    attempts: int = 0
    plan_reply: dict[str, Any] | None = None
    execution: dict[str, Any] | None = None
    perception: dict[str, Any] | None = None

    @contextmanager
    def stage(self, name: str, timing: str, even_on_error: bool = False) -> Iterator[None]:
        """Report stage ``name`` and add its wall time to ``timings[timing]`` [s] when it ends
        (``even_on_error``: also when it raises)."""
        self.on_stage(name)
        t = time.perf_counter()
        try:
            yield
        except BaseException:
            if even_on_error:
                self.timings[timing] = (self.timings[timing] or 0.0) + time.perf_counter() - t
            raise
        self.timings[timing] = (self.timings[timing] or 0.0) + time.perf_counter() - t


class PlacePipeline:
    """The stages over one configuration, model cache, planner and arm (either may be None)."""

    def __init__(
        self,
        config: DaemonConfig,
        cache: PairCache,
        planner: Planner | None = None,
        arm: Arm | None = None,
        gripper: Gripper | None = None,
        stability: StabilityConfig | None = None,
        perception: PerceptionSetup | None = None,
    ) -> None:
        self.config, self.cache, self.planner, self.arm, self.gripper = config, cache, planner, arm, gripper
        self.perception = perception
        self.stability = stability or config.physics
        self._areas: dict[str, Shape] = {}
        objects = all_names("object")  # the database's and the library's (read at start)
        self.limits = RequestLimits(
            objects=objects,
            areas=config.area_names,
            grasps={name: get_shape(name, "object").grasp_names for name in objects},
            max_bytes=config.service.max_request_bytes,
            max_top_k=config.ranking.max_top_k,
            default_top_k=config.ranking.default_top_k,
            default_verify=config.verify.default,
        )

    def area_shape(self, name: str) -> tuple[Shape, str]:
        """The configured area's shape and its geometry key (loaded once)."""
        key = self.config.area(name).shape
        if key not in self._areas:
            self._areas[key] = get_shape(key, "area")
        return self._areas[key], key

    def admit(self, req: PlaceRequest) -> None:
        """Refuse at once what cannot be done: planning without a planner, execution without an arm."""
        if req.plan and not req.execute and self.planner is None:
            raise RequestError(
                "planning_unavailable",
                'plan was asked but no motion planner is configured (planning.planner = "none")',
                req.request_id,
            )
        if not req.execute:
            return
        if self.arm is None:
            raise RequestError(
                "no_arm",
                'execute was asked but no arm is configured (arm.driver = "none"); '
                "send execute: false to rank and verify only",
                req.request_id,
            )
        if not self.arm.is_alive():
            raise RequestError(
                "no_arm", "execute was asked but the arm node is not alive (no liveliness token)", req.request_id
            )
        if self.planner is None:
            raise RequestError(
                "planning_unavailable",
                'execute was asked but no motion planner is configured (planning.planner = "none")',
                req.request_id,
            )

    @staticmethod
    def grasps(obj: Shape, req: PlaceRequest) -> tuple[Grasp, ...]:
        """The grasps the planner may hold ``obj`` in: all of them for ``"any"``, else the one named
        (the object's own by default)."""
        if req.grasp == ANY_GRASP:
            return obj.grasps
        g = obj.grasp if req.grasp is None else obj.grasp_named(req.grasp)
        if g is None:
            raise RequestError("unknown_grasp", f"object {obj.name!r} has no grasp to hold it in", req.request_id)
        return (g,)

    def start_joints(self, req: PlaceRequest) -> tuple[np.ndarray, str]:
        """The joints [rad] to plan from and where they came from (``arm`` or ``start_joints_deg``):
        the arm's for an executed request (``arm_lost`` if it is gone), else the arm's when its
        node is alive, else the configured start."""
        if self.arm is not None and (req.execute or self.arm.is_alive()):
            try:
                return self.arm.joint_state().position_rad, "arm"
            except ArmLostError as exc:
                if req.execute:
                    raise RequestError("arm_lost", str(exc)) from exc
            except ArmUntrustedError as exc:  # never plan from joints that cannot be trusted
                raise RequestError("arm_untrusted", str(exc), req.request_id) from exc
        return np.radians(self.config.planning.start_joints_deg), "start_joints_deg"

    def preload(self, pair: str) -> None:
        """Score ``"object:area"`` into the cache, and verify its best ``verify.preload_top_k``
        (with ``verify.cache``)."""
        o, _, a = pair.partition(":")
        area, key = self.area_shape(a)
        obj = get_shape(o, "object")
        scored, _ = self.cache.get(obj, area, key)
        k = self.config.verify.preload_top_k
        if self.config.verify.cache and k > 0 and len(scored):
            t = time.perf_counter()
            checks, _ = self.verify(obj, area, key, scored.top(k))
            log.info(
                "verified the top %d of %s in %.2f s: %d stable and preferred",
                len(checks),
                pair,
                time.perf_counter() - t,
                sum(v.valid for v in checks),
            )

    def verify(
        self, obj: Shape, area: Shape, area_key: str, ranked: list[RankedPlacement]
    ) -> tuple[list[Verification], int]:
        """The verification of each of ``ranked``, in order, and how many came from the cache
        (``verify.cache``); the others are simulated now (in one batch) and kept."""
        memo = self.cache.verifications(obj.name, area_key) if self.config.verify.cache else {}
        todo = [r for r in ranked if r.candidate not in memo]
        fresh = dict(zip((r.candidate for r in todo), verify_stage(obj, area, todo, self.stability)))
        if self.config.verify.cache:
            memo.update(fresh)
        return [memo[r.candidate] if r.candidate in memo else fresh[r.candidate] for r in ranked], len(ranked) - len(
            todo
        )

    def run(
        self,
        req: PlaceRequest,
        t_received: float,
        abort: Callable[[], str | None] = lambda: None,
        on_stage: Callable[[str | None], None] = lambda s: None,
    ) -> dict[str, Any]:
        """The reply to ``req`` received at ``t_received`` (``time.perf_counter()``); raises
        ``RequestError`` (with the request id) when it fails, its ``timings_s`` attached."""
        timings: dict[str, float | None] = dict.fromkeys(TIMING_KEYS)
        timings["queue_s"] = time.perf_counter() - t_received
        try:
            return self._run(req, t_received, abort, on_stage, timings)
        except RequestError as exc:
            exc.request_id = req.request_id
            timings["total_s"] = time.perf_counter() - t_received
            exc.timings_s = timings  # type: ignore[attr-defined]
            raise
        finally:
            on_stage(None)

    def _context(
        self,
        req: PlaceRequest,
        t_received: float,
        abort: Callable[[], str | None],
        on_stage: Callable[[str | None], None],
        timings: dict[str, float | None],
    ) -> RequestContext:
        def checkpoint() -> None:
            why = abort()
            if why is not None:
                raise RequestError(why, f"request {req.request_id} ended: {ABORT_MESSAGES.get(why, why)}")

        checkpoint()
        self.admit(req)  # the arm may have gone while the request waited
        obj = get_shape(req.object, "object")
        area, area_key = self.area_shape(req.area)
        T_base_area = req.T_base_area if req.T_base_area is not None else self.config.area(req.area).T_base_area
        lazy = req.plan and req.verify and self.config.verify.batch > 0
        return RequestContext(
            req, t_received, timings, abort, on_stage, checkpoint, obj, area, area_key, T_base_area, lazy
        )

    def _run(
        self,
        req: PlaceRequest,
        t_received: float,
        abort: Callable[[], str | None],
        on_stage: Callable[[str | None], None],
        timings: dict[str, float | None],
    ) -> dict[str, Any]:
        ctx = self._context(req, t_received, abort, on_stage, timings)
        for stage in (self._perceive, self._rank, self._verify, self._plan, self._execute):
            stage(ctx)
        return self._reply(ctx)

    def _perceive(self, ctx: RequestContext) -> None:
        """The area's pose from the camera (``perceive``, or ``pose_source = "camera"``)."""
        area = self.config.area(ctx.req.area)
        if not (ctx.req.perceive or area.pose_source == "camera"):
            return
        ctx.on_stage("perceive")
        ctx.T_base_area, ctx.perception = perceive_stage(
            self.perception, area.name, ctx.area_key, area.T_base_area, ctx.req.request_id
        )
        ctx.checkpoint()

    def _rank(self, ctx: RequestContext) -> None:
        """The top_k of the pair's scored candidates (the excluded ones left out)."""
        req = ctx.req
        with ctx.stage("rank", "rank_s"):
            ctx.scored, ctx.ranked, ctx.pair_cached = rank_stage(
                self.cache, ctx.obj, ctx.area, ctx.area_key, req.top_k, req.exclude_candidates
            )
        ctx.checkpoint()

    def _verify(self, ctx: RequestContext) -> None:
        """All top_k verified at once, unless the request plans batch by batch (``lazy``: the
        plan stage verifies as it goes)."""
        if ctx.lazy:
            return
        if ctx.req.verify:
            with ctx.stage("verify", "verify_s"):
                got, ctx.verified_from_cache = self.verify(ctx.obj, ctx.area, ctx.area_key, ctx.ranked)
                ctx.checks = list(got)
            ctx.checkpoint()
        ctx.order = eligible(ctx.ranked, ctx.checks)
        ctx.chosen_i = ctx.order[0] if ctx.order else None
        ctx.timings["to_planning_s"] = time.perf_counter() - ctx.t_received

    def _plan(self, ctx: RequestContext) -> None:
        """The place motion of the best verified placement that plans."""
        req = ctx.req
        if not req.plan:
            return
        if not ctx.lazy and not ctx.order:
            raise self._no_placement(ctx)
        assert self.planner is not None
        ctx.grasps = self.grasps(ctx.obj, req)
        ctx.q, q_from = self.start_joints(req)
        if ctx.lazy:
            self._verify_and_plan(ctx)
        else:
            with ctx.stage("plan", "plan_s"):
                ctx.chosen_i, ctx.motion, ctx.attempts = self._plan_among(
                    ctx, ctx.order, self.config.planning.max_attempts
                )
        assert ctx.motion is not None
        ctx.plan_reply = {
            "grasp": ctx.motion.grasp,
            "plan_attempts": ctx.attempts,
            "q_start_from": q_from,
            "q_start_rad": np.asarray(ctx.q, dtype=float).tolist(),
            "summary": ctx.motion.summary,
        }
        ctx.checkpoint()

    def _plan_among(self, ctx: RequestContext, order: list[int], max_attempts: int) -> tuple[int, PlaceMotion, int]:
        return plan_stage(
            self.planner,
            ctx.q,
            ctx.obj,
            ctx.area,
            ctx.T_base_area,
            ctx.ranked,
            order,
            max_attempts,
            ctx.grasps,
            ctx.checkpoint,
        )

    def _verify_and_plan(self, ctx: RequestContext) -> None:
        """Verify ``verify.batch`` placements at a time in rank order and plan the verified ones
        of each batch, until one plans."""
        batch, max_attempts = self.config.verify.batch, self.config.planning.max_attempts
        ranked, timings = ctx.ranked, ctx.timings
        checks: list[Verification | None] = [None] * len(ranked)
        ctx.checks = checks
        timings["verify_s"], timings["plan_s"] = 0.0, 0.0
        reasons: list[str] = []
        any_valid = False
        for s in range(0, len(ranked), batch):
            with ctx.stage("verify", "verify_s"):
                checks[s : s + batch], n = self.verify(ctx.obj, ctx.area, ctx.area_key, ranked[s : s + batch])
                ctx.verified_from_cache += n
            ctx.checkpoint()
            valid = [i for i in range(s, min(s + batch, len(ranked))) if checks[i].valid]  # type: ignore[union-attr]
            any_valid |= bool(valid)
            if not valid:
                continue
            if timings["to_planning_s"] is None:
                timings["to_planning_s"] = time.perf_counter() - ctx.t_received
            try:
                with ctx.stage("plan", "plan_s", even_on_error=True):
                    i, motion, n = self._plan_among(ctx, valid, max_attempts - ctx.attempts)
                ctx.chosen_i, ctx.motion, ctx.attempts = i, motion, ctx.attempts + n
                return
            except PlanningFailedError as exc:
                ctx.attempts += min(len(valid), max_attempts - ctx.attempts)
                reasons.append("; ".join(exc.reasons))
            if ctx.attempts >= max_attempts:
                break
        if not any_valid:
            raise self._no_placement(ctx)
        raise RequestError(
            "planning_failed", f"no placement could be planned ({ctx.attempts} tried): " + "; ".join(reasons)
        )

    def _no_placement(self, ctx: RequestContext) -> RequestError:
        assert ctx.scored is not None
        return RequestError(
            "no_placement",
            f"none of the top {ctx.req.top_k} placements of {ctx.scored.pair} is stable and preferred "
            f"in simulation; ask for a larger top_k (at most {self.limits.max_top_k})",
        )

    def _execute(self, ctx: RequestContext) -> None:
        """Carry out the motion on the arm and the gripper."""
        if not ctx.req.execute:
            return
        assert self.arm is not None and ctx.motion is not None
        timings, t_received = ctx.timings, ctx.t_received

        def sent() -> None:
            timings["to_first_trajectory_s"] = time.perf_counter() - t_received

        with ctx.stage("execute", "execute_s"):
            try:
                steps = execute_stage(self.arm, self.gripper, ctx.motion, lambda: ctx.abort() is not None, sent)
            except RequestError as exc:
                why = ctx.abort()
                if exc.code == "stopped" and why is not None and why != "stopped":
                    raise RequestError(why, f"{exc.message} ({ABORT_MESSAGES.get(why, why)})") from exc
                raise
        ctx.execution = {"plan_attempts": ctx.attempts, "grasp": ctx.motion.grasp, "steps": steps}

    def _reply(self, ctx: RequestContext) -> dict[str, Any]:
        """The reply: every ranked candidate with its verification, the chosen one, the outcome."""
        req, ranked, checks, scored = ctx.req, ctx.ranked, ctx.checks, ctx.scored
        assert scored is not None
        rows = []
        for i, r in enumerate(ranked):
            v = checks[i] if checks is not None else None
            rows.append(r.to_json() | {"verify": v.to_json() if v is not None else None})
        chosen = None
        if ctx.chosen_i is not None:
            T_base_object = ctx.T_base_area @ ranked[ctx.chosen_i].T_area_object
            chosen = rows[ctx.chosen_i] | {"T_base_object": T_base_object.tolist()}
        if req.execute:
            outcome = "placed"
        elif req.plan:
            outcome = "planned"
        elif checks is None:
            outcome = "ranked"
        else:
            outcome = "verified" if chosen is not None else "no_verified_placement"
        ctx.timings["total_s"] = time.perf_counter() - ctx.t_received
        return {
            "request_id": req.request_id,
            "object": req.object,
            "area": req.area,
            "T_base_area": np.asarray(ctx.T_base_area).tolist(),
            "ranking": {
                "method": scored.method,
                "scored_by": scored.scored_by,
                "num_candidates": len(scored),
                "cached": ctx.pair_cached,
                "verified_from_cache": ctx.verified_from_cache,
            },
            "candidates": rows,
            "chosen": chosen,
            "outcome": outcome,
            "plan": ctx.plan_reply,
            "execution": ctx.execution,
            "timings_s": ctx.timings,
        } | ({"perception": ctx.perception} if ctx.perception is not None else {})
