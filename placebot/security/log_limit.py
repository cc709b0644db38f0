"""Rate-limited logging: at most ``per_interval`` lines per kind of message every
``interval_s`` [s]; the next line after a quiet spell says how many were suppressed. A flood
of hostile requests thus writes a few lines a second, not one per request."""

from __future__ import annotations

import logging
import threading
import time


class LogLimiter:
    """``log(logger, level, kind, fmt, *args)``: log unless ``kind`` already logged
    ``per_interval`` lines in the current interval."""

    def __init__(self, per_interval: int = 5, interval_s: float = 10.0) -> None:
        self.per_interval, self.interval_s = per_interval, interval_s
        self._state: dict[str, tuple[float, int, int]] = {}  # kind -> (interval start, logged, suppressed)
        self._lock = threading.Lock()

    def log(self, logger: logging.Logger, level: int, kind: str, fmt: str, *args: object) -> bool:
        """True when the line was written."""
        now = time.monotonic()
        with self._lock:
            start, logged, suppressed = self._state.get(kind, (now, 0, 0))
            if now - start >= self.interval_s:
                start, logged = now, 0
            if logged >= self.per_interval:
                self._state[kind] = (start, logged, suppressed + 1)
                return False
            self._state[kind] = (start, logged + 1, 0)
        if suppressed:
            fmt = f"{fmt} ({suppressed} similar line(s) suppressed)"
        logger.log(level, fmt, *args)
        return True
