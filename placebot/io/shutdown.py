"""A shutdown request that a signal (SIGTERM, SIGINT) or any thread can make, and that a
long-running node's main loop waits on."""

from __future__ import annotations

import signal
import threading
from typing import Any


class ShutdownRequest:
    """Set once, with the reason; :meth:`wait` returns True once it is set."""

    def __init__(self) -> None:
        self._event = threading.Event()
        self.reason = ""

    def request(self, reason: str) -> None:
        self.reason = reason
        self._event.set()

    def wait(self, timeout_s: float) -> bool:
        """True when shutdown was requested; else False after ``timeout_s`` [s]."""
        return self._event.wait(timeout_s)

    def is_set(self) -> bool:
        return self._event.is_set()

    def install_signal_handlers(self) -> None:
        """SIGTERM and SIGINT request the shutdown (only from the main thread, as Python allows)."""
        if threading.current_thread() is not threading.main_thread():
            return

        def on_signal(signum: int, _frame: Any) -> None:
            self.request(signal.Signals(signum).name)

        signal.signal(signal.SIGTERM, on_signal)
        signal.signal(signal.SIGINT, on_signal)
