"""The daemon's small messages as pydantic models, the source of their JSON Schemas in
docs/protocol.md: the error reply, the status on ``{prefix}/status`` and the stop on
``{prefix}/stop`` (the place request is :mod:`placebot.service.place_request`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from placebot.service.protocol import ERROR_CODES
from placebot.validation.message_schema import message_schema

OUTCOMES: tuple[str, ...] = ("ranked", "verified", "no_verified_placement", "planned", "placed")
STATUS_STATES: tuple[str, ...] = ("starting", "idle", "working", "stopping")
STAGES: tuple[str, ...] = ("perceive", "rank", "verify", "plan", "execute")
TIMING_KEYS: tuple[str, ...] = (
    "queue_s",
    "rank_s",
    "verify_s",
    "plan_s",
    "execute_s",
    "to_planning_s",
    "to_first_trajectory_s",
    "total_s",
)
if TYPE_CHECKING:
    ErrorCode = str
else:
    ErrorCode = Literal[tuple(ERROR_CODES)]  # the documented codes, as an enum in the schema
StatusState = Literal[STATUS_STATES]  # type: ignore[valid-type]
Stage = Literal[STAGES]  # type: ignore[valid-type]


class _Message(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


Seconds = float | None


class Timings(_Message):
    """Seconds; null for a stage that did not run. to_planning_s and to_first_trajectory_s
    count from the request's arrival."""

    queue_s: Seconds = Field(ge=0)
    rank_s: Seconds = Field(ge=0)
    verify_s: Seconds = Field(ge=0)
    plan_s: Seconds = Field(ge=0)
    execute_s: Seconds = Field(ge=0)
    to_planning_s: Seconds = Field(ge=0)
    to_first_trajectory_s: Seconds = Field(ge=0)
    total_s: Seconds = Field(ge=0)


class ErrorBody(_Message):
    """The error: one of the documented codes, and a message naming what was wrong."""

    code: ErrorCode
    message: str


class ErrorReply(_Message):
    """The reply to a request that failed (docs/protocol.md, Error codes)."""

    model_config = ConfigDict(title="error reply")

    request_id: str | None = Field(description="null when the request could not be parsed")
    error: ErrorBody
    timings_s: Timings | None = None


class Status(_Message):
    """The daemon's status, published on every change and every ``service.status_period_s``."""

    model_config = ConfigDict(title="daemon status")

    stamp_s: float = Field(description="UNIX time [s]")
    state: StatusState
    stage: Stage | None = Field(description="the stage of the request in flight")
    in_flight: str | None = Field(description="its request_id")
    queue_length: int = Field(ge=0)
    queue_size: int = Field(ge=1)
    served: int = Field(ge=0, description="replies sent since start")
    arm: Literal["none", "alive", "lost"]
    uptime_s: float = Field(ge=0)


class Stop(_Message):
    """Any put on the stop key stops, whatever its payload; this is the documented form."""

    model_config = ConfigDict(title="stop")

    reason: str = Field(None, description="why (logged)")  # type: ignore[assignment]  # optional, and no null in the schema


TIMINGS_SCHEMA: dict[str, Any] = message_schema(Timings)
ERROR_REPLY_SCHEMA: dict[str, Any] = message_schema(ErrorReply)
STATUS_SCHEMA: dict[str, Any] = message_schema(Status)
STOP_REQUEST_SCHEMA: dict[str, Any] = message_schema(Stop)
