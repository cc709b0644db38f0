"""The gripper on the SmartController's digital I/O: which ``SIGNAL`` outputs drive its valve
and which sensor inputs report its plates, with its timings (the ``[viper.gripper]`` table)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, model_validator


class GripperIOConfig(BaseModel):
    """The parallel-plate gripper (5 cm stroke, no force feedback) on the controller's I/O.

    eV+ numbers digital outputs 1-512 and inputs 1001-1512: ``open_output`` and
    ``close_output`` are the two solenoid outputs (a 5/2 valve: one on, the other off),
    ``open_input`` and ``closed_input`` the reed switches that report the plates fully open
    and fully closed (fully closed means nothing was gripped). ``open_time_s`` and
    ``close_time_s`` [s] are the plates' stroke times; a command not confirmed by its sensor
    within ``timeout_s`` [s] fails (a closing that stops short of ``closed_input`` after
    ``close_time_s`` holds something)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    open_output: int = Field(default=1, ge=1, le=512, description="SIGNAL output that opens the plates")
    close_output: int = Field(default=2, ge=1, le=512, description="SIGNAL output that closes the plates")
    open_input: int = Field(default=1001, ge=1001, le=1032, description="sensor input: plates fully open")
    closed_input: int = Field(default=1002, ge=1001, le=1032, description="sensor input: plates fully closed")
    max_opening_m: float = Field(default=0.05, gt=0, le=0.2, description="the stroke [m]")
    open_time_s: float = Field(default=0.5, gt=0, le=10, description="time to open fully [s]")
    close_time_s: float = Field(default=0.5, gt=0, le=10, description="time to close fully [s]")
    timeout_s: float = Field(default=2.0, gt=0, le=30, description="a command not confirmed by then fails [s]")

    @model_validator(mode="after")
    def _distinct(self) -> GripperIOConfig:
        if self.open_output == self.close_output:
            raise ValueError(f"open_output and close_output must differ, both are {self.open_output}")
        if self.open_input == self.closed_input:
            raise ValueError(f"open_input and closed_input must differ, both are {self.open_input}")
        if self.timeout_s <= max(self.open_time_s, self.close_time_s):
            raise ValueError(
                f"timeout_s {self.timeout_s} must be longer than the stroke times "
                f"({self.open_time_s} s open, {self.close_time_s} s close)"
            )
        return self

    def input_bit(self, signal: int) -> int:
        """The bit of input ``signal`` in FEEDBACK's input mask (1001 is bit 0)."""
        return 1 << (signal - 1001)
