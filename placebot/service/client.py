"""The client side of ``{prefix}/place``: send one request, wait for its one reply."""

from __future__ import annotations

import logging
from typing import Any

from placebot.io.json_payload import PayloadError, dumps, loads
from placebot.service.errors import NoReplyError
from placebot.service.keys import ServiceKeys

log = logging.getLogger(__name__)


def send_place_request(
    session: Any,
    keys: ServiceKeys,
    request: dict[str, Any] | bytes,
    timeout_s: float,
    identity: str | None = None,
) -> dict:
    """The daemon's reply (a result or ``{"error": ...}``) to ``request`` (a dict, or raw
    bytes sent as they are); :class:`NoReplyError` when none comes within ``timeout_s`` [s].
    With ``identity`` (security on) the request goes to the client's own key
    ``{prefix}/place/by/IDENTITY``, which the access control lets only that client query."""
    payload = request if isinstance(request, (bytes, bytearray)) else dumps(request)
    key = keys.place if identity is None else f"{keys.place}/by/{identity}"
    replies = list(session.get(key, payload=bytes(payload), timeout=timeout_s))
    if not replies:
        raise NoReplyError(
            f"no daemon answered on {key!r} within {timeout_s} s; is 'placebot serve' running "
            "and reachable at the endpoint (and, with security on, is this client in security.clients)?"
        )
    if len(replies) > 1:
        log.warning("%d daemons answered on %r; using the first reply", len(replies), key)
    r = replies[0]
    if r.ok is None:
        raise NoReplyError(f"the query on {key!r} failed: {r.err.payload.to_string()}")
    try:
        reply = loads(r.ok.payload.to_bytes())
    except PayloadError as exc:
        raise NoReplyError(f"the daemon's reply is not JSON: {exc}") from exc
    if not isinstance(reply, dict):
        raise NoReplyError(f"the daemon's reply is not a JSON object: {reply!r}")
    return reply
