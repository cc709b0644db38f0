"""The base of every configuration section: a frozen pydantic v2 model whose validation errors
become the owning package's error, with a message that names the bad key and what it accepts.

A section declares its keys as typed fields with their constraints (``Field(ge=..., gt=...)``)
and sets ``config_error`` to its package's error class. Built with bad values it raises that
error, e.g. ``SimConfig.physics_rate_hz must be a number in [240, 2000], got 100`` or
``unknown key(s) 'speed' in [sim]; valid keys: 'realtime_factor', ...``. A number is an ``int``
or a finite ``float`` (never a ``bool``, never a string), a list of numbers becomes a tuple.
"""

from __future__ import annotations

import types
import typing
from collections.abc import Mapping
from typing import Annotated, Any, ClassVar, Literal

import annotated_types as at
from pydantic import AllowInfNan, BaseModel, ConfigDict, Field, Strict, ValidationError
from pydantic.fields import FieldInfo

from placebot.errors import PlacebotError, choices

Int = Annotated[int, Strict()]
"""An integer (not a bool, not a string)."""
Float = Annotated[float, Strict(), AllowInfNan(False)]
"""A finite number (an int is accepted and becomes a float)."""
Bool = Annotated[bool, Strict()]
Str = Annotated[str, Strict()]

__all__ = ["Bool", "ConfigModel", "Field", "Float", "Int", "Str", "describe_errors"]


def _num(v: object) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def _range(metadata: list[Any]) -> str:
    lo: Any = None
    hi: Any = None
    lo_open = hi_open = False
    for m in metadata:
        if isinstance(m, at.Ge):
            lo = m.ge
        elif isinstance(m, at.Gt):
            lo, lo_open = m.gt, True
        elif isinstance(m, at.Le):
            hi = m.le
        elif isinstance(m, at.Lt):
            hi, hi_open = m.lt, True
    if lo is not None and hi is not None:
        return f" in {'(' if lo_open else '['}{_num(lo)}, {_num(hi)}{')' if hi_open else ']'}"
    if lo is not None:
        return f" {'>' if lo_open else '>='} {_num(lo)}"
    if hi is not None:
        return f" {'<' if hi_open else '<='} {_num(hi)}"
    return ""


def _lengths(metadata: list[Any]) -> tuple[int | None, int | None]:
    lo = hi = None
    for m in metadata:
        if isinstance(m, at.MinLen):
            lo = m.min_length
        elif isinstance(m, at.MaxLen):
            hi = m.max_length
    return lo, hi


def _describe_type(tp: Any, metadata: list[Any]) -> str:
    """What a value of annotation ``tp`` with constraints ``metadata`` must be, in words."""
    metadata = [x for m in metadata for x in (m.metadata if isinstance(m, FieldInfo) else [m])]
    origin = typing.get_origin(tp)
    if origin is Annotated:
        base, *extra = typing.get_args(tp)
        return _describe_type(base, list(extra) + list(metadata))
    if origin is Literal:
        return f"one of {choices(typing.get_args(tp))}"
    if origin in (typing.Union, types.UnionType):
        members = [a for a in typing.get_args(tp) if a is not type(None)]
        text = " or ".join(_describe_type(a, metadata) for a in members)
        return text + (" or null" if len(members) < len(typing.get_args(tp)) else "")
    if origin is tuple:
        args = typing.get_args(tp)
        lo, hi = _lengths(metadata)
        if len(args) == 2 and args[1] is Ellipsis:
            item = _describe_type(args[0], [])
            plural = item.replace("a finite number", "finite numbers").replace("an integer", "integers")
            plural = plural.replace("a string", "strings").replace("a list of", "lists of")
            if lo is not None and lo == hi:
                return f"a list of {lo} {plural}"
            if lo is not None and hi is not None:
                return f"a list of {lo} to {hi} {plural}"
            if lo:
                return f"a list of {lo} or more {plural}"
            return f"a list of {plural}"
        return f"a list of {len(args)} values"
    if tp is bool:
        return "true or false"
    if tp is int:
        return "an integer" + _range(metadata)
    if tp is float:
        return "a finite number" + _range(metadata)
    if tp is str:
        lo, _ = _lengths(metadata)
        return "a non-empty string" if lo else "a string"
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return f"a table of {tp.__name__}"
    return getattr(tp, "__name__", str(tp))


UNITS: tuple[tuple[str, str], ...] = (
    ("_rad_s3", "rad/s^3"),
    ("_rad_s2", "rad/s^2"),
    ("_rad_s", "rad/s"),
    ("_m_s2", "m/s^2"),
    ("_m_s", "m/s"),
    ("_hz", "Hz"),
    ("_rad", "rad"),
    ("_deg", "deg"),
    ("_s", "s"),
    ("_m", "m"),
)
"""The unit of a key, by the suffix of its name (the longest first)."""


def unit_of(name: str) -> str:
    """The unit of key ``name`` from its suffix (``timeout_s``: ``s``), or ""."""
    return next((u for suffix, u in UNITS if name.endswith(suffix)), "")


def accepted(info: FieldInfo, name: str = "") -> str:
    """What field ``info`` (key ``name``) accepts, in words (e.g. ``an integer in [1, 1000]``,
    ``a finite number > 0 [s]``)."""
    text = _describe_type(info.annotation, list(info.metadata))
    unit = unit_of(name)
    return f"{text} [{unit}]" if unit and "number" in text else text


def _path(loc: tuple[int | str, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def describe_errors(model: type[BaseModel], exc: ValidationError) -> str:
    """One sentence per error of ``exc``, each naming ``Model.key`` and what it accepts."""
    name = model.__name__
    unknown = [str(e["loc"][0]) for e in exc.errors() if e["type"] == "extra_forbidden" and len(e["loc"]) == 1]
    out = []
    if unknown:
        out.append(f"unknown key(s) {choices(unknown)} in {name}; valid keys: {choices(model.model_fields)}")
    items = {e["loc"][0] for e in exc.errors() if len(e["loc"]) == 2 and isinstance(e["loc"][1], int)}
    for e in exc.errors():
        loc, kind = tuple(e["loc"]), e["type"]
        if (kind == "extra_forbidden" and len(loc) == 1) or (kind in ("too_short", "too_long") and loc[0] in items):
            continue  # unknown keys are listed together; a bad item is not also a short list
        if kind == "value_error":
            text = str(e["ctx"]["error"]) if "ctx" in e else e["msg"]
            out.append(f"{name}.{_path(loc)} {text}" if loc and text.startswith("must") else text)
            continue
        if kind == "assertion_error":
            out.append(e["msg"])
            continue
        info = model.model_fields.get(str(loc[0])) if loc else None
        item = _item_type(info.annotation) if info is not None and len(loc) == 2 and isinstance(loc[1], int) else None
        if info is not None and len(loc) == 1:
            what = accepted(info, str(loc[0]))
        elif item is not None:
            what = _describe_type(item, [])
            what += f" [{unit_of(str(loc[0]))}]" if unit_of(str(loc[0])) else ""
        else:
            what = e["msg"].replace("Input should be ", "")
        label = model.item_label(str(loc[0]), loc[1]) if item is not None else ""  # type: ignore[attr-defined]
        text = f"{name}.{_path(loc)}{label} must be {what}, got {e.get('input')!r}"
        if text not in out:
            out.append(text)
    return "; ".join(out)


def _item_type(tp: Any) -> Any:
    """The item type of a ``tuple[X, ...]`` annotation (None for anything else)."""
    if typing.get_origin(tp) is Annotated:
        tp = typing.get_args(tp)[0]
    args = typing.get_args(tp)
    if typing.get_origin(tp) is tuple and len(args) == 2 and args[1] is Ellipsis:
        return args[0]
    return None


class ConfigModel(BaseModel):
    """A configuration section: frozen, no unknown keys, bad values raise ``config_error``."""

    model_config = ConfigDict(
        frozen=True, extra="forbid", arbitrary_types_allowed=True, validate_default=False, protected_namespaces=()
    )
    config_error: ClassVar[type[Exception]] = PlacebotError

    def __init__(self, /, **data: Any) -> None:
        try:
            super().__init__(**data)
        except ValidationError as exc:
            raise type(self).config_error(describe_errors(type(self), exc)) from None

    @classmethod
    def from_table(cls, table: object, where: str) -> Any:
        """The section from a parsed TOML table; ``where`` (e.g. ``[sim] of FILE``) names it in
        errors. Unknown keys are reported with the valid ones."""
        if not isinstance(table, Mapping):
            raise cls.config_error(f"{where} must be a table, got {table!r}")
        valid = cls.keys()
        unknown = sorted(set(table) - set(valid))
        if unknown:
            raise cls.config_error(f"unknown key(s) {choices(unknown)} in {where}; valid keys: {choices(valid)}")
        return cls(**dict(table))

    @classmethod
    def item_label(cls, name: str, index: int) -> str:
        """What item ``index`` of list field ``name`` is, for errors (e.g. `` (joint_3)``)."""
        return ""

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        """The keys a TOML table of this section may have (fields marked ``exclude`` are set by
        code, not by the file)."""
        return tuple(k for k, f in cls.model_fields.items() if not f.exclude)

    def replace(self, **changes: Any) -> Any:
        """A copy with ``changes``, validated again (as :func:`dataclasses.replace`)."""
        return type(self)(**{**self.field_values(), **changes})

    def field_values(self) -> dict[str, Any]:
        """The fields as they are (nested sections stay models), by name, in order."""
        return {k: getattr(self, k) for k in type(self).model_fields}

    def to_json(self) -> dict:
        """The fields as JSON-ready values (tuples become lists, nested sections dicts)."""
        return self.model_dump(mode="json")


def to_toml_value(v: Any) -> Any:
    """``v`` as a value TOML can hold (tuples as lists)."""
    if isinstance(v, (tuple, list)):
        return [to_toml_value(x) for x in v]
    return v
