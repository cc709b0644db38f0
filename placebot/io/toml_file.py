"""Reading a TOML file with errors that name the file and what is wrong with it, and writing
one (``placebot config show``)."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path
from typing import Any

from placebot.errors import PlacebotError


def read_toml(path: str | Path, error: type[PlacebotError]) -> dict[str, Any]:
    """The parsed document at ``path``; ``error`` (a placebot error class) when the file is
    missing, unreadable or not valid TOML."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise error(f"configuration file {str(p)!r} does not exist") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"configuration file {str(p)!r} cannot be read: {exc}") from exc
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"configuration file {str(p)!r} is not valid TOML: {exc}") from exc


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError(f"TOML holds no {v!r} here: give a finite number")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a TOML basic string
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write a {type(v).__name__} as a TOML value")


def dumps_toml(doc: dict[str, Any], comments: dict[str, str] | None = None) -> str:
    """``doc`` (nested dicts of strings, numbers, booleans and lists) as TOML text: the scalar
    keys of each table first, then its sub-tables as ``[a.b]``; ``comments`` maps a table's
    dotted name to a comment line written above it."""
    comments = comments or {}
    out: list[str] = []

    def table(name: str, d: dict[str, Any]) -> None:
        scalars = {k: v for k, v in d.items() if not isinstance(v, dict)}
        if name and (scalars or len(scalars) == len(d)):  # no bare [a] above [a.b] tables
            if out:
                out.append("")
            if name in comments:
                out.append(f"# {comments[name]}")
            out.append(f"[{name}]")
        out.extend(f"{_key(k)} = {_value(v)}" for k, v in scalars.items())
        for k, v in d.items():
            if isinstance(v, dict):
                table(f"{name}.{_key(k)}" if name else _key(k), v)

    table("", doc)
    return "\n".join(out) + "\n"


def _key(k: str) -> str:
    return k if k and all(c.isalnum() or c in "-_" for c in k) else json.dumps(k)
