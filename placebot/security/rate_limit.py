"""A per-client token bucket: each key may take ``burst`` at once and ``rate_per_s`` [1/s] on
average; the buckets of at most ``max_keys`` clients are kept (the longest idle dropped
first), so a flood of new client ids costs bounded memory."""

from __future__ import annotations

import threading
import time
from collections import OrderedDict


class RateLimiter:
    """``allow(key)`` is True when ``key`` has a token left (and takes it). ``rate_per_s`` 0
    turns the limit off."""

    def __init__(self, rate_per_s: float, burst: int, max_keys: int = 10000) -> None:
        self.rate_per_s, self.burst, self.max_keys = float(rate_per_s), int(burst), int(max_keys)
        self._buckets: OrderedDict[str, tuple[float, float]] = OrderedDict()  # key -> (tokens, monotonic time)
        self._lock = threading.Lock()

    def allow(self, key: str, now: float | None = None) -> bool:
        if self.rate_per_s <= 0:
            return True
        t = time.monotonic() if now is None else now
        with self._lock:
            tokens, last = self._buckets.pop(key, (float(self.burst), t))
            tokens = min(float(self.burst), tokens + (t - last) * self.rate_per_s)
            ok = tokens >= 1.0
            self._buckets[key] = (tokens - 1.0 if ok else tokens, t)
            while len(self._buckets) > self.max_keys:
                self._buckets.popitem(last=False)
            return ok

    def __len__(self) -> int:
        with self._lock:
            return len(self._buckets)
