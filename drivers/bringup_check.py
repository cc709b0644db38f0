"""Bring-up checks for a real cell that this repository's machine cannot run (docs/hardware.md):
``python -m drivers.bringup_check --config /etc/placebot/placebot.toml`` prints one PASS,
FAIL or SKIP line per check and exits with the number of failures (0: all passed).

Run it with the arm node stopped (the controller serves one PC at a time). Checks: the
controller answers HELLO with protocol 1 and its limits lie within the URDF's; high power is
on, the e-stop out, the controller in auto mode, no fault latched; FEEDBACK comes at 100 Hz
or more; the gripper's two sensors do not both report; libdc1394 loads, a camera is on the
bus, its sensor and Bayer registers decode, one frame arrives of the size they give.
"""

from __future__ import annotations

import argparse
import logging
import math
import sys
import threading
import time

from drivers.viper import wire


class Report:
    def __init__(self) -> None:
        self.failures = 0

    def line(self, status: str, what: str, detail: str) -> None:
        if status == "FAIL":
            self.failures += 1
        print(f"{status:4}  {what}: {detail}", flush=True)


def check_controller(report: Report, config) -> None:
    from drivers.viper.link import ControllerLink, LinkError
    from placebot.motion.robot_model import RobotModel

    frames: list[wire.Feedback] = []
    lock = threading.Lock()

    def on_frame(f: wire.Frame) -> None:
        if f.msg_type == wire.MSG_FEEDBACK:
            with lock:
                frames.append(wire.decode_feedback(f))

    link = ControllerLink(
        config.controller_host,
        config.controller_port,
        on_frame,
        lambda exc: report.line("FAIL", "controller frames", str(exc)),
        lambda why: None,
        connect_timeout_s=config.connect_timeout_s,
        link_timeout_s=max(1.0, config.link_timeout_s),
        controller_heartbeat_timeout_s=max(1.0, config.controller_heartbeat_timeout_s),
    )
    where = f"{config.controller_host}:{config.controller_port}"
    try:
        info = link.connect()
    except LinkError as exc:
        report.line("FAIL", "controller link", str(exc))
        for what in ("controller limits", "controller status", "feedback rate", "gripper sensors"):
            report.line("SKIP", what, "no controller link")
        return
    report.line(
        "PASS",
        "controller link",
        f"{where} answers HELLO, protocol {info.version}, period {info.period_s * 1000:.0f} ms",
    )
    urdf = RobotModel().urdf_limits
    wider = [
        f"joint {j + 1}"
        for j in range(6)
        if info.lower_deg[j] < math.degrees(urdf.lower[j]) - 1e-3
        or info.upper_deg[j] > math.degrees(urdf.upper[j]) + 1e-3
        or info.velocity_deg_s[j] > math.degrees(urdf.velocity[j]) + 1e-3
    ]
    if wider:
        report.line(
            "FAIL", "controller limits", f"wider than the URDF's on {', '.join(wider)} (the node keeps the URDF's)"
        )
    else:
        report.line("PASS", "controller limits", "within the URDF's")
    time.sleep(2.0)
    link.close()
    with lock:
        got = list(frames)
    if not got:
        report.line("FAIL", "feedback rate", "no FEEDBACK in 2 s")
        return
    span = got[-1].time_s - got[0].time_s
    hz = (len(got) - 1) / span if span > 0 else 0.0
    report.line("PASS" if hz >= 100.0 else "FAIL", "feedback rate", f"{hz:.1f} Hz (needs >= 100 Hz)")
    fb = got[-1]
    problems = []
    if not fb.status & wire.STATUS_POWER:
        problems.append("high power is off")
    if fb.status & wire.STATUS_ESTOP:
        problems.append("the e-stop is pressed")
    if not fb.status & wire.STATUS_AUTO:
        problems.append("the controller is not in auto mode")
    if fb.fault:
        problems.append(f"fault latched: {wire.fault_text(fb.fault)}")
    report.line(
        "FAIL" if problems else "PASS",
        "controller status",
        "; ".join(problems) or "power on, e-stop out, auto mode, no fault",
    )
    g = config.gripper
    is_open, is_closed = bool(fb.inputs & g.input_bit(g.open_input)), bool(fb.inputs & g.input_bit(g.closed_input))
    if is_open and is_closed:
        report.line(
            "FAIL", "gripper sensors", f"inputs {g.open_input} and {g.closed_input} are both on: check the wiring"
        )
    else:
        state = "open" if is_open else "closed" if is_closed else "between (or holding)"
        report.line("PASS", "gripper sensors", f"plates {state} (inputs {g.open_input}, {g.closed_input})")


def check_camera(report: Report, config) -> None:
    from drivers.bumblebee2.dc1394 import Dc1394Source
    from drivers.bumblebee2.source import CameraNotFoundError, CaptureError

    src = Dc1394Source(config.guid, config.first, config.dma_buffers)
    try:
        info = src.open()
    except CameraNotFoundError as exc:
        report.line("FAIL", "camera", str(exc))
        report.line("SKIP", "camera frame", "no camera")
        return
    except Exception as exc:  # a register this driver does not know, a refused mode
        report.line("FAIL", "camera", f"{type(exc).__name__}: {exc}")
        src.close()
        return
    report.line(
        "PASS", "camera", f"GUID {info.guid}, {info.model}, {info.width}x{info.height}, tile {info.tile or 'mono'}"
    )
    try:
        f = src.grab(config.capture_timeout_s)
        ok = f.data.shape == (info.height, 2 * info.width)
        report.line(
            "PASS" if ok else "FAIL", "camera frame", f"{f.data.shape[1] // 2}x{f.data.shape[0]} interleaved pair"
        )
    except CaptureError as exc:
        report.line("FAIL", "camera frame", str(exc))
    finally:
        src.close()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m drivers.bringup_check", description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default=None)
    ap.add_argument("--skip-camera", action="store_true")
    ap.add_argument("--skip-controller", action="store_true")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    from drivers.bumblebee2.config import load_bumblebee2_config
    from drivers.node_settings import NodeConfigError
    from drivers.viper.config import load_viper_config

    try:
        viper, _ = load_viper_config(args.config)
        camera, _ = load_bumblebee2_config(args.config)
    except NodeConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    report = Report()
    if args.skip_controller:
        report.line("SKIP", "controller", "--skip-controller")
    else:
        check_controller(report, viper)
    if args.skip_camera:
        report.line("SKIP", "camera", "--skip-camera")
    else:
        check_camera(report, camera)
    print(f"{report.failures} check(s) failed" if report.failures else "all checks passed")
    return min(report.failures, 100)


if __name__ == "__main__":
    raise SystemExit(main())
