"""The place request (docs/protocol.md ``{prefix}/place``): one pydantic model that is the wire
contract, the parser and the JSON Schema (``PLACE_REQUEST_SCHEMA`` is generated from it).

Validation runs against the daemon's :class:`RequestLimits` (passed as the validation
context): the objects, the configured areas, ``top_k``'s ceiling and the defaults. An error
raised by a field's check carries the protocol's error code (``unknown_object``,
``unknown_area``, ``unknown_grasp``, ``bad_pose``); every other one is ``bad_request``, with a
message naming the field and what it accepts.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PlainSerializer,
    PlainValidator,
    ValidationError,
    ValidationInfo,
    WithJsonSchema,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from placebot.errors import choices
from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import validate_pose
from placebot.service.errors import RequestError
from placebot.validation.message_schema import POSE_SCHEMA, message_schema

MAX_EXCLUDED = 1000
"""At most this many candidates may be excluded by one request."""
ANY_GRASP = "any"
"""The ``grasp`` of a request that lets the planner choose (plan only)."""
MAX_REQUEST_ID_CHARS = 128
_auto_ids = itertools.count(1)


def next_request_id() -> str:
    """``auto-N``: the id of a request that gave none."""
    return f"auto-{next(_auto_ids)}"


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


def type_name(v: object) -> str:
    """A JSON value's type in words (``an integer``, ``null``, ...)."""
    return {
        dict: "an object",
        list: "an array",
        tuple: "an array",
        str: "a string",
        bool: "a boolean",
        int: "an integer",
        float: "a number",
        type(None): "null",
    }.get(type(v), type(v).__name__)


def coded(code: str, message: str) -> PydanticCustomError:
    """A validation error that carries the protocol's error ``code`` and ``message``."""
    return PydanticCustomError(code, "{message}", {"message": message})


def _pose(value: Any) -> np.ndarray:
    T = value
    if (
        not isinstance(T, (list, tuple))
        or len(T) != 4
        or not all(isinstance(r, (list, tuple)) and len(r) == 4 for r in T)
        or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for r in T for x in r)
    ):
        raise coded("bad_request", "T_base_area must be a 4x4 array of numbers (row-major nested lists)")
    try:
        return validate_pose(T, "T_base_area")
    except PoseError as exc:
        raise coded("bad_pose", str(exc)) from None


Pose = Annotated[
    np.ndarray,
    PlainValidator(_pose),
    PlainSerializer(lambda T: np.asarray(T).tolist()),
    WithJsonSchema(POSE_SCHEMA),
]


def _limits(info: ValidationInfo) -> RequestLimits | None:
    return info.context if isinstance(info.context, RequestLimits) else None


class PlaceRequest(BaseModel):
    """A place request. ``T_base_area`` (4,4) overrides the configured area pose when given;
    ``request_id`` is ``auto-N`` when the client gave none."""

    model_config = ConfigDict(
        title="place request", extra="forbid", strict=True, frozen=True, arbitrary_types_allowed=True
    )

    request_id: str = Field(
        default_factory=next_request_id,
        min_length=1,
        max_length=MAX_REQUEST_ID_CHARS,
        description="echoed in the reply; the daemon makes one (auto-N) when absent",
    )
    object: str = Field(description="an object name (placebot shapes list)")
    area: str = Field(description="a configured area name ([areas.NAME])")
    top_k: int = Field(
        5, ge=1, description="how many to rank and verify (default ranking.default_top_k, at most ranking.max_top_k)"
    )
    verify: bool = Field(True, description="simulate the top_k in PyBullet (default verify.default)")
    execute: bool = Field(False, description="plan and carry out the placement (default false)")
    plan: bool = Field(
        False,
        description="plan the place motion (default: as execute); with execute false, the reply has the plan and "
        "nothing moves",
    )
    grasp: str | None = Field(
        None,
        min_length=1,
        description=f"the grasp the object is held in (default: its own, the first of placebot shapes grasps "
        f"OBJECT), or {ANY_GRASP!r} to let the planner choose (plan true, execute false only)",
    )
    T_base_area: Pose | None = Field(
        None, description="the area's pose in the base frame, overriding the configured one"
    )
    exclude_candidates: tuple[Annotated[int, Field(ge=0)], ...] = Field(
        (),
        max_length=MAX_EXCLUDED,
        strict=False,
        json_schema_extra={"uniqueItems": True},
        description="candidate indices (as in a reply's candidates) to leave out of the ranking, e.g. placements "
        "already tried",
    )
    perceive: bool = Field(
        False,
        description="locate the area with the camera around its configured pose (default false; always for an "
        "area with pose_source camera); excludes T_base_area",
    )

    @model_validator(mode="before")
    @classmethod
    def _defaults(cls, d: Any, info: ValidationInfo) -> Any:
        """The daemon's defaults (``top_k``, ``verify``), ``plan`` as ``execute`` when absent or
        null; a null ``grasp`` or ``T_base_area`` is absent."""
        if not isinstance(d, dict):
            return d
        lim = _limits(info)
        d = {k: v for k, v in d.items() if not (k in ("grasp", "T_base_area", "plan") and v is None)}
        if lim is not None:
            d.setdefault("top_k", lim.default_top_k)
            d.setdefault("verify", lim.default_verify)
        if d.get("plan") is False and d.get("execute") is True:
            raise coded(
                "bad_request",
                "plan false with execute true: an executed placement is always planned; leave plan out or set it true",
            )
        if "plan" not in d and isinstance(d.get("execute"), bool):
            d["plan"] = d["execute"]
        return d

    @field_validator("object")
    @classmethod
    def _object(cls, v: str, info: ValidationInfo) -> str:
        lim = _limits(info)
        if lim is not None and v not in lim.objects:
            raise coded("unknown_object", f"unknown object {v!r}; valid objects: {choices(lim.objects)}")
        return v

    @field_validator("area")
    @classmethod
    def _area(cls, v: str, info: ValidationInfo) -> str:
        lim = _limits(info)
        if lim is not None and v not in lim.areas:
            raise coded("unknown_area", f"unknown area {v!r}; configured areas: {choices(lim.areas)}")
        return v

    @field_validator("top_k")
    @classmethod
    def _top_k(cls, v: int, info: ValidationInfo) -> int:
        lim = _limits(info)
        if lim is not None and v > lim.max_top_k:
            raise coded("bad_request", "too large")  # worded by FIELD_MESSAGES
        return v

    @field_validator("exclude_candidates")
    @classmethod
    def _distinct(cls, v: tuple[int, ...]) -> tuple[int, ...]:
        if len(set(v)) != len(v):
            raise coded("bad_request", "repeated")  # worded by FIELD_MESSAGES
        return v

    @model_validator(mode="after")
    def _grasp(self, info: ValidationInfo) -> PlaceRequest:
        if self.perceive and self.T_base_area is not None:
            raise coded(
                "bad_request", "perceive and T_base_area exclude each other: the area's pose is either seen or given"
            )
        g, lim = self.grasp, _limits(info)
        if g is None:
            return self
        names = None if lim is None or lim.grasps is None else lim.grasps.get(self.object, ())
        if names is not None and g != ANY_GRASP and g not in names:
            raise coded(
                "unknown_grasp",
                f"object {self.object!r} has no grasp {g!r}; valid: {ANY_GRASP!r} (plan only), {choices(names)}",
            )
        if g == ANY_GRASP and self.execute:
            raise coded(
                "bad_request",
                f"grasp {ANY_GRASP!r} cannot be executed: the daemon places the object in the "
                "grasp it is held in and cannot regrasp; name that grasp, or send "
                '"plan": true, "execute": false to learn which grasp to hand it over in',
            )
        if g == ANY_GRASP and not self.plan:
            raise coded("bad_request", f'grasp {ANY_GRASP!r} asks the planner to choose: send it with "plan": true')
        return self

    def to_json(self) -> dict[str, Any]:
        """The request as JSON (``grasp``, ``T_base_area`` and ``exclude_candidates`` only when given)."""
        out = self.model_dump(mode="json", exclude={"grasp", "T_base_area", "exclude_candidates"})
        if self.grasp is not None:
            out["grasp"] = self.grasp
        if self.T_base_area is not None:
            out["T_base_area"] = self.T_base_area.tolist()
        if self.exclude_candidates:
            out["exclude_candidates"] = list(self.exclude_candidates)
        return out


REQUEST_FIELDS: tuple[str, ...] = tuple(PlaceRequest.model_fields)
PLACE_REQUEST_SCHEMA: dict[str, Any] = message_schema(PlaceRequest)

FIELD_MESSAGES: dict[str, Callable[[Any, RequestLimits], str]] = {
    "object": lambda v, lim: f"object must be a string, got {type_name(v)}",
    "area": lambda v, lim: f"area must be a string, got {type_name(v)}",
    "top_k": lambda v, lim: f"top_k must be an integer in [1, {lim.max_top_k}], got {type_name(v)} {v!r}",
    "verify": lambda v, lim: f"verify must be true or false, got {type_name(v)} {v!r}",
    "execute": lambda v, lim: f"execute must be true or false, got {type_name(v)} {v!r}",
    "plan": lambda v, lim: f"plan must be true or false, got {type_name(v)} {v!r}",
    "perceive": lambda v, lim: f"perceive must be true or false, got {type_name(v)} {v!r}",
    "grasp": lambda v, lim: f"grasp must be a grasp's name or {ANY_GRASP!r}, got {type_name(v)} {str(v)[:40]!r}",
    "T_base_area": lambda v, lim: "T_base_area must be a 4x4 array of numbers (row-major nested lists)",
    "exclude_candidates": lambda v, lim: (
        f"exclude_candidates must be a list of at most {MAX_EXCLUDED} distinct candidate indices (integers >= 0), "
        f"got {type_name(v)} {str(v)[:80]}"
    ),
}
"""What each field accepts, worded for a ``bad_request`` reply, from the value sent."""
CODED = ("unknown_object", "unknown_area", "unknown_grasp", "bad_pose")


def request_error(exc: ValidationError, d: dict[str, Any], limits: RequestLimits, rid: str) -> RequestError:
    """The protocol's error (code and message) for the first of ``exc``'s errors."""
    e = exc.errors()[0]
    loc, kind = tuple(e["loc"]), e["type"]
    field = str(loc[0]) if loc else ""
    if kind == "missing":
        return RequestError("bad_request", f"the request misses the field {field!r}; required: 'object', 'area'", rid)
    if kind in CODED:
        return RequestError(kind, e["msg"], rid)
    if not loc or (field == "T_base_area" and kind == "bad_request"):  # a check's own message
        return RequestError("bad_request", e["msg"], rid)
    if field in FIELD_MESSAGES:
        return RequestError("bad_request", FIELD_MESSAGES[field](d.get(field), limits), rid)
    return RequestError("bad_request", e["msg"], rid)
