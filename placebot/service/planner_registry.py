"""The planners the daemon can be configured with: ``planning.planner`` is a registered name
(``"viper-s850"`` ships with placebot), ``"module:attribute"`` of any factory
``(config) -> Planner``, or ``"none"`` (no planner)."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

from placebot.errors import PlacebotError, choices
from placebot.service.errors import ServiceConfigError
from placebot.service.planner import Planner


def _viper_s850(config: Any) -> Planner:
    from placebot.service.viper_planner import make_viper_planner  # Pinocchio and the arm model: loaded on use

    return make_viper_planner(config)


_PLANNERS: dict[str, Callable[[Any], Planner]] = {"viper-s850": _viper_s850}
"""name -> factory; the ones that ship with placebot import their modules on use."""


def register_planner(name: str, factory: Callable[[Any], Planner]) -> None:
    """Make ``factory(config) -> Planner`` available as ``planning.planner = name``."""
    if name == "none" or ":" in name:
        raise ServiceConfigError(
            f"a planner cannot be registered as {name!r} ('none' and 'module:attribute' are reserved)"
        )
    _PLANNERS[name] = factory


def planner_names() -> tuple[str, ...]:
    return ("none",) + tuple(sorted(_PLANNERS))


def make_planner(name: str, config: Any) -> Planner | None:
    """The planner configured as ``name`` (None for ``"none"``)."""
    if name == "none":
        return None
    if name in _PLANNERS:
        factory = _PLANNERS[name]
    elif ":" in name:
        module, _, attr = name.partition(":")
        try:
            factory = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError) as exc:
            raise ServiceConfigError(f"planning.planner {name!r} cannot be imported: {exc}") from exc
    else:
        raise ServiceConfigError(f"unknown planner {name!r}; valid: {choices(planner_names())}, or 'module:attribute'")
    try:
        planner = factory(config)
    except PlacebotError:
        raise
    except Exception as exc:
        raise ServiceConfigError(f"planning.planner {name!r} could not be made: {type(exc).__name__}: {exc}") from exc
    if not isinstance(planner, Planner):
        raise ServiceConfigError(f"planning.planner {name!r} made a {type(planner).__name__}, not a Planner")
    return planner
