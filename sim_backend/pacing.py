"""Pacing sim time against wall time (``realtime_factor``): how long to wait before the next
physics step. Pure arithmetic on the two clocks; the node does the waiting.

With a factor ``f > 0`` sim time runs ``f`` times as fast as wall time from an anchor (the
first step, or the last time the pace changed); a cell that falls more than ``max_lag_s``
behind (the machine is too slow for the factor) drops the lag instead of racing to catch
up. With ``f = 0`` it runs as fast as it can while ``active`` (something moves), and at real
time while idle.
"""

from __future__ import annotations

MAX_LAG_S = 0.1
"""A cell this far [s, wall] behind its pace gives up the lag."""


class Pacer:
    """The wall-time schedule of sim time at ``realtime_factor`` (>= 0)."""

    def __init__(self, realtime_factor: float, max_lag_s: float = MAX_LAG_S) -> None:
        self.factor = float(realtime_factor)
        self.max_lag_s = float(max_lag_s)
        self._anchor: tuple[float, float] | None = None  # (sim_s, wall_s)
        self._pace = 0.0
        self.lags = 0  # how often the lag was dropped

    def delay_s(self, sim_s: float, wall_s: float, active: bool) -> float:
        """How long [s, wall] to wait before stepping on from sim time ``sim_s`` [s] at wall
        time ``wall_s`` [s]; 0 for at once."""
        pace = self.factor if self.factor > 0 else (0.0 if active else 1.0)
        if pace == 0.0:
            self._anchor, self._pace = None, 0.0
            return 0.0
        if self._anchor is None or pace != self._pace:
            self._anchor, self._pace = (sim_s, wall_s), pace
            return 0.0
        sim0, wall0 = self._anchor
        due = wall0 + (sim_s - sim0) / pace
        if wall_s - due > self.max_lag_s:
            self._anchor = (sim_s, wall_s)
            self.lags += 1
            return 0.0
        return max(0.0, due - wall_s)
