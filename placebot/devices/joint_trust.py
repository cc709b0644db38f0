"""Is a joint state plausible? Pure checks of one joint state against the last one trusted:
finite, within the joint limits (by ``position_margin_rad``) and speeds (by
``velocity_factor``), time going forward, and continuous: no joint moved further since the
last state than its speed limit allows in the time between their stamps (the node's clock:
a simulated cell may run faster than real time) plus ``jump_slack_rad``.

The daemon's arm client (:class:`placebot.devices.zenoh_arm.ZenohArm`) runs every joint
state through :meth:`JointTrust.check`; a state that fails is not used, and the arm is
*untrusted* for ``hold_s`` [s] (planning from it, or a motion, ends ``arm_untrusted``). A
spoofer publishing joint states beside the real node is caught: its states and the real ones
alternate, so either the stamps go back in time or the joints jump.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from placebot.devices.arm import JointState


@dataclass(frozen=True)
class JointTrust:
    """Limits ``lower_rad``, ``upper_rad``, ``velocity_rad_s`` (J,) in the node's joint order."""

    joint_names: tuple[str, ...]
    lower_rad: np.ndarray
    upper_rad: np.ndarray
    velocity_rad_s: np.ndarray
    position_margin_rad: float = 0.02
    velocity_factor: float = 1.5
    jump_slack_rad: float = 0.01
    hold_s: float = 1.0

    def check(self, state: JointState, last: JointState | None = None) -> str | None:
        """Why ``state`` is not plausible after the last trusted one, ``last``; None when it is."""
        if state.joint_names != self.joint_names:
            return f"joint names {list(state.joint_names)} are not the arm's {list(self.joint_names)}"
        q, v = np.asarray(state.position_rad, dtype=float), np.asarray(state.velocity_rad_s, dtype=float)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v)) and np.isfinite(state.stamp_s)):
            return "joint state has non-finite values"
        m = self.position_margin_rad
        out = np.flatnonzero((q < self.lower_rad - m) | (q > self.upper_rad + m))
        if out.size:
            i = int(out[0])
            return (
                f"{self.joint_names[i]} at {np.degrees(q[i]):.1f} deg is outside its limits "
                f"[{np.degrees(self.lower_rad[i]):.1f}, {np.degrees(self.upper_rad[i]):.1f}] deg"
            )
        fast = np.flatnonzero(np.abs(v) > self.velocity_factor * self.velocity_rad_s)
        if fast.size:
            i = int(fast[0])
            return f"{self.joint_names[i]} moves at {v[i]:.2f} rad/s, over its limit {self.velocity_rad_s[i]:.2f} rad/s"
        if last is None:
            return None
        if state.stamp_s < last.stamp_s:
            return f"joint state stamp {state.stamp_s:.3f} s goes back from {last.stamp_s:.3f} s"
        dt = state.stamp_s - last.stamp_s
        dq = np.abs(q - np.asarray(last.position_rad, dtype=float))
        allowed = self.velocity_factor * self.velocity_rad_s * dt + self.jump_slack_rad
        jump = np.flatnonzero(dq > allowed)
        if jump.size:
            i = int(jump[0])
            return (
                f"{self.joint_names[i]} jumped {np.degrees(dq[i]):.2f} deg in {dt * 1000:.0f} ms "
                f"(at most {np.degrees(allowed[i]):.2f} deg)"
            )
        return None
