"""Reading a TOML file with errors that name the file and what is wrong with it."""

from __future__ import annotations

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
