"""Small, pure checks shared by the ``__post_init__`` of every typed config or params dataclass.

Each helper reads named fields of a dataclass instance and raises the error class it is given
(``ShapeParamsError``, ``PhysicsConfigError``, ``CandidateError``, ...) with a message of the
form ``"<ClassName>.<field> must be ..., got <value!r>"``, so that the caller's package keeps
its own exception type and every family or config reports bad values the same way.

A number here is an ``int`` or ``float`` (numpy floats included, as they subclass ``float``);
a ``bool`` is not a number, although Python's ``bool`` subclasses ``int``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable


def _is_finite_number(v: object) -> bool:
    """True for a finite ``int`` or ``float`` that is not a ``bool``."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def check_positive(
    obj: object,
    *names: str,
    error: type[Exception],
    what: str = "a positive finite number",
) -> None:
    """Raise ``error`` unless each named field of ``obj`` is a finite number > 0.

    ``what`` completes the message "``<Class>.<name> must be {what}, got {value!r}``"; pass
    e.g. ``"a positive number of metres"`` for lengths. The fields are checked in order and
    the first bad one is reported.
    """
    for n in names:
        v = getattr(obj, n)
        if not (_is_finite_number(v) and v > 0):
            raise error(f"{type(obj).__name__}.{n} must be {what}, got {v!r}")


def check_nonnegative(obj: object, *names: str, error: type[Exception]) -> None:
    """Raise ``error`` unless each named field of ``obj`` is a finite number >= 0."""
    for n in names:
        v = getattr(obj, n)
        if not (_is_finite_number(v) and v >= 0):
            raise error(f"{type(obj).__name__}.{n} must be a finite number >= 0, got {v!r}")


def check_int(
    obj: object,
    name: str,
    minimum: int,
    error: type[Exception],
    maximum: int | None = None,
) -> None:
    """Raise ``error`` unless field ``name`` of ``obj`` is an ``int`` (not a ``bool``) in range.

    The range is ``[minimum, maximum]``, or ``>= minimum`` when ``maximum`` is None.
    """
    v = getattr(obj, name)
    ok = isinstance(v, int) and not isinstance(v, bool) and v >= minimum and (maximum is None or v <= maximum)
    if ok:
        return
    cls = type(obj).__name__
    if maximum is None:
        raise error(f"{cls}.{name} must be an integer >= {minimum}, got {v!r}")
    raise error(f"{cls}.{name} must be an integer in [{minimum}, {maximum}], got {v!r}")


def check_min_thickness(
    obj: object,
    names: Iterable[str],
    minimum_m: float,
    error: type[Exception],
    *,
    tolerance_m: float = 0.0,
) -> None:
    """Raise ``error`` if any named field of ``obj`` [m] is thinner than ``minimum_m`` [m].

    A part thinner than ``minimum_m`` tunnels or jitters in the simulation. ``tolerance_m``
    [m] lets a value that rounding put just below the minimum pass (``v < minimum_m -
    tolerance_m`` fails). The fields are expected to have passed :func:`check_positive`.
    """
    for n in names:
        v = getattr(obj, n)
        if v < minimum_m - tolerance_m:
            raise error(
                f"{type(obj).__name__}.{n} = {v} m is thinner than {minimum_m} m, too thin for a stable simulation"
            )
