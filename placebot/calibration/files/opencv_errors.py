"""The reason of an OpenCV parser error, short enough for a message."""

from __future__ import annotations

import cv2


def reason(exc: BaseException) -> str:
    """OpenCV's own reason (``err``) of a ``cv2.error``, or the chained one of a SystemError."""
    inner = exc if isinstance(exc, cv2.error) else exc.__cause__ or exc.__context__
    if isinstance(inner, cv2.error) and getattr(inner, "err", None):
        return str(inner.err)
    return str(inner or exc).strip().splitlines()[-1] if str(inner or exc).strip() else type(exc).__name__
