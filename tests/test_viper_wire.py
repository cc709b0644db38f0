"""The Viper driver's pure parts: the frame codec and its errors, resampling a trajectory at
the controller's period, narrowing the URDF's limits by the controller's, the gripper's I/O
logic and the [viper] configuration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers.node_settings import NodeConfigError
from drivers.viper import wire
from drivers.viper.config import load_viper_config
from drivers.viper.gripper_config import GripperIOConfig
from drivers.viper.gripper_io import GripperIO
from drivers.viper.streaming import narrow_limits, resample
from placebot.devices.errors import CommandError
from placebot.devices.trajectory import JointTrajectory
from placebot.motion.limits import VIPER_S850_JOINT_NAMES, JointLimits


def frames(data: bytes, accept=wire.PC_MESSAGES) -> list:
    r = wire.FrameReader(accept)
    r.feed(data)
    out = []
    while True:
        try:
            f = r.next_frame()
        except wire.WireError as exc:
            out.append(exc)
            if exc.fatal:
                return out
            continue
        if f is None:
            return out
        out.append(f)


def test_frames_round_trip_and_split_anywhere():
    q = np.arange(24, dtype=float).reshape(4, 6) * 1.5
    data = wire.encode_frame(wire.MSG_HELLO, 1, wire.hello(0.1)) + wire.encode_frame(
        wire.MSG_TRAJ_POINTS, 2, wire.traj_points(7, 12, q)
    )
    r = wire.FrameReader(wire.PC_MESSAGES)
    got = []
    for b in data:  # one byte at a time
        r.feed(bytes([b]))
        while (f := r.next_frame()) is not None:
            got.append(f)
    assert [f.name for f in got] == ["HELLO", "TRAJ_POINTS"]
    assert wire.decode_hello(got[0]) == (1, pytest.approx(0.1))
    no, first, q2 = wire.decode_traj_points(got[1])
    assert (no, first) == (7, 12) and np.array_equal(q2, q)
    fb = wire.Feedback(12.5, 0b101, 0, 3, 44, (1.0,) * 6, (0.5,) * 6, 0b11, 0b10)
    (f,) = frames(wire.encode_frame(wire.MSG_FEEDBACK, 1, wire.feedback(fb)), wire.CONTROLLER_MESSAGES)
    assert wire.decode_feedback(f) == fb
    assert wire.MAX_POINTS_PER_FRAME == 4 and len(wire.encode_frame(4, 1, wire.traj_points(1, 0, q))) <= 130


def test_bad_frames_are_named():
    gap = wire.encode_frame(wire.MSG_HEARTBEAT, 1) + wire.encode_frame(wire.MSG_HEARTBEAT, 3)
    got = frames(gap)
    assert isinstance(got[1], wire.WireError) and got[1].name == "sequence_gap"
    assert str(got[1]) == "sequence gap: expected frame 2, got 3"
    (e,) = frames(wire.encode_frame(0x41, 1, b""))  # a controller type sent by the PC
    assert e.name == "unknown_type" and str(e) == "unknown message type 0x41 (frame 1); accepted: 0x01-0x08"
    (e,) = frames(b"\x10\x00" + b"\x00" * 10)
    assert e.fatal and str(e) == "frame length 4096 is outside [5, 128] bytes; the stream is lost"
    with pytest.raises(wire.WireError, match="STOP frame 5 has a body of 1 bytes; it must have 2"):
        wire.decode_stop(wire.Frame(wire.MSG_STOP, 5, b"\x01"))
    with pytest.raises(wire.WireError, match="HEARTBEAT frame 2 must have no body, got 3 bytes"):
        wire.empty(wire.Frame(wire.MSG_HEARTBEAT, 2, b"abc"))
    with pytest.raises(wire.WireError, match="a frame of 200 bytes is longer than 128"):
        wire.encode_frame(wire.MSG_ERROR, 1, b"x" * 195)
    assert wire.fault_text(wire.FAULT_JOINT_LIMIT | 5) == "joint 5 hit its limit"


def test_resample_keeps_the_waypoints_and_ends_on_the_last():
    t = np.array([0.0, 0.1, 0.25])
    q = np.array([[0.0] * 6, [0.1] * 6, [0.4] * 6])
    tr = JointTrajectory(VIPER_S850_JOINT_NAMES, t, q)
    pts = resample(tr, 0.05)
    assert pts.shape == (6, 6)  # 0, .05, .10, .15, .20, .25
    assert np.allclose(pts[:, 0], [0.0, 0.05, 0.1, 0.2, 0.3, 0.4])
    pts = resample(tr, 0.08)  # 0, .08, .16, .24, then the end
    assert pts.shape == (5, 6) and np.allclose(pts[-1], q[-1]) and np.allclose(pts[1, 0], 0.08)
    v = np.zeros((3, 6))
    v[1] = 3.0
    hermite = resample(JointTrajectory(VIPER_S850_JOINT_NAMES, t, q, v), 0.05)
    assert np.allclose(hermite[[0, 2, 5]], q) and not np.allclose(hermite[1], pts[1])


def test_the_controller_only_narrows_the_urdf_limits():
    urdf = JointLimits.from_degrees(VIPER_S850_JOINT_NAMES, [-170] * 6, [170] * 6, [250] * 6)
    lim = narrow_limits(
        urdf, (-160, -180, -170, -170, -170, -170), (170, 150, 170, 170, 170, 170), (250, 250, 300, 200, 250, 250)
    )
    assert math.degrees(lim.lower[0]) == pytest.approx(-160) and math.degrees(lim.lower[1]) == pytest.approx(-170)
    assert math.degrees(lim.upper[1]) == pytest.approx(150)
    assert math.degrees(lim.velocity[2]) == pytest.approx(250) and math.degrees(lim.velocity[3]) == pytest.approx(200)


def test_the_gripper_io_logic():
    c = GripperIOConfig()
    g = GripperIO(c)
    OPEN, CLOSED = c.input_bit(1001), c.input_bit(1002)
    assert g.signals_for("close", None, 0.0) == [2, -1]
    with pytest.raises(CommandError, match="the gripper is moving; wait for the reply to its command"):
        g.signals_for("open", None, 0.1)
    assert g.update(OPEN, 0.1) == (None, None)  # not left yet
    assert g.update(0, 0.3) == (None, None)
    done, err = g.update(CLOSED, 0.5)
    assert err is None and (done.width_m, done.holding, done.moving) == (0.0, False, False)
    assert g.signals_for("open", 0.04, 1.0) == [1, -2]
    done, _ = g.update(OPEN, 1.5)
    assert done.width_m == 0.05 and not done.holding
    g.signals_for("close", 0.03, 2.0)
    g.update(0, 2.2)
    assert g.update(0, 2.6) == (None, None)  # 1.25 stroke times are 0.625 s
    done, _ = g.update(0, 2.63)
    assert done.holding and done.width_m == 0.03
    g.signals_for("open", None, 3.0)
    assert g.update(0, 4.9) == (None, None)
    assert g.update(0, 5.1) == (None, "the gripper did not open: input 1001 stayed off for 2.0 s")
    with pytest.raises(CommandError, match=r"gripper width_m 0.2 m is outside \[0, 0.050\] m"):
        g.signals_for("close", 0.2, 6.0)


def test_viper_configuration_errors(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text("[viper]\ncontroller_port = 0\n")
    with pytest.raises(NodeConfigError, match=r"\[viper\] controller_port: Input should be greater than or equal to 1"):
        load_viper_config(p)
    p.write_text("[viper]\nspeed = 1\n")
    with pytest.raises(
        NodeConfigError, match=r"\[viper\] speed: Extra inputs are not permitted; valid keys: node, controller_host"
    ):
        load_viper_config(p)
    p.write_text("[viper.gripper]\nopen_output = 3\nclose_output = 3\n")
    with pytest.raises(NodeConfigError, match="open_output and close_output must differ, both are 3"):
        load_viper_config(p)
    p.write_text('[zenoh]\nlisten = ["tcp/0.0.0.0:7500"]\nprefix = "lab"\n[arm]\nnode = "viper"\n')
    cfg, z = load_viper_config(p)
    assert cfg.node == "viper" and z.prefix == "lab" and z.connect == ("tcp/127.0.0.1:7500",)
