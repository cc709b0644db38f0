"""Errors of the place-request daemon: its configuration, the protocol and the client.

A :class:`RequestError` carries one of the protocol's error codes
(:data:`placebot.service.protocol.ERROR_CODES`); the daemon turns it into the structured
error reply ``{"request_id": ..., "error": {"code": ..., "message": ...}}``.
"""

from __future__ import annotations

from placebot.errors import PlacebotError


class ServiceError(PlacebotError):
    """Base of every daemon and client error."""


class ServiceConfigError(ServiceError):
    """The daemon's TOML configuration is missing, unreadable or holds a bad value."""


class NotifyError(ServiceError):
    """``$NOTIFY_SOCKET`` names no socket we can speak to (sd_notify)."""


class RequestError(ServiceError):
    """A place request that was refused or failed, with its protocol error ``code`` and the
    request id when it could be parsed."""

    def __init__(self, code: str, message: str, request_id: str | None = None) -> None:
        super().__init__(message)
        self.code = code
        self.message = message
        self.request_id = request_id


class NoReplyError(ServiceError):
    """The client got no reply: no daemon answers at the endpoint, or it took too long."""


class PlanningFailedError(RequestError):
    """``planning_failed``: no candidate could be planned; ``reasons`` holds each attempt's reason
    (``rank R: why``), in order, so that a caller combines them without reading the message."""

    def __init__(self, reasons: list[str], request_id: str | None = None) -> None:
        super().__init__(
            "planning_failed",
            f"no placement could be planned ({len(reasons)} tried): " + "; ".join(reasons),
            request_id,
        )
        self.reasons = tuple(reasons)
