"""The Viper s850 node against the controller emulator (separate processes, real TCP and real
Zenoh on loopback): every injected fault gives its documented error code at the daemon,
through the daemon's own execute stage and ``ZenohArm``, and the arm does not move after it
until a new request; the dead-man's switch; the gripper on digital I/O; and bad frames sent
to the controller end are answered with a clear ERROR while nothing moves."""

from __future__ import annotations

import socket
import struct
import threading
import time

import numpy as np
import pytest
from arm_backends import Collector, ask, current_joints, request, ruckig, running_node

from drivers.viper import wire
from drivers.viper.emulator_control import EmulatorProcess
from placebot.devices.zenoh_arm import ZenohArm
from placebot.devices.zenoh_gripper import ZenohGripper
from placebot.service.errors import RequestError
from placebot.service.planner import PlaceMotion, TrajectoryStep
from placebot.service.stages.execute import execute_stage

pytestmark = pytest.mark.slow

MOVE_DEG = np.array([40.0, 10.0, -20.0, 30.0, 20.0, 40.0])
READY_DEG = np.array([0.0, -90.0, 180.0, 0.0, 90.0, 0.0])


def far_target(q0_rad: np.ndarray) -> np.ndarray:
    """The ready pose plus or minus MOVE_DEG, whichever is farther from ``q0_rad``: at least
    40 degrees away on joint 1, and never near a limit however many faults halted the arm."""
    sign = 1.0 if np.degrees(q0_rad[0]) <= READY_DEG[0] else -1.0
    return np.radians(READY_DEG + sign * MOVE_DEG)


@pytest.fixture(scope="module")
def viper(tmp_path_factory):
    with running_node(tmp_path_factory.mktemp("viper"), "viperfault", "viper") as n:
        yield n


def arm_of(node) -> ZenohArm:
    arm = ZenohArm(
        node.sess,
        prefix=node.keys.prefix,
        node=node.keys.node,
        client_id="faults",
        command_timeout_s=10.0,
        joint_state_timeout_s=1.5,  # below the node's link timeout (2 s in the tests), above this machine's stalls
    )
    assert arm.wait_alive(20.0)
    return arm


def at_rest(emu, timeout_s: float = 10.0) -> np.ndarray:
    """The emulated joints [deg] once they stopped moving."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        st = emu.state()
        if st["running"] is None and np.abs(st["qd_deg_s"]).max() < 1e-3:
            return np.array(st["q_deg"])
        time.sleep(0.02)
    raise AssertionError(f"the emulated arm did not come to rest: {emu.state()}")


def assert_still(emu, q_deg: np.ndarray, for_s: float = 0.4) -> None:
    time.sleep(for_s)
    assert np.abs(np.array(emu.state()["q_deg"]) - q_deg).max() < 1e-6, "the arm moved after the fault"


def run_step(node, arm: ZenohArm, inject, after_s: float = 0.4, speed_scale: float = 0.3) -> RequestError:
    """Execute a slow trajectory through the daemon's execute stage; ``inject()`` fires
    ``after_s`` [s] after the arm accepted it; the daemon's error."""
    q0 = arm.joint_state().position_rad
    step = TrajectoryStep("move", ruckig(q0, far_target(q0), speed_scale=speed_scale))
    assert step.trajectory.duration_s > 1.5

    def fire() -> None:
        time.sleep(after_s)
        inject()

    with pytest.raises(RequestError) as e:
        execute_stage(
            arm,
            None,
            PlaceMotion((step,)),
            cancelled=lambda: False,
            on_first_sent=lambda: threading.Thread(target=fire, daemon=True).start(),
        )
    return e.value


def moves_again(node, arm: ZenohArm) -> None:
    """A new request moves the arm (and ends done)."""
    assert arm.wait_alive(20.0), node.proc.output()[-2000:]
    q0 = arm.joint_state().position_rad
    out = arm.execute(ruckig(q0, q0 + np.radians([5.0, 0, 0, 0, 0, 5.0])))
    assert out.state == "done"


def test_an_estop_fails_the_step_and_nothing_moves_until_power_is_back(viper):
    emu, arm = viper.emulator, arm_of(viper)
    try:
        err = run_step(viper, arm, lambda: emu.call("press_estop"))
        assert err.code == "execution_failed"
        assert "the controller aborted the trajectory: the emergency stop is pressed" in str(err)
        q = at_rest(emu)
        assert_still(emu, q)
        q_rad = current_joints(viper.sess, viper.keys)
        refused = ask(viper.sess, viper.keys.trajectory, request("after-estop", ruckig(q_rad, q_rad + 0.05)))
        assert refused["error"] == {
            "code": "fault",
            "message": "the controller reports: the emergency stop is pressed",
        }
        emu.call("release_estop")
        time.sleep(0.1)
        refused = ask(viper.sess, viper.keys.trajectory, request("no-power", ruckig(q_rad, q_rad + 0.05)))
        assert refused["error"]["message"] == "the controller reports: high power is off (enable it at the front panel)"
        assert_still(emu, q, 0.1)
        emu.call("power_on")
        time.sleep(0.1)
        moves_again(viper, arm)
    finally:
        arm.close()


def test_a_joint_limit_hit_fails_the_step_and_a_new_request_clears_it(viper):
    emu, arm = viper.emulator, arm_of(viper)
    try:
        err = run_step(viper, arm, lambda: emu.call("hit_joint_limit", joint=3))
        assert err.code == "execution_failed" and "the controller aborted the trajectory: joint 3 hit its limit" in str(
            err
        )
        assert_still(emu, at_rest(emu))
        moves_again(viper, arm)
    finally:
        arm.close()


def test_a_dropped_connection_is_a_lost_arm_and_the_node_reconnects(viper):
    emu, arm = viper.emulator, arm_of(viper)
    try:
        err = run_step(viper, arm, lambda: emu.call("drop_connection"))
        assert err.code == "arm_lost" and "went away" in str(err)
        q = at_rest(emu)
        assert_still(emu, q)
        moves_again(viper, arm)  # the node reconnected and declared its token again
    finally:
        arm.close()


def test_lost_packets_stop_the_arm_and_fail_the_step(viper):
    emu, arm = viper.emulator, arm_of(viper)
    try:
        err = run_step(viper, arm, lambda: emu.call("lose_frames", count=3))
        assert err.code == "execution_failed"
        assert "bad frame from the controller (sequence_gap): sequence gap: expected frame" in str(err)
        st = emu.state()
        assert st["stop_rx_s"], "the node sent no STOP after the gap"
        assert_still(emu, at_rest(emu))
        moves_again(viper, arm)
    finally:
        arm.close()


def test_late_packets_within_the_link_timeout_are_tolerated(viper):
    emu, arm = viper.emulator, arm_of(viper)
    try:
        q0 = arm.joint_state().position_rad
        traj = ruckig(q0, q0 + np.radians([10.0, 0, 0, 10.0, 0, 0]), speed_scale=0.5)
        threading.Timer(0.2, lambda: emu.call("delay_frames", delay_s=0.15, duration_s=0.4)).start()
        out = arm.execute(traj)
        assert out.state == "done"
    finally:
        arm.close()


def test_late_packets_beyond_the_link_timeout_lose_the_arm(viper):
    emu, arm = viper.emulator, arm_of(viper)
    try:
        err = run_step(viper, arm, lambda: emu.call("delay_frames", delay_s=4.0, duration_s=0.5))
        assert err.code == "arm_lost"
        assert_still(emu, at_rest(emu))
        moves_again(viper, arm)
    finally:
        arm.close()


def test_a_cut_cable_halts_on_both_sides(viper):
    emu, arm = viper.emulator, arm_of(viper)
    try:
        err = run_step(viper, arm, lambda: emu.call("go_silent", duration_s=4.0))
        assert err.code == "arm_lost"
        halts = [why for _, why in emu.state()["halts"]]
        assert any(w.startswith("no frame from the PC for") or w == "the PC closed the connection" for w in halts), (
            halts
        )
        assert_still(emu, at_rest(emu))
        moves_again(viper, arm)
    finally:
        arm.close()


def test_the_dead_mans_switch_stops_the_arm_when_the_daemon_goes(viper):
    emu, arm = viper.emulator, arm_of(viper)
    sess, keys = viper.sess, viper.keys
    commander_key = f"{keys.prefix}/daemon/alive"
    status = Collector(sess, keys.trajectory_status)
    try:
        q0 = current_joints(sess, keys)
        traj = ruckig(q0, far_target(q0), speed_scale=0.3)
        assert ask(sess, keys.trajectory, request("deadman", traj))["accepted"] is True
        status.wait_for(lambda d: d["trajectory_id"] == "deadman" and d["state"] == "executing")
        time.sleep(0.3)
        n_stops = len(emu.state()["stop_rx_s"])
        viper.drop_commander()
        end = status.wait_for(lambda d: d["trajectory_id"] == "deadman" and d["state"] in ("done", "failed", "stopped"))
        assert end["state"] == "stopped"
        assert end["message"] == f"dead-man's switch: the commander's liveliness token {commander_key} went away"
        assert len(emu.state()["stop_rx_s"]) > n_stops
        q = at_rest(emu)
        q_rad = current_joints(sess, keys)
        refused = ask(sess, keys.trajectory, request("nobody", ruckig(q_rad, q_rad + 0.05)))
        assert refused["error"] == {
            "code": "fault",
            "message": f"no commander: the daemon's liveliness token {commander_key} is absent",
        }
        assert_still(emu, q)
    finally:
        viper.restore_commander()
        status.close()
        arm.close()
    arm = arm_of(viper)
    try:
        time.sleep(0.2)
        moves_again(viper, arm)
    finally:
        arm.close()


def test_the_gripper_on_digital_io(viper):
    emu = viper.emulator
    g = ZenohGripper(viper.sess, prefix=viper.keys.prefix, node=viper.keys.node)
    states = Collector(viper.sess, viper.keys.gripper_state)
    try:
        st = g.close()
        assert st.width_m == 0.0 and not st.holding and not st.moving
        assert emu.state()["outputs"] & 0b11 == 0b10  # SIGNAL 2 (close) on, 1 (open) off
        st = g.open()
        assert st.width_m == pytest.approx(0.05) and not st.holding
        emu.call("set_object_width", width_m=0.03)
        st = g.close(0.03)
        assert st.holding and st.width_m == pytest.approx(0.03)
        assert emu.state()["width_m"] == pytest.approx(0.03)
        g.open()
        emu.call("stick_plates", stuck=True)
        with pytest.raises(Exception, match="the gripper did not close: input 1001 stayed on for 2.0 s"):
            g.close()
        emu.call("stick_plates", stuck=False)
        emu.call("set_object_width", width_m=None)
        time.sleep(0.1)
        t = np.array([rx for rx, _ in states.snapshot()])
        assert np.sum(t >= t[-1] - 1.0) >= 10  # gripper state at 10 Hz or more
    finally:
        states.close()
        g.close_connection()


# --- bad frames at the controller end ---------------------------------------------------------
class RawPC:
    """A PC end that sends whatever bytes a test wants to the emulator."""

    def __init__(self, port: int) -> None:
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=5.0)
        self.reader = wire.FrameReader(wire.CONTROLLER_MESSAGES)
        self.seq = 0

    def send(self, msg_type: int, body: bytes = b"", seq: int | None = None) -> None:
        self.seq = self.seq + 1 if seq is None else seq
        self.sock.sendall(wire.encode_frame(msg_type, self.seq, body))

    def wait(self, msg_type: int, timeout_s: float = 5.0) -> wire.Frame:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            while (f := self.reader.next_frame()) is not None:
                if f.msg_type == msg_type:
                    return f
            self.reader.feed(self.sock.recv(65536))
        raise AssertionError(f"no {wire.MESSAGE_NAMES[msg_type]} within {timeout_s} s")

    def error(self) -> tuple[str, str]:
        code, _, _, text = wire.decode_error(self.wait(wire.MSG_ERROR))
        return wire.ERROR_NAMES[code], text


@pytest.fixture
def raw(tmp_path):
    emu = EmulatorProcess(log_path=str(tmp_path / "emulator.log"))
    pc = RawPC(emu.port)
    pc.send(wire.MSG_HELLO, wire.hello(5.0))
    info = wire.decode_hello_ack(pc.wait(wire.MSG_HELLO_ACK))
    yield emu, pc, info
    pc.sock.close()
    emu.close()


def load(pc: RawPC, q0_deg: np.ndarray, n: int = 200, no: int = 1) -> None:
    pts = q0_deg + np.linspace(0, 1, n)[:, None] * np.array([20.0, 0, 0, 0, 0, 0])
    pc.send(wire.MSG_TRAJ_BEGIN, wire.traj_begin(no, n, 0.008))
    for i in range(0, n, wire.MAX_POINTS_PER_FRAME):
        pc.send(wire.MSG_TRAJ_POINTS, wire.traj_points(no, i, pts[i : i + wire.MAX_POINTS_PER_FRAME]))


def test_bad_frames_get_a_clear_error_and_nothing_moves(raw):
    emu, pc, info = raw
    q0 = np.array(emu.state()["q_deg"])
    assert info.lower_deg[4] == -120.0 and info.velocity_deg_s[5] == 600.0 and info.period_s == pytest.approx(0.008)
    load(pc, q0)
    pc.send(wire.MSG_TRAJ_START, b"\x00\x00\x01")  # 3 bytes for a u32
    assert pc.error() == ("malformed", f"TRAJ_START frame {pc.seq} has a body of 3 bytes; it must have 4")
    pc.send(0x30, b"")
    assert pc.error() == ("unknown_type", f"unknown message type 0x30 (frame {pc.seq}); accepted: 0x01-0x08")
    pc.send(wire.MSG_TRAJ_POINTS, struct.pack(">IIH", 1, 0, 3) + b"\x00" * 24)  # announces 3, carries 1
    assert pc.error() == ("malformed", f"TRAJ_POINTS frame {pc.seq} announces 3 points (82 bytes) but has 34")
    pc.send(wire.MSG_TRAJ_POINTS, wire.traj_points(1, 0, np.full((1, 6), np.nan)))
    assert pc.error() == ("malformed", f"TRAJ_POINTS frame {pc.seq} holds NaN or infinity")
    time.sleep(0.2)
    st = emu.state()
    assert st["started"] == [] and np.abs(np.array(st["q_deg"]) - q0).max() == 0.0


def test_a_sequence_gap_halts_a_running_trajectory(raw):
    emu, pc, _ = raw
    q0 = np.array(emu.state()["q_deg"])
    load(pc, q0)
    pc.send(wire.MSG_TRAJ_START, wire.traj_start(1))
    assert wire.decode_traj_event(pc.wait(wire.MSG_TRAJ_EVENT))[:2] == (1, wire.EVENT_STARTED)
    time.sleep(0.3)
    expected = pc.seq + 1
    pc.send(wire.MSG_HEARTBEAT, seq=pc.seq + 3)
    assert pc.error() == ("sequence_gap", f"sequence gap: expected frame {expected}, got {expected + 2}")
    no, event, fault = wire.decode_traj_event(pc.wait(wire.MSG_TRAJ_EVENT))
    assert (no, event, fault) == (1, wire.EVENT_ABORTED, wire.FAULT_SEQUENCE)
    q = at_rest(emu)
    assert 0.0 < q[0] - q0[0] < 20.0  # halted on the way
    load(pc, q, n=10, no=2)  # the gap's fault is latched
    pc.send(wire.MSG_TRAJ_START, wire.traj_start(2))
    assert pc.error() == ("bad_state", "cannot start trajectory 2: the controller saw a gap in the PC's frame sequence")
    assert_still(emu, q, 0.2)


def test_an_unframeable_length_closes_the_connection(raw):
    emu, pc, _ = raw
    pc.sock.sendall(b"\x00\x02\x02")  # a length below the 5-byte minimum
    assert pc.error() == ("bad_length", "frame length 2 is outside [5, 128] bytes; the stream is lost")
    deadline = time.monotonic() + 5.0
    while emu.state()["connected"] and time.monotonic() < deadline:
        time.sleep(0.02)
    assert not emu.state()["connected"]


def test_the_bring_up_check_against_the_emulator(tmp_path):
    import subprocess
    import sys

    from arm_backends import REPO

    emu = EmulatorProcess(log_path=str(tmp_path / "emulator.log"))
    cfg = tmp_path / "placebot.toml"
    cfg.write_text(f'[viper]\ncontroller_host = "127.0.0.1"\ncontroller_port = {emu.port}\n')
    argv = [sys.executable, "-m", "drivers.bringup_check", "--config", str(cfg)]
    try:
        r = subprocess.run(argv, cwd=REPO, capture_output=True, text=True, timeout=300)
        lines = r.stdout.splitlines()
        assert any(x.startswith("PASS  controller link: 127.0.0.1:") for x in lines), r.stdout
        assert "PASS  controller limits: within the URDF's" in lines
        assert "PASS  controller status: power on, e-stop out, auto mode, no fault" in lines
        assert "PASS  gripper sensors: plates open (inputs 1001, 1002)" in lines
        assert any(x.startswith("FAIL  camera: no IEEE-1394 camera found") for x in lines), r.stdout
        assert r.returncode == sum(x.startswith("FAIL") for x in lines) >= 1
        emu.call("press_estop")
        r = subprocess.run([*argv, "--skip-camera"], cwd=REPO, capture_output=True, text=True, timeout=300)
        assert (
            "FAIL  controller status: high power is off; the e-stop is pressed; fault latched: the emergency stop is pressed"
            in r.stdout.splitlines()
        ), r.stdout
    finally:
        emu.close()
