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
from collections.abc import Callable
from typing import Any

import numpy as np

from placebot.devices.arm import Arm
from placebot.devices.errors import ArmLostError
from placebot.devices.gripper import Gripper
from placebot.physics.config import StabilityConfig
from placebot.ranking import RankedPlacement, Verification
from placebot.service.config import DaemonConfig
from placebot.service.errors import PlanningFailedError, RequestError
from placebot.service.pair_cache import PairCache
from placebot.service.planner import Planner
from placebot.service.protocol import ANY_GRASP, PlaceRequest, RequestLimits
from placebot.service.schemas import TIMING_KEYS
from placebot.service.stages.execute import execute_stage
from placebot.service.stages.plan import plan_stage
from placebot.service.stages.rank import rank_stage
from placebot.service.stages.verify import eligible, verify_stage
from placebot.shapes.base import Grasp, Shape
from placebot.shapes.registry import OBJECT_NAMES, get_shape

log = logging.getLogger(__name__)

ABORT_MESSAGES = {"stopped": "a stop arrived", "shutting_down": "the daemon is shutting down"}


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
    ) -> None:
        self.config, self.cache, self.planner, self.arm, self.gripper = config, cache, planner, arm, gripper
        self.stability = stability or StabilityConfig()
        self._areas: dict[str, Shape] = {}
        self.limits = RequestLimits(
            objects=OBJECT_NAMES,
            areas=config.area_names,
            grasps={name: get_shape(name, "object").grasp_names for name in OBJECT_NAMES},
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

    def _verify_and_plan(
        self,
        obj,
        area,
        area_key,
        T_base_area,
        ranked,
        q,
        grasps: tuple[Grasp, ...],
        pair: str,
        top_k: int,
        t_received: float,
        timings: dict[str, float | None],
        on_stage: Callable[[str | None], None],
        checkpoint: Callable[[], None],
        cached: list[int],
    ):
        """Verify ``verify.batch`` placements at a time in rank order and plan the verified ones
        of each batch, until one plans: (checks, chosen index, motion, plan attempts)."""
        batch, max_attempts = self.config.verify.batch, self.config.planning.max_attempts
        checks: list[Verification | None] = [None] * len(ranked)
        timings["verify_s"], timings["plan_s"] = 0.0, 0.0
        attempts, reasons, any_valid = 0, [], False
        for s in range(0, len(ranked), batch):
            on_stage("verify")
            t = time.perf_counter()
            checks[s : s + batch], n = self.verify(obj, area, area_key, ranked[s : s + batch])
            cached[0] += n
            timings["verify_s"] += time.perf_counter() - t
            checkpoint()
            valid = [i for i in range(s, min(s + batch, len(ranked))) if checks[i].valid]  # type: ignore[union-attr]
            any_valid |= bool(valid)
            if not valid:
                continue
            if timings["to_planning_s"] is None:
                timings["to_planning_s"] = time.perf_counter() - t_received
            on_stage("plan")
            t = time.perf_counter()
            try:
                i, motion, n = plan_stage(
                    self.planner, q, obj, area, T_base_area, ranked, valid, max_attempts - attempts, grasps, checkpoint
                )
                timings["plan_s"] += time.perf_counter() - t
                return checks, i, motion, attempts + n
            except RequestError as exc:
                timings["plan_s"] += time.perf_counter() - t
                if not isinstance(exc, PlanningFailedError):
                    raise
                attempts += min(len(valid), max_attempts - attempts)
                reasons.append("; ".join(exc.reasons))
            if attempts >= max_attempts:
                break
        if not any_valid:
            raise RequestError(
                "no_placement",
                f"none of the top {top_k} placements of {pair} is stable and preferred "
                f"in simulation; ask for a larger top_k (at most {self.limits.max_top_k})",
            )
        raise RequestError(
            "planning_failed", f"no placement could be planned ({attempts} tried): " + "; ".join(reasons)
        )

    def _run(
        self,
        req: PlaceRequest,
        t_received: float,
        abort: Callable[[], str | None],
        on_stage: Callable[[str | None], None],
        timings: dict[str, float | None],
    ) -> dict[str, Any]:
        def checkpoint() -> None:
            why = abort()
            if why is not None:
                raise RequestError(why, f"request {req.request_id} ended: {ABORT_MESSAGES.get(why, why)}")

        checkpoint()
        self.admit(req)  # the arm may have gone while the request waited
        obj = get_shape(req.object, "object")
        area, area_key = self.area_shape(req.area)
        T_base_area = req.T_base_area if req.T_base_area is not None else self.config.area(req.area).T_base_area

        on_stage("rank")
        t = time.perf_counter()
        scored, ranked, pair_cached = rank_stage(self.cache, obj, area, area_key, req.top_k, req.exclude_candidates)
        timings["rank_s"] = time.perf_counter() - t
        checkpoint()

        checks: list[Verification | None] | None = None
        cached = [0]  # verifications taken from the cache
        lazy = req.plan and req.verify and self.config.verify.batch > 0
        if req.verify and not lazy:
            on_stage("verify")
            t = time.perf_counter()
            got, cached[0] = self.verify(obj, area, area_key, ranked)
            checks = list(got)
            timings["verify_s"] = time.perf_counter() - t
            checkpoint()
        order = eligible(ranked, checks) if not lazy else []
        if not lazy:
            timings["to_planning_s"] = time.perf_counter() - t_received

        chosen_i: int | None = order[0] if order else None
        execution = plan_reply = None
        if req.plan:
            if not lazy and not order:
                raise RequestError(
                    "no_placement",
                    f"none of the top {req.top_k} placements of {scored.pair} is stable "
                    f"and preferred in simulation; ask for a larger top_k (at most "
                    f"{self.limits.max_top_k})",
                )
            assert self.planner is not None
            grasps = self.grasps(obj, req)
            q, q_from = self.start_joints(req)
            if lazy:
                checks, chosen_i, motion, attempts = self._verify_and_plan(
                    obj,
                    area,
                    area_key,
                    T_base_area,
                    ranked,
                    q,
                    grasps,
                    scored.pair,
                    req.top_k,
                    t_received,
                    timings,
                    on_stage,
                    checkpoint,
                    cached,
                )
            else:
                on_stage("plan")
                t = time.perf_counter()
                chosen_i, motion, attempts = plan_stage(
                    self.planner,
                    q,
                    obj,
                    area,
                    T_base_area,
                    ranked,
                    order,
                    self.config.planning.max_attempts,
                    grasps,
                    checkpoint,
                )
                timings["plan_s"] = time.perf_counter() - t
            plan_reply = {
                "grasp": motion.grasp,
                "plan_attempts": attempts,
                "q_start_from": q_from,
                "q_start_rad": np.asarray(q, dtype=float).tolist(),
                "summary": motion.summary,
            }
            checkpoint()
        if req.execute:
            assert self.arm is not None
            on_stage("execute")
            t = time.perf_counter()

            def sent() -> None:
                timings["to_first_trajectory_s"] = time.perf_counter() - t_received

            try:
                steps = execute_stage(self.arm, self.gripper, motion, lambda: abort() is not None, sent)
            except RequestError as exc:
                why = abort()
                if exc.code == "stopped" and why is not None and why != "stopped":
                    raise RequestError(why, f"{exc.message} ({ABORT_MESSAGES.get(why, why)})") from exc
                raise
            timings["execute_s"] = time.perf_counter() - t
            execution = {"plan_attempts": attempts, "grasp": motion.grasp, "steps": steps}

        rows = []
        for i, r in enumerate(ranked):
            v = checks[i] if checks is not None else None
            rows.append(r.to_json() | {"verify": v.to_json() if v is not None else None})
        chosen = None
        if chosen_i is not None:
            chosen = rows[chosen_i] | {"T_base_object": (T_base_area @ ranked[chosen_i].T_area_object).tolist()}
        if req.execute:
            outcome = "placed"
        elif req.plan:
            outcome = "planned"
        elif checks is None:
            outcome = "ranked"
        else:
            outcome = "verified" if chosen is not None else "no_verified_placement"
        timings["total_s"] = time.perf_counter() - t_received
        return {
            "request_id": req.request_id,
            "object": req.object,
            "area": req.area,
            "T_base_area": np.asarray(T_base_area).tolist(),
            "ranking": {
                "method": scored.method,
                "scored_by": scored.scored_by,
                "num_candidates": len(scored),
                "cached": pair_cached,
                "verified_from_cache": cached[0],
            },
            "candidates": rows,
            "chosen": chosen,
            "outcome": outcome,
            "plan": plan_reply,
            "execution": execution,
            "timings_s": timings,
        }
