"""Requests to a running daemon and simulated cell over loopback Zenoh, for the commands that
run the whole system (``placebot demo``, ``placebot experiment robot``) and the service benchmark.

:func:`ground_truth` polls the cell's ``{prefix}/sim/ground_truth`` until the released object
is judged; :func:`ask_place` sends one place request and decodes its one reply;
:func:`place_handing_over` lets the daemon choose the grasp and hands the object over in it.
"""

from __future__ import annotations

import time
from typing import Any

from placebot.io.json_payload import dumps, loads
from placebot.system.errors import CellProcessError
from placebot.system.process import PlacebotProcess


def ground_truth(session: Any, prefix: str, settle_timeout_s: float) -> dict:
    """The cell's ground truth once the released object is judged (``outcome.state`` is
    ``settled``), or the last one read when ``settle_timeout_s`` [s] passes ({} if none)."""
    deadline = time.monotonic() + settle_timeout_s
    truth: dict = {}
    while time.monotonic() < deadline:
        replies = list(session.get(f"{prefix}/sim/ground_truth", timeout=5.0))
        if replies and replies[0].ok is not None:
            truth = loads(replies[0].ok.payload.to_bytes())
            if truth.get("outcome", {}).get("state") == "settled":
                return truth
        time.sleep(0.1)
    return truth


def ask_place(
    session: Any, prefix: str, request: dict, timeout_s: float, daemon: PlacebotProcess | None = None
) -> dict:
    """Send ``request`` on ``{prefix}/place`` and return its one decoded reply (a success or an
    error reply); :class:`CellProcessError` when no reply comes within ``timeout_s`` [s]."""
    replies = list(session.get(f"{prefix}/place", payload=dumps(request), timeout=timeout_s))
    if len(replies) != 1 or replies[0].ok is None:
        tail = f":\n{daemon.tail()}" if daemon is not None else ""
        raise CellProcessError(f"no reply from the daemon to {request} within {timeout_s:.0f} s{tail}")
    return loads(replies[0].ok.payload.to_bytes())


def hand_over(session: Any, prefix: str, grasp: str, timeout_s: float = 5.0) -> dict:
    """Ask the simulated cell to put the object in the gripper at ``grasp`` (``{prefix}/sim/hold``);
    its reply (``{"grasp", "width_m"}``); :class:`CellProcessError` for an error or no reply."""
    replies = list(session.get(f"{prefix}/sim/hold", payload=dumps({"grasp": grasp}), timeout=timeout_s))
    if len(replies) != 1 or replies[0].ok is None:
        raise CellProcessError(f"no reply from the cell to the hand-over in grasp {grasp!r} within {timeout_s:.0f} s")
    reply = loads(replies[0].ok.payload.to_bytes())
    if "error" in reply:
        raise CellProcessError(
            f"the cell refused the hand-over in grasp {grasp!r}: {reply['error']['code']}: {reply['error']['message']}"
        )
    return reply


def place_handing_over(
    session: Any, prefix: str, request: dict, timeout_s: float, daemon: PlacebotProcess | None = None
) -> tuple[dict | None, dict]:
    """Place with the grasp the daemon chooses: a plan-only request (``"grasp": "any"``), the
    object handed over into the cell's gripper in the grasp it names (``{prefix}/sim/hold``),
    then ``request`` with that grasp. (the plan-only reply, the executing reply); when the plan
    fails its error reply is both (nothing moved, nothing was handed over)."""
    plan_req = request | {
        "request_id": f"{request.get('request_id', 'place')}-plan",
        "execute": False,
        "plan": True,
        "grasp": "any",
    }
    planned = ask_place(session, prefix, plan_req, timeout_s, daemon)
    if "error" in planned:
        return planned, planned
    grasp = planned["plan"]["grasp"]
    hand_over(session, prefix, grasp)
    return planned, ask_place(session, prefix, request | {"grasp": grasp}, timeout_s, daemon)
