"""The kinematic model inside the controller emulator: a buffer of joint points played at the
controller's trajectory period, the joints following the command with a first-order lag (the
following error), a stop that slows the trajectory's clock to zero along its path, and the
gripper's plates moving towards their valve's side. Pure numpy; no clocks or sockets."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drivers.viper import wire

HOLD_DEG = 1e-3
"""With no trajectory, joints this close [deg] to the command are held exactly at it."""


@dataclass
class Playback:
    """Trajectory ``traj_no``: its points (N, 6) [deg] at ``period_s`` [s], its clock ``tau_s``
    [s] running at ``rate`` (1; ramping to 0 after a stop at ``ramp_per_s`` [1/s])."""

    traj_no: int
    points_deg: np.ndarray
    period_s: float
    tau_s: float = 0.0
    rate: float = 1.0
    ramp_per_s: float = 0.0
    fresh: bool = True
    """Not stepped yet: its first step does not advance the clock (the step's time passed
    before it started, e.g. a stalled tick of a loaded machine)."""

    @property
    def duration_s(self) -> float:
        return (len(self.points_deg) - 1) * self.period_s

    @property
    def index(self) -> int:
        return min(len(self.points_deg) - 1, int(self.tau_s / self.period_s))

    def command(self) -> np.ndarray:
        """The commanded joints [deg] at the clock's time: linear between points."""
        if len(self.points_deg) == 1 or self.tau_s >= self.duration_s:
            return self.points_deg[-1].copy()
        i = int(self.tau_s / self.period_s)
        s = self.tau_s / self.period_s - i
        return (1 - s) * self.points_deg[i] + s * self.points_deg[i + 1]

    def advance(self, dt_s: float) -> None:
        if self.fresh:
            self.fresh = False
            return
        if self.ramp_per_s > 0:
            nxt = max(0.0, self.rate - self.ramp_per_s * dt_s)
            self.tau_s += 0.5 * (self.rate + nxt) * dt_s
            self.rate = nxt
        else:
            self.tau_s += dt_s
        self.tau_s = min(self.tau_s, self.duration_s)


class ArmModel:
    """Six joints [deg] that follow the commanded ones with time constant ``lag_s`` [s];
    ``decel_deg_s2`` (6,) bounds how fast a stop slows them."""

    def __init__(self, q0_deg: np.ndarray, lag_s: float, decel_deg_s2: np.ndarray) -> None:
        self.q = np.asarray(q0_deg, dtype=float).copy()
        self.qd = np.zeros(wire.N_JOINTS)
        self.q_cmd = self.q.copy()
        self.lag_s = float(lag_s)
        self.decel = np.asarray(decel_deg_s2, dtype=float)
        self.playback: Playback | None = None

    def start(self, playback: Playback) -> None:
        self.playback = playback

    def stop(self) -> None:
        """Begin a stop along the path: the clock's rate ramps to 0 in ``max |qd| / decel``."""
        p = self.playback
        if p is None or p.ramp_per_s > 0:
            return
        t_stop = max(1e-3, float(np.max(np.abs(self.qd) / self.decel)))
        p.ramp_per_s = 1.0 / t_stop

    def brake(self) -> None:
        """Hold where the joints are now (an e-stop's brakes, a dropped link's halt)."""
        self.playback = None
        self.q_cmd = self.q.copy()
        self.qd[:] = 0.0

    def step(self, dt_s: float) -> None:
        if self.playback is not None:
            self.playback.advance(dt_s)
            self.q_cmd = self.playback.command()
        a = 1.0 - np.exp(-dt_s / self.lag_s) if self.lag_s > 0 else 1.0
        q_new = self.q + a * (self.q_cmd - self.q)
        if self.playback is None and np.max(np.abs(self.q_cmd - q_new)) < HOLD_DEG:
            q_new = self.q_cmd.copy()  # in position: the servo holds the commanded joints
        self.qd = (q_new - self.q) / dt_s
        self.q = q_new

    @property
    def following_error_deg(self) -> float:
        return float(np.max(np.abs(self.q_cmd - self.q)))


class PlatesModel:
    """The gripper's opening [m] moving at ``max_opening_m / stroke_s`` towards open or closed,
    stopping on an object of ``object_width_m`` (None: nothing between the plates)."""

    def __init__(self, max_opening_m: float, open_time_s: float, close_time_s: float) -> None:
        self.max_opening_m = float(max_opening_m)
        self.open_speed = self.max_opening_m / open_time_s
        self.close_speed = self.max_opening_m / close_time_s
        self.width_m = self.max_opening_m
        self.object_width_m: float | None = None
        self.stuck = False

    def step(self, dt_s: float, opening: bool, closing: bool) -> None:
        if self.stuck or opening == closing:  # no air, or both valves: the plates stay
            return
        if opening:
            self.width_m = min(self.max_opening_m, self.width_m + self.open_speed * dt_s)
        else:
            stop_at = 0.0 if self.object_width_m is None else min(self.object_width_m, self.max_opening_m)
            if self.width_m > stop_at:
                self.width_m = max(stop_at, self.width_m - self.close_speed * dt_s)

    @property
    def fully_open(self) -> bool:
        return self.width_m >= self.max_opening_m - 1e-6

    @property
    def fully_closed(self) -> bool:
        return self.width_m <= 1e-6
