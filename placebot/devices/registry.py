"""Implementations of the device interfaces by kind and name (as lerobot registers its
robots): ``@register_device("arm", "zenoh")`` on a class, then ``make_device("arm", "zenoh",
**options)``. A configuration names a device by these two strings only."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any, TypeVar

from placebot.devices.arm import Arm
from placebot.devices.camera import Camera
from placebot.devices.errors import UnknownDeviceError
from placebot.devices.gripper import Gripper
from placebot.errors import choices

KINDS: dict[str, type] = {"arm": Arm, "gripper": Gripper, "camera": Camera}
_REGISTRY: dict[str, dict[str, type]] = {k: {} for k in KINDS}
_BUILTIN_MODULES = ("placebot.devices.zenoh_arm", "placebot.devices.zenoh_gripper", "placebot.devices.zenoh_camera")

C = TypeVar("C", bound=type)


def _check_kind(kind: str) -> None:
    if kind not in KINDS:
        raise UnknownDeviceError(f"unknown device kind {kind!r}; valid kinds: {choices(KINDS)}")


def register_device(kind: str, name: str) -> Callable[[C], C]:
    """Class decorator: register an implementation of ``kind``'s interface under ``name``."""
    _check_kind(kind)

    def deco(cls: C) -> C:
        if not issubclass(cls, KINDS[kind]):
            raise UnknownDeviceError(f"{cls.__name__} does not implement the {kind} interface {KINDS[kind].__name__}")
        _REGISTRY[kind][name] = cls
        return cls

    return deco


def _load_builtins() -> None:
    for mod in _BUILTIN_MODULES:
        importlib.import_module(mod)


def device_types(kind: str) -> tuple[str, ...]:
    """The names registered for ``kind``, sorted."""
    _check_kind(kind)
    _load_builtins()
    return tuple(sorted(_REGISTRY[kind]))


def make_device(kind: str, name: str, **options: Any) -> Any:
    """A new ``kind`` device of implementation ``name``, built with ``options``."""
    valid = device_types(kind)
    if name not in _REGISTRY[kind]:
        listed = choices(valid) if valid else "(none registered yet)"
        raise UnknownDeviceError(f"unknown {kind} type {name!r}; valid types: {listed}")
    return _REGISTRY[kind][name](**options)
