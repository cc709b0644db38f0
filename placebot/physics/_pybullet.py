"""PyBullet, without its banner.

PyBullet's C code prints ``pybullet build time: ...`` on standard output when a client
connects, which would corrupt machine-readable output such as ``placebot shapes list --json``
or ``placebot dataset build`` piped into another program. :func:`connect_direct` connects
with file descriptor 1 pointed at /dev/null and C's stdout buffer flushed there. Import
``pb`` from here and connect through :func:`connect_direct`.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator

import pybullet as pb

__all__ = ["connect_direct", "pb"]


def _flush_c_stdio() -> None:
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


@contextlib.contextmanager
def _stdout_to_devnull() -> Iterator[None]:
    sys.stdout.flush()
    _flush_c_stdio()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
        _flush_c_stdio()
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def connect_direct() -> int:
    """A headless PyBullet client id (negative on failure), banner suppressed."""
    with _stdout_to_devnull():
        return pb.connect(pb.DIRECT)
