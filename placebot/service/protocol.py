"""The place request and its replies (docs/protocol.md): parsing and validating a request,
the error codes, and the error reply.

A request is a JSON object (``PLACE_REQUEST_SCHEMA`` in :mod:`placebot.service.schemas`)::

    {"request_id": "r-17", "object": "martini", "area": "stemware-holder",
     "top_k": 5, "verify": true, "execute": false}

``grasp`` names the grasp the object is held in (one of the object's grasps, ``placebot
shapes grasps NAME``; default: its own, the first); ``"any"`` lets the planner choose one,
which only a request that plans without executing (``"plan": true, "execute": false``) may
ask: the daemon places a held object and cannot regrasp it, so the reply says in which grasp
to hand the object over.

Only ``object`` and ``area`` are required. Every request gets exactly one reply: a result,
or ``{"request_id": ..., "error": {"code": ..., "message": ...}}`` with one of
:data:`ERROR_CODES`; the request id is echoed whenever the payload parsed as a JSON object
with a string ``request_id`` (one without gets ``auto-N`` before it is checked, so its
errors carry that id). :func:`parse_place_request` is pure: bytes in, a
:class:`PlaceRequest` or a :class:`RequestError` out.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from placebot.errors import choices
from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import validate_pose
from placebot.io.json_payload import PayloadError, loads
from placebot.service.errors import RequestError

ERROR_CODES: dict[str, str] = {
    "bad_json": "the payload is not UTF-8 JSON",
    "bad_request": "not a JSON object, a missing, unknown or repeated field, or a field of the wrong type or out of "
    "range (the message names the field and what it accepts)",
    "unknown_object": "the object is not one the daemon knows (the message lists them)",
    "unknown_area": "the area is not a configured placing area (the message lists them)",
    "unknown_grasp": 'the grasp is not one of the object\'s grasps, nor "any" (the message lists them)',
    "non_finite": "a number is NaN or infinite (the message names the field)",
    "bad_pose": "T_base_area is not a rigid 4x4 transform",
    "payload_too_large": "the payload is longer than service.max_request_bytes",
    "busy": "the queue is full (service.queue_size requests already wait); try again later",
    "no_arm": 'execute was asked but no arm is configured (arm.driver = "none") or its node is not alive',
    "planning_unavailable": 'execute was asked but no motion planner is configured (planning.planner = "none")',
    "no_placement": "execute or plan was asked but none of the top_k placements passed verification",
    "planning_failed": "no verified placement could be planned (the message gives each attempt's reason)",
    "execution_failed": "the arm or gripper rejected or failed a step, or it overran or ended off target",
    "arm_lost": "the arm node went away (liveliness or joint state lost) during the motion",
    "stopped": "a stop (on the stop key) halted the request",
    "shutting_down": "the daemon is stopping (SIGTERM) and did not finish the request",
    "internal": "an unexpected error in the daemon (the message says which; it is logged)",
}
MAX_EXCLUDED = 1000
"""At most this many candidates may be excluded by one request."""
REQUEST_FIELDS: tuple[str, ...] = (
    "request_id",
    "object",
    "area",
    "top_k",
    "verify",
    "execute",
    "plan",
    "grasp",
    "T_base_area",
    "exclude_candidates",
)
ANY_GRASP = "any"
"""The ``grasp`` of a request that lets the planner choose (plan only)."""
MAX_REQUEST_ID_CHARS = 128
_auto_ids = itertools.count(1)


@dataclass(frozen=True, eq=False)
class RequestLimits:
    """What a request may ask: the objects and the configured areas, ``top_k`` in
    ``[1, max_top_k]``, the payload at most ``max_bytes``; and the defaults it gets."""

    objects: tuple[str, ...]
    areas: tuple[str, ...]
    grasps: dict[str, tuple[str, ...]] | None = None
    """Per object, its grasp names (None: any name passes here and is checked later)."""
    max_bytes: int = 65536
    max_top_k: int = 20
    default_top_k: int = 5
    default_verify: bool = True


@dataclass(frozen=True, eq=False)
class PlaceRequest:
    """A validated place request. ``T_base_area`` (4,4) overrides the configured area pose
    when given; ``request_id`` is ``auto-N`` when the client gave none."""

    request_id: str
    object: str
    area: str
    top_k: int
    verify: bool
    execute: bool
    T_base_area: np.ndarray | None = None
    exclude_candidates: tuple[int, ...] = ()
    """Candidate indices left out of the ranking (e.g. placements already tried)."""
    plan: bool = False
    """Plan the place motion (always when ``execute``)."""
    grasp: str | None = None
    """The grasp the object is held in (None: its own), or :data:`ANY_GRASP`."""

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "request_id": self.request_id,
            "object": self.object,
            "area": self.area,
            "top_k": self.top_k,
            "verify": self.verify,
            "execute": self.execute,
            "plan": self.plan,
        }
        if self.grasp is not None:
            out["grasp"] = self.grasp
        if self.T_base_area is not None:
            out["T_base_area"] = self.T_base_area.tolist()
        if self.exclude_candidates:
            out["exclude_candidates"] = list(self.exclude_candidates)
        return out


def error_reply(
    code: str, message: str, request_id: str | None = None, timings_s: dict | None = None
) -> dict[str, Any]:
    """The error reply of :data:`ERROR_CODES` ``code``."""
    if code not in ERROR_CODES:
        raise ValueError(f"unknown error code {code!r}; valid: {choices(ERROR_CODES)}")
    out: dict[str, Any] = {"request_id": request_id, "error": {"code": code, "message": message}}
    if timings_s is not None:
        out["timings_s"] = timings_s
    return out


def _type_name(v: object) -> str:
    return {
        dict: "an object",
        list: "an array",
        str: "a string",
        bool: "a boolean",
        int: "an integer",
        float: "a number",
        type(None): "null",
    }.get(type(v), type(v).__name__)


def _has_non_finite(v: object) -> bool:
    if isinstance(v, float):
        return not math.isfinite(v)
    if isinstance(v, list):
        return any(_has_non_finite(x) for x in v)
    if isinstance(v, dict):
        return any(_has_non_finite(x) for x in v.values())
    return False


def parse_place_request(payload: bytes | None, limits: RequestLimits) -> PlaceRequest:
    """Validate a place request's payload; raise :class:`RequestError` with its code."""
    data = b"" if payload is None else bytes(payload)
    if len(data) > limits.max_bytes:
        raise RequestError(
            "payload_too_large", f"the request is {len(data)} bytes; the limit is {limits.max_bytes} bytes"
        )
    if not data.strip():
        raise RequestError(
            "bad_json",
            'the request is empty; expected a JSON object such as {"object": "martini", "area": "stemware-holder"}',
        )
    try:
        d = loads(data, allow_non_finite=True)
    except PayloadError as exc:
        raise RequestError("bad_request" if exc.kind == "duplicate" else "bad_json", str(exc)) from exc
    if not isinstance(d, dict):
        raise RequestError("bad_request", f"the request must be a JSON object, got {_type_name(d)}")
    rid = d.get("request_id")
    if "request_id" in d:
        if not isinstance(rid, str) or not 1 <= len(rid) <= MAX_REQUEST_ID_CHARS or not rid.isprintable():
            raise RequestError(
                "bad_request",
                f"request_id must be a string of 1 to {MAX_REQUEST_ID_CHARS} printable "
                f"characters, got {_type_name(rid)} {str(rid)[:40]!r}",
            )
    else:
        rid = f"auto-{next(_auto_ids)}"

    def bad(code: str, msg: str) -> RequestError:
        return RequestError(code, msg, rid)

    unknown = [k for k in d if k not in REQUEST_FIELDS]
    if unknown:
        raise bad("bad_request", f"unknown field(s) {choices(unknown)}; accepted fields: {choices(REQUEST_FIELDS)}")
    for k in REQUEST_FIELDS:
        if k in d and _has_non_finite(d[k]):
            raise bad("non_finite", f"{k} holds NaN or an infinite number; numbers must be finite")
    for k in ("object", "area"):
        if k not in d:
            raise bad("bad_request", f"the request misses the field {k!r}; required: 'object', 'area'")
        if not isinstance(d[k], str):
            raise bad("bad_request", f"{k} must be a string, got {_type_name(d[k])}")
    if d["object"] not in limits.objects:
        raise bad("unknown_object", f"unknown object {d['object']!r}; valid objects: {choices(limits.objects)}")
    if d["area"] not in limits.areas:
        raise bad("unknown_area", f"unknown area {d['area']!r}; configured areas: {choices(limits.areas)}")
    top_k = d.get("top_k", limits.default_top_k)
    if isinstance(top_k, bool) or not isinstance(top_k, int) or not 1 <= top_k <= limits.max_top_k:
        raise bad(
            "bad_request", f"top_k must be an integer in [1, {limits.max_top_k}], got {_type_name(top_k)} {top_k!r}"
        )
    flags = {}
    for k, default in (("verify", limits.default_verify), ("execute", False), ("plan", None)):
        v = d.get(k, default)
        if not isinstance(v, bool) and not (k == "plan" and v is None):
            raise bad("bad_request", f"{k} must be true or false, got {_type_name(v)} {v!r}")
        flags[k] = v
    if flags["plan"] is False and flags["execute"]:
        raise bad(
            "bad_request",
            "plan false with execute true: an executed placement is always planned; leave plan out or set it true",
        )
    flags["plan"] = bool(flags["plan"]) or flags["execute"]
    grasp = d.get("grasp")
    if grasp is not None:
        if not isinstance(grasp, str) or not grasp:
            raise bad(
                "bad_request",
                f"grasp must be a grasp's name or {ANY_GRASP!r}, got {_type_name(grasp)} {str(grasp)[:40]!r}",
            )
        names = None if limits.grasps is None else limits.grasps.get(d["object"], ())
        if names is not None and grasp != ANY_GRASP and grasp not in names:
            raise bad(
                "unknown_grasp",
                f"object {d['object']!r} has no grasp {grasp!r}; valid: {ANY_GRASP!r} (plan only), {choices(names)}",
            )
        if grasp == ANY_GRASP and flags["execute"]:
            raise bad(
                "bad_request",
                f"grasp {ANY_GRASP!r} cannot be executed: the daemon places the object in the "
                "grasp it is held in and cannot regrasp; name that grasp, or send "
                '"plan": true, "execute": false to learn which grasp to hand it over in',
            )
        if grasp == ANY_GRASP and not flags["plan"]:
            raise bad("bad_request", f'grasp {ANY_GRASP!r} asks the planner to choose: send it with "plan": true')
    T = None
    if d.get("T_base_area") is not None:
        T = d["T_base_area"]
        if (
            not isinstance(T, list)
            or len(T) != 4
            or not all(isinstance(r, list) and len(r) == 4 for r in T)
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for r in T for x in r)
        ):
            raise bad("bad_request", "T_base_area must be a 4x4 array of numbers (row-major nested lists)")
        try:
            T = validate_pose(T, "T_base_area")
        except PoseError as exc:
            raise bad("bad_pose", str(exc)) from exc
    excl = d.get("exclude_candidates", [])
    if (
        not isinstance(excl, list)
        or len(excl) > MAX_EXCLUDED
        or not all(isinstance(i, int) and not isinstance(i, bool) and i >= 0 for i in excl)
        or len(set(excl)) != len(excl)
    ):
        raise bad(
            "bad_request",
            f"exclude_candidates must be a list of at most {MAX_EXCLUDED} distinct candidate "
            f"indices (integers >= 0), got {_type_name(excl)} {str(excl)[:80]}",
        )
    return PlaceRequest(
        request_id=rid,
        object=d["object"],
        area=d["area"],
        top_k=top_k,
        verify=flags["verify"],
        execute=flags["execute"],
        T_base_area=T,
        exclude_candidates=tuple(excl),
        plan=flags["plan"],
        grasp=grasp,
    )
