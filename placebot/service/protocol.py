"""The place request and its replies (docs/protocol.md): parsing and validating a request,
the error codes, and the error reply.

A request is a JSON object (the :class:`~placebot.service.place_request.PlaceRequest` model,
whose JSON Schema ``PLACE_REQUEST_SCHEMA`` is generated from it)::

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

import math
from typing import Any

from pydantic import ValidationError

from placebot.errors import choices
from placebot.io.json_payload import PayloadError, loads
from placebot.service.errors import RequestError
from placebot.service.place_request import (
    ANY_GRASP,
    MAX_EXCLUDED,
    MAX_REQUEST_ID_CHARS,
    REQUEST_FIELDS,
    PlaceRequest,
    RequestLimits,
    next_request_id,
    request_error,
    type_name,
)

__all__ = [
    "ANY_GRASP",
    "ERROR_CODES",
    "MAX_EXCLUDED",
    "MAX_REQUEST_ID_CHARS",
    "REQUEST_FIELDS",
    "PlaceRequest",
    "RequestLimits",
    "error_reply",
    "parse_place_request",
]

ERROR_CODES: dict[str, str] = {
    "bad_json": "the payload is not UTF-8 JSON, or nests arrays and objects more than 32 deep",
    "bad_request": "not a JSON object, a missing, unknown or repeated field, or a field of the wrong type or out of "
    "range (the message names the field and what it accepts)",
    "unknown_object": "the object is not one the daemon knows (the message lists them)",
    "unknown_area": "the area is not a configured placing area (the message lists them)",
    "unknown_grasp": 'the grasp is not one of the object\'s grasps, nor "any" (the message lists them)',
    "non_finite": "a number is NaN, infinite or overflows a double (1e400, an integer of 309 digits or more; "
    "the message names the field)",
    "bad_pose": "T_base_area is not a rigid 4x4 transform",
    "payload_too_large": "the payload is longer than service.max_request_bytes",
    "forbidden": "this client may not ask that: with security on, only security.execute_clients may execute or "
    "recover, and only on their own key {prefix}/place/by/NAME",
    "rate_limited": "this client sent more than security.rate_burst requests at once or security.rate_limit_per_s "
    "on average; try again later",
    "busy": "the queue is full (service.queue_size requests already wait); try again later",
    "no_arm": 'execute was asked but no arm is configured (arm.driver = "none") or its node is not alive',
    "planning_unavailable": 'execute was asked but no motion planner is configured (planning.planner = "none")',
    "no_placement": "execute or plan was asked but none of the top_k placements passed verification",
    "planning_failed": "no verified placement could be planned (the message gives each attempt's reason)",
    "execution_failed": "the arm or gripper rejected or failed a step, or it overran or ended off target",
    "arm_lost": "the arm node went away (liveliness or joint state lost) during the motion",
    "arm_untrusted": "the arm's messages could not be trusted (joint state not finite, outside the limits, jumping "
    "or stale; a trajectory status out of sequence); the arm was stopped",
    "stopped": "a stop (on the stop key) halted the request",
    "shutting_down": "the daemon is stopping (SIGTERM) and did not finish the request",
    "internal": "an unexpected error in the daemon (the message says which; it is logged)",
    "perception_failed": "the area was to be perceived and was not: no camera, no frame, no calibration for raw "
    "frames, no points, nothing where the area should be, or what is there fits its model too poorly (the message "
    "starts with the reason); nothing moved",
}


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


def _has_non_finite(v: object) -> bool:
    if isinstance(v, float):
        return not math.isfinite(v)
    if isinstance(v, list):
        return any(_has_non_finite(x) for x in v)
    if isinstance(v, dict):
        return any(_has_non_finite(x) for x in v.values())
    return False


def parse_place_request(payload: bytes | None, limits: RequestLimits) -> PlaceRequest:
    """Validate a place request's payload; raise :class:`RequestError` with its code.

    Two steps: the strict JSON decode (:mod:`placebot.io.json_payload`: UTF-8, no
    duplicate keys; NaN and infinities are read so that they can be reported per field), then
    the :class:`PlaceRequest` model, whose errors carry the protocol's codes."""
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
        raise RequestError("bad_request", f"the request must be a JSON object, got {type_name(d)}")
    rid = d.get("request_id")
    if "request_id" in d:
        if not isinstance(rid, str) or not 1 <= len(rid) <= MAX_REQUEST_ID_CHARS or not rid.isprintable():
            raise RequestError(
                "bad_request",
                f"request_id must be a string of 1 to {MAX_REQUEST_ID_CHARS} printable "
                f"characters, got {type_name(rid)} {str(rid)[:40]!r}",
            )
    else:
        rid = next_request_id()
    unknown = [k for k in d if k not in REQUEST_FIELDS]
    if unknown:
        raise RequestError(
            "bad_request", f"unknown field(s) {choices(unknown)}; accepted fields: {choices(REQUEST_FIELDS)}", rid
        )
    for k in REQUEST_FIELDS:
        if k in d and _has_non_finite(d[k]):
            raise RequestError("non_finite", f"{k} holds NaN or an infinite number; numbers must be finite", rid)
    try:
        return PlaceRequest.model_validate(d | {"request_id": rid}, context=limits)
    except ValidationError as exc:
        raise request_error(exc, d, limits, rid) from None
