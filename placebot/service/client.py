"""The client side of ``{prefix}/place``: send one request, wait for its one reply."""

from __future__ import annotations

import logging
from typing import Any

from placebot.io.json_payload import PayloadError, dumps, loads
from placebot.service.errors import NoReplyError
from placebot.service.keys import ServiceKeys

log = logging.getLogger(__name__)


def send_place_request(session: Any, keys: ServiceKeys, request: dict[str, Any] | bytes, timeout_s: float) -> dict:
    """The daemon's reply (a result or ``{"error": ...}``) to ``request`` (a dict, or raw
    bytes sent as they are); :class:`NoReplyError` when none comes within ``timeout_s`` [s]."""
    payload = request if isinstance(request, (bytes, bytearray)) else dumps(request)
    replies = list(session.get(keys.place, payload=bytes(payload), timeout=timeout_s))
    if not replies:
        raise NoReplyError(
            f"no daemon answered on {keys.place!r} within {timeout_s} s; is 'placebot serve' running "
            "and reachable at the endpoint?"
        )
    if len(replies) > 1:
        log.warning("%d daemons answered on %r; using the first reply", len(replies), keys.place)
    r = replies[0]
    if r.ok is None:
        raise NoReplyError(f"the query on {keys.place!r} failed: {r.err.payload.to_string()}")
    try:
        reply = loads(r.ok.payload.to_bytes())
    except PayloadError as exc:
        raise NoReplyError(f"the daemon's reply is not JSON: {exc}") from exc
    if not isinstance(reply, dict):
        raise NoReplyError(f"the daemon's reply is not a JSON object: {reply!r}")
    return reply
