"""Strict JSON for wire payloads (Zenoh messages): UTF-8, no NaN or Infinity, no duplicate keys.

Python's ``json`` reads ``NaN``, ``Infinity`` and ``-Infinity`` by default and writes them
too; neither is JSON. Here reading them is an error naming the token, as is a number too large
for a double (``1e400``) and a key that appears twice in one object.
"""

from __future__ import annotations

import json
import math
from typing import Any


class PayloadError(ValueError):
    """A payload is not strict JSON; ``kind`` is ``"json"`` (not JSON or not UTF-8),
    ``"duplicate"`` (a key twice in one object) or ``"non_finite"`` (NaN, Infinity or an
    overflowing number)."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind


def _reject_constant(token: str) -> Any:
    raise PayloadError(
        "non_finite", f"the payload holds {token}, which is not a finite number; JSON numbers must be finite"
    )


def _parse_float(text: str) -> float:
    v = float(text)
    if not math.isfinite(v):
        raise PayloadError("non_finite", f"the number {text} overflows a double; numbers must be finite")
    return v


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise PayloadError("duplicate", f"the key {k!r} appears twice in one object")
        out[k] = v
    return out


def loads(payload: bytes | str, allow_non_finite: bool = False) -> Any:
    """Parse strict JSON; raise :class:`PayloadError` naming what is wrong.

    With ``allow_non_finite`` the tokens ``NaN``, ``Infinity``, ``-Infinity`` and overflowing
    numbers are read as ``float`` NaN and infinities instead, for a caller that reports them
    per field (the place request, whose id should be echoed in the error)."""
    if isinstance(payload, (bytes, bytearray, memoryview)):
        try:
            text = bytes(payload).decode("utf-8")
        except UnicodeDecodeError as exc:
            raise PayloadError(
                "json", f"the payload is not UTF-8 text (byte {exc.start}); expected UTF-8 JSON"
            ) from exc
    else:
        text = payload
    try:
        if allow_non_finite:
            return json.loads(text, object_pairs_hook=_no_duplicates)
        return json.loads(
            text, parse_constant=_reject_constant, parse_float=_parse_float, object_pairs_hook=_no_duplicates
        )
    except PayloadError:
        raise
    except json.JSONDecodeError as exc:
        raise PayloadError(
            "json", f"the payload is not JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
        ) from exc
    except RecursionError as exc:
        raise PayloadError("json", "the payload nests too deeply") from exc


def dumps(obj: Any) -> bytes:
    """Encode as compact UTF-8 JSON; raise ``ValueError`` for a non-finite number."""
    return json.dumps(obj, allow_nan=False, separators=(",", ":"), ensure_ascii=False).encode("utf-8")
