"""PyBullet, without its banner.

PyBullet's C code prints ``pybullet build time: ...`` on standard error whenever a process
loads it and connects, one line per worker process, which buries the messages a user should
read. This module loads it, and :func:`connect_direct` connects, with file descriptor 2 pointed
at /dev/null for that moment only. Import ``pb`` from here and connect through
:func:`connect_direct`.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator

__all__ = ["connect_direct", "pb"]


def _flush_c_stdio() -> None:
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


@contextlib.contextmanager
def _stderr_to_devnull() -> Iterator[None]:
    sys.stderr.flush()
    _flush_c_stdio()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        yield
        _flush_c_stdio()
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


with _stderr_to_devnull():
    import pybullet as pb


def connect_direct() -> int:
    """A headless PyBullet client id (negative on failure), banner suppressed."""
    with _stderr_to_devnull():
        return pb.connect(pb.DIRECT)
