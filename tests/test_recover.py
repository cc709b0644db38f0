"""The way out of a stopped place motion (placebot.motion.planning.recover): from the approach,
the descent, the release and the retreat of a real plan (Pinocchio, Ruckig), back along the
recorded path and to ready; without a record, straight up; every step starts where the last
ended and stays within the limits."""

from __future__ import annotations

import json

import numpy as np
import pytest

from placebot.geometry.transforms import make_pose
from placebot.motion.errors import PlanningError
from placebot.motion.planning.config import PlaceConfig
from placebot.motion.planning.place import plan_place
from placebot.motion.planning.recover import LINE_SEGMENTS, MotionRecord, plan_recovery, thin_path
from placebot.motion.robot_model import VIPER_S850_READY_Q, RobotModel
from placebot.motion.trajectory import check_samples
from placebot.shapes.registry import get_shape

T_BASE_FLAT = make_pose(t=[0.6, 0.0, 0.03])
UPRIGHT = make_pose(t=[0.0, 0.0, 0.0005])
Q_START = np.radians([20.0, -80.0, 170.0, 0.0, 80.0, 0.0])


@pytest.fixture(scope="module")
def robot():
    return RobotModel()


@pytest.fixture(scope="module")
def plan(robot):
    mug, flat = get_shape("mug", "object"), get_shape("flat", "area")
    return plan_place(robot, Q_START, T_BASE_FLAT, flat, mug, UPRIGHT)


@pytest.fixture(scope="module")
def record(plan):
    rec = MotionRecord.of([(s.name, s.samples.q) for s in plan.segments])
    return MotionRecord.from_json(json.loads(json.dumps(rec.to_json())))  # as read back from disk


def _recover(robot, q, record):
    cfg = PlaceConfig()
    return plan_recovery(robot, q, record, VIPER_S850_READY_Q, cfg.limits, cfg.line_limits())


def _check_chain(robot, rec, q0):
    cfg = PlaceConfig()
    q = q0
    for name, smp in rec.steps:
        assert np.max(np.abs(smp.q[0] - q)) < 1e-6, name
        assert np.allclose(smp.qd[0], 0) and np.allclose(smp.qd[-1], 0), name
        check_samples(smp, cfg.limits, robot.limits.lower, robot.limits.upper)
        q = smp.q[-1]
    assert np.max(np.abs(q - VIPER_S850_READY_Q)) < 1e-6
    return q


def test_thin_path_keeps_the_ends_and_drops_dwells():
    q = np.concatenate([np.zeros((5, 2)), np.linspace([0, 0], [0.1, 0.0], 101), np.full((7, 2), [0.1, 0.0])])
    t = thin_path(q, 0.01)
    assert np.allclose(t[0], 0) and np.allclose(t[-1], [0.1, 0.0]) and len(t) == 11


@pytest.mark.parametrize("segment, fraction", [("descent", 0.5), ("release", 0.5), ("retreat", 0.3)])
def test_from_the_line_it_withdraws_to_the_preplace_pose_then_goes_back(robot, plan, record, segment, fraction):
    seg = next(s for s in plan.segments if s.name == segment)
    q_stop = seg.samples.q[int(fraction * (len(seg.samples.q) - 1))]
    rec = _recover(robot, q_stop, record)
    assert rec.source == "record" and rec.segment in LINE_SEGMENTS and rec.offset_rad < 0.02  # the same line
    assert [n for n, _ in rec.steps] == ["withdraw", "back", "ready"]
    _check_chain(robot, rec, q_stop)
    withdraw, back = rec.steps[0][1], rec.steps[1][1]
    T_pre = plan.T_base_tcp_preplace
    assert np.linalg.norm(robot.fk(withdraw.q[-1], "tcp")[:3, 3] - T_pre[:3, 3]) < 0.005
    # the withdrawal is the descent's straight line, to a few millimetres
    p = np.array([robot.fk(q, "tcp")[:3, 3] for q in withdraw.q[:: max(1, len(withdraw.q) // 20)]])
    d = plan.T_base_tcp_goal[:3, 3] - T_pre[:3, 3]
    off = np.cross(p - T_pre[:3, 3], d / np.linalg.norm(d))
    assert np.max(np.linalg.norm(off, axis=1)) < 0.003
    assert np.max(np.abs(back.q[-1] - Q_START)) < 1e-6  # the approach reversed ends where the motion began


def test_from_the_approach_it_goes_back_the_way_it_came(robot, plan, record):
    app = plan.segments[0]
    q_stop = app.samples.q[len(app.samples.q) // 2]
    rec = _recover(robot, q_stop, record)
    assert rec.segment == "approach" and [n for n, _ in rec.steps] == ["back", "ready"]
    _check_chain(robot, rec, q_stop)


def test_without_a_record_or_far_from_it_the_tool_rises_straight_up(robot, record):
    q = np.radians([10.0, -60.0, 150.0, 5.0, 90.0, 0.0])
    for r in (None, record):
        rec = _recover(robot, q, r)
        assert rec.source == "withdraw" and [n for n, _ in rec.steps] == ["withdraw", "ready"]
        _check_chain(robot, rec, q)
        up = robot.fk(rec.steps[0][1].q[-1], "tcp")[:3, 3] - robot.fk(q, "tcp")[:3, 3]
        assert np.allclose(up, [0.0, 0.0, 0.08], atol=1e-3)
    assert rec.segment is not None and rec.offset_rad > 0.05


def test_at_ready_nothing_moves(robot):
    rec = _recover(robot, VIPER_S850_READY_Q + 5e-4, None)
    assert rec.steps == () and rec.source == "ready"


def test_a_malformed_record_is_refused():
    with pytest.raises(PlanningError, match=r"^the motion record is malformed: 'segments'$"):
        MotionRecord.from_json({})
    with pytest.raises(PlanningError, match=r"^the motion record has an empty or non-finite segment$"):
        MotionRecord.from_json({"segments": [{"name": "approach", "position_rad": [[0, 0, float("nan")]]}]})
