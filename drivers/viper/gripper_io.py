"""The gripper on the controller's digital I/O, as the node sees it: a command sets the
valve's two ``SIGNAL`` outputs, and each FEEDBACK's input mask tells whether the plates are
fully open or fully closed. Pure logic on the node's clock; the node sends the signals and
answers the command when :meth:`GripperIO.update` says the plates stopped.

- ``open``: done when ``open_input`` is on (the plates open fully: a binary valve has no
  partial opening; the state says the real width, ``max_opening_m``);
- ``close``: done when ``closed_input`` is on (nothing gripped: width 0), or
  ``HOLD_AFTER x close_time_s`` after the command with neither sensor on: the plates stopped on an object (``holding``;
  with no width sensor the state's width is the commanded one);
- no confirmation within ``timeout_s`` (the plates never left the open sensor, or never reached
  it) fails with a message naming the input.
"""

from __future__ import annotations

from dataclasses import dataclass

from drivers.viper.gripper_config import GripperIOConfig
from placebot.devices.errors import CommandError
from placebot.devices.gripper import GripperState

HOLD_AFTER = 1.25
"""A closing with neither sensor on this many stroke times after the command holds something."""


@dataclass
class _Pending:
    command: str
    width_m: float | None
    t0_s: float
    left_open: bool = False


class GripperIO:
    """The gripper's state from its sensors, and the command under way."""

    def __init__(self, config: GripperIOConfig) -> None:
        self.config = config
        self.width_m = config.max_opening_m
        self.holding = False
        self.pending: _Pending | None = None
        self.stamp_s = 0.0

    def signals_for(self, command: str, width_m: float | None, now_s: float) -> list[int]:
        """Begin ``command``; the eV+ SIGNAL arguments that carry it out. Raises
        :class:`CommandError` (``out_of_limits``, ``busy``)."""
        c = self.config
        if width_m is not None and not 0.0 <= width_m <= c.max_opening_m:
            raise CommandError("out_of_limits", f"gripper width_m {width_m} m is outside [0, {c.max_opening_m:.3f}] m")
        if self.pending is not None:
            raise CommandError("busy", "the gripper is moving; wait for the reply to its command")
        self.pending = _Pending(command, width_m, now_s)
        if command == "open":
            return [c.open_output, -c.close_output]
        return [c.close_output, -c.open_output]

    def state(self) -> GripperState:
        return GripperState(self.stamp_s, self.width_m, self.holding, self.pending is not None)

    def update(self, inputs: int, now_s: float) -> tuple[GripperState | None, str | None]:
        """Read the sensors at ``now_s`` [s]; (the state when the command under way ended,
        or the failure message when it timed out)."""
        c = self.config
        self.stamp_s = now_s
        is_open = bool(inputs & c.input_bit(c.open_input))
        is_closed = bool(inputs & c.input_bit(c.closed_input))
        p = self.pending
        if p is None:
            if is_open:
                self.width_m, self.holding = c.max_opening_m, False
            elif is_closed:
                self.width_m, self.holding = 0.0, False
            return None, None
        elapsed = now_s - p.t0_s
        if p.command == "open":
            if is_open:
                self.width_m, self.holding, self.pending = c.max_opening_m, False, None
                return self.state(), None
            if elapsed > c.timeout_s:
                self.pending = None
                return None, f"the gripper did not open: input {c.open_input} stayed off for {c.timeout_s} s"
            return None, None
        p.left_open = p.left_open or not is_open
        if is_closed:
            self.width_m, self.holding, self.pending = 0.0, False, None
            return self.state(), None
        if p.left_open and elapsed >= HOLD_AFTER * c.close_time_s:
            self.width_m, self.holding, self.pending = (p.width_m or 0.0), True, None
            return self.state(), None
        if elapsed > c.timeout_s:
            self.pending = None
            return None, f"the gripper did not close: input {c.open_input} stayed on for {c.timeout_s} s"
        return None, None
