"""Ruckig joint trajectories and timed Cartesian segments: limits at every sample (analytic
and finite differences), rest at both ends, time-optimality, and clear errors.

The Cartesian tests use a real Pinocchio model of the Viper s850 built from the DH table of
hardware.md and a damped-least-squares IK written here (placebot's own IK is separate).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pinocchio as pin
import pytest
from ruckig import InputParameter, Result, Ruckig
from ruckig import Trajectory as RuckigTrajectory

from bench.cartesian_trajectory import cartesian_trajectory
from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import make_pose, rot_x, rot_z
from placebot.motion.errors import JointError, MotionLimitsError, TrajectoryError, UnreachableError
from placebot.motion.limits_config import (
    VIPER_S850_MAX_VELOCITY_RAD_S,
    MotionLimits,
)
from placebot.motion.trajectory import (
    JointPath,
    TrajectorySamples,
    check_samples,
    joint_trajectory,
    joint_waypoints_trajectory,
    path_speed_limits,
    sample_times,
    time_path,
)
from placebot.motion.trajectory.ruckig_solve import phases_from_ruckig

Q_MIN = np.radians([-170.0, -190.0, -29.0, -190.0, -120.0, -360.0])
Q_MAX = np.radians([170.0, 45.0, 256.0, 190.0, 120.0, 360.0])
LIMITS = MotionLimits()

# --- the Viper s850 in Pinocchio, from the standard DH table (a, d, alpha, theta offset) ---
DH = [
    (0.075, 0.335, -np.pi / 2, 0.0),
    (0.365, 0.0, 0.0, 0.0),
    (0.090, 0.0, -np.pi / 2, -np.pi),
    (0.0, 0.405, np.pi / 2, 0.0),
    (0.0, 0.0, -np.pi / 2, 0.0),
    (0.0, 0.0, 0.0, -np.pi),
]
D6_M = 0.080  # flange offset along the last z axis


def _viper_model() -> tuple[pin.Model, int]:
    model = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    for i, (a, d, alpha, offset) in enumerate(DH):
        jid = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint_{i + 1}")
        model.appendBodyToJoint(jid, pin.Inertia.FromSphere(2.0, 0.05), pin.SE3.Identity())
        placement = (
            pin.SE3(pin.utils.rotate("z", offset), np.zeros(3))
            * pin.SE3(np.eye(3), np.array([a, 0.0, d]))
            * pin.SE3(pin.utils.rotate("x", alpha), np.zeros(3))
        )
        parent = jid
    tcp = model.addFrame(
        pin.Frame("tcp", parent, 0, placement * pin.SE3(np.eye(3), np.array([0, 0, D6_M])), pin.FrameType.OP_FRAME)
    )
    return model, tcp


MODEL, TCP = _viper_model()
DATA = MODEL.createData()


def fk(q: np.ndarray) -> np.ndarray:
    """T_base_tcp (4,4) of configuration q (6,) [rad]."""
    pin.framesForwardKinematics(MODEL, DATA, np.asarray(q, dtype=float))
    return DATA.oMf[TCP].homogeneous.copy()


def dls_ik(T_base_tcp: np.ndarray, q_near: np.ndarray, tol: float = 1e-11, iterations: int = 200) -> np.ndarray:
    """Damped least squares from q_near on the SE(3) log error (tool frame)."""
    target = pin.SE3(T_base_tcp[:3, :3].copy(), T_base_tcp[:3, 3].copy())
    q = np.array(q_near, dtype=float)
    for _ in range(iterations):
        pin.framesForwardKinematics(MODEL, DATA, q)
        err = pin.log6(DATA.oMf[TCP].actInv(target)).vector
        if np.linalg.norm(err) < tol:
            return q
        J = pin.computeFrameJacobian(MODEL, DATA, q, TCP, pin.LOCAL)
        q = q + J.T @ np.linalg.solve(J @ J.T + 1e-8 * np.eye(6), err)
    raise UnreachableError(f"DLS IK did not converge, residual {np.linalg.norm(err):.2e}")


def _wrist_flip(q: np.ndarray) -> np.ndarray:
    """The other wrist solution of the same tool pose: (q4 + pi, -q5, q6 + pi)."""
    f = np.array(q, dtype=float)
    f[3] += np.pi
    f[4] = -f[4]
    f[5] += np.pi
    return f


T_ABOVE = make_pose(rot_x(np.pi), [0.55, 0.10, 0.30])  # tool pointing down, 30 cm above the base plane
Q_ABOVE = dls_ik(T_ABOVE, np.radians([10.0, -60.0, 160.0, 5.0, 40.0, 0.0]))
T_BELOW = make_pose(rot_z(np.radians(20.0)) @ rot_x(np.pi), [0.55, 0.10, 0.20])  # 10 cm down, turned 20 deg


# --- helpers ---
def assert_within_limits(s: TrajectorySamples, limits: MotionLimits, rate_hz: float) -> None:
    """Analytic samples and finite differences of q within position, velocity, acceleration
    and jerk limits (uniform grid of period 1/rate_hz assumed)."""
    rtol, atol = 1e-9, 1e-12
    assert np.all(s.q >= Q_MIN - atol) and np.all(s.q <= Q_MAX + atol)
    v, a, j = limits.velocity(), limits.acceleration(), limits.jerk()
    assert np.all(np.abs(s.qd) <= v * (1 + rtol) + atol)
    assert np.all(np.abs(s.qdd) <= a * (1 + rtol) + atol)
    assert np.all(np.abs(s.qddd) <= j * (1 + rtol) + atol)
    dt = 1.0 / rate_hz
    assert np.allclose(np.diff(s.t), dt, rtol=0, atol=1e-12)
    # the k-th difference over dt^k is a weighted mean of the k-th derivative: within its bound
    # (plus rounding: eps * |q| * 2^k / dt^k)
    fd_tol = [1e-9, 1e-7, 1e-5]
    for k, lim in enumerate((v, a, j), start=1):
        fd = np.diff(s.q, n=k, axis=0) / dt**k
        assert np.all(np.abs(fd) <= lim * (1 + rtol) + fd_tol[k - 1]), (k, (np.abs(fd) / lim).max())


def assert_derivatives_consistent(traj, times: np.ndarray, h: float = 1e-5) -> None:
    """Central differences of q, qd, qdd match qd, qdd, qddd away from phase switches."""
    mid = traj.evaluate(times)
    plus, minus = traj.evaluate(times + h), traj.evaluate(times - h)
    for lo, hi, deriv, scale in (
        (minus.q, plus.q, mid.qd, LIMITS.velocity()),
        (minus.qd, plus.qd, mid.qdd, LIMITS.acceleration()),
    ):
        assert np.all(np.abs((hi - lo) / (2 * h) - deriv) <= 1e-4 * scale)
    # jerk jumps where a phase switches: compare where it is (nearly) the same on both sides
    fd = (plus.qdd - minus.qdd) / (2 * h)
    same = np.abs(plus.qddd - minus.qddd) < 1e-3 * LIMITS.jerk()
    assert same.mean() > 0.9
    assert np.all(np.abs(fd - mid.qddd)[same] <= 1e-4 * np.broadcast_to(LIMITS.jerk(), fd.shape)[same])


def random_configs(rng: np.random.Generator, k: int, margin: float = 0.05) -> np.ndarray:
    return rng.uniform(Q_MIN + margin, Q_MAX - margin, size=(k, 6))


def rest_to_rest_time(d: float, v: float, a: float, j: float) -> float:
    """Closed-form minimum time [s] of a 1-DoF rest-to-rest move of d [rad] (third order)."""
    if v * j >= a * a:
        t_j, t_a = a / j, v / a - a / j  # the acceleration limit is reached on the way to v
    else:
        t_j, t_a = math.sqrt(v / j), 0.0
    if d >= v * (2 * t_j + t_a):
        return d / v + 2 * t_j + t_a  # cruise at v
    if d >= 2 * a**3 / j**2:  # a is reached, v is not: d = a (t_j + t_a)(2 t_j + t_a), t_j = a/j
        t_j = a / j
        t_a = (-3 * t_j + math.sqrt(t_j**2 + 4 * d / a)) / 2
        return 4 * t_j + 2 * t_a
    return 4 * (d / (2 * j)) ** (1 / 3)


# --- MotionLimits ---
def test_motion_limits_defaults_and_speed_scale():
    assert LIMITS.velocity_rad_s == VIPER_S850_MAX_VELOCITY_RAD_S
    assert np.allclose(np.degrees(LIMITS.velocity()), [250, 250, 250, 375, 375, 600])
    assert np.allclose(LIMITS.acceleration(), 2 * LIMITS.velocity())
    assert np.allclose(LIMITS.jerk(), 10 * LIMITS.velocity())
    assert LIMITS.rate_hz == 500.0 and LIMITS.period_s == 0.002
    half = MotionLimits(speed_scale=0.5)
    assert np.allclose(half.velocity(), 0.5 * LIMITS.velocity())
    assert np.allclose(half.acceleration(), 0.25 * LIMITS.acceleration())
    assert np.allclose(half.jerk(), 0.125 * LIMITS.jerk())
    # lower than the ceiling, or at it from degrees: accepted; numpy arrays become tuples
    low = MotionLimits(velocity_rad_s=np.radians([100.0, 100.0, 100.0, 375.0, 375.0, 600.0]))
    assert isinstance(low.velocity_rad_s, tuple) and low.velocity_rad_s[3] == pytest.approx(math.radians(375))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (
            {"velocity_rad_s": (1.0,) * 5},
            r"MotionLimits.velocity_rad_s must have 6 entries \[rad/s\], one per joint joint_1..joint_6, got shape \(5,\)",
        ),
        (
            {"acceleration_rad_s2": (1.0, 1.0, float("nan"), 1.0, 1.0, 1.0)},
            r"MotionLimits.acceleration_rad_s2\[2\] \(joint_3\) must be a positive finite number \[rad/s\^2\], got nan",
        ),
        (
            {"jerk_rad_s3": (1.0, 1.0, 1.0, 1.0, 1.0, 0.0)},
            r"MotionLimits.jerk_rad_s3\[5\] \(joint_6\) must be a positive finite number \[rad/s\^3\], got 0.0",
        ),
        (
            {"velocity_rad_s": (-1.0, 1.0, 1.0, 1.0, 1.0, 1.0)},
            r"MotionLimits.velocity_rad_s\[0\] \(joint_1\) must be a positive finite number \[rad/s\], got -1.0",
        ),
        (
            {"velocity_rad_s": "fast"},
            r"MotionLimits.velocity_rad_s must be 6 numbers \[rad/s\], one per joint joint_1..joint_6, got 'fast'",
        ),
        (
            {"velocity_rad_s": (1.0, 1.0, 1.0, 7.0, 1.0, 1.0)},
            (
                r"MotionLimits.velocity_rad_s\[3\] \(joint_4\) = 7 rad/s exceeds the published ceiling of the Viper s850, "
                r"6.54498 rad/s \(375 deg/s\); accepted: \(0, 6.54498\]"
            ),
        ),
        ({"speed_scale": 0.0}, r"MotionLimits.speed_scale must be a number in \(0, 1\], got 0.0"),
        ({"speed_scale": 1.5}, r"MotionLimits.speed_scale must be a number in \(0, 1\], got 1.5"),
        ({"speed_scale": True}, r"MotionLimits.speed_scale must be a number in \(0, 1\], got True"),
        ({"rate_hz": 0}, r"MotionLimits.rate_hz must be a positive finite number \[Hz\], got 0"),
        ({"rate_hz": -500.0}, r"MotionLimits.rate_hz must be a positive finite number \[Hz\], got -500.0"),
        ({"rate_hz": float("inf")}, r"MotionLimits.rate_hz must be a positive finite number \[Hz\], got inf"),
    ],
)
def test_motion_limits_errors(kwargs, message):
    with pytest.raises(MotionLimitsError, match=f"^{message}$"):
        MotionLimits(**kwargs)


# --- joint trajectories ---
def test_ruckig_phases_match_ruckig_at_time():
    """The numpy form of a Ruckig trajectory evaluates as Ruckig does, braking phases included."""
    rng = np.random.default_rng(5)
    v, a, j = LIMITS.velocity(), LIMITS.acceleration(), LIMITS.jerk()
    brakes = 0
    for _ in range(20):
        inp = InputParameter(6)
        inp.current_position = rng.uniform(-1, 1, 6).tolist()
        inp.current_velocity = (rng.uniform(-1, 1, 6) * v).tolist()
        inp.current_acceleration = (rng.uniform(-1, 1, 6) * a).tolist()  # near-limit states need braking
        inp.target_position = rng.uniform(-1, 1, 6).tolist()
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = v.tolist(), a.tolist(), j.tolist()
        ref = RuckigTrajectory(6)
        assert Ruckig(6).calculate(inp, ref) == Result.Working
        brakes += sum(p.brake.duration > 0 for p in ref.profiles[0])
        ours = phases_from_ruckig(ref, np.array(inp.target_position))
        times = np.linspace(0.0, ref.duration, 301)[:-1]
        s = ours.evaluate(times)
        want = np.array([np.concatenate(ref.at_time(t)[:3]) for t in times])
        assert np.abs(np.hstack([s.q, s.qd, s.qdd]) - want).max() < 1e-12
        assert ours.duration_s == ref.duration
    assert brakes > 0


def test_random_joint_moves_within_limits_and_at_rest_at_both_ends():
    rng = np.random.default_rng(0)
    starts, goals = random_configs(rng, 12), random_configs(rng, 12)
    for k, (q0, q1) in enumerate(zip(starts, goals)):
        limits = MotionLimits(speed_scale=(1.0, 0.5, 0.2)[k % 3])
        traj = joint_trajectory(q0, q1, limits, q_min=Q_MIN, q_max=Q_MAX)
        n_cycles = traj.duration_s * limits.rate_hz
        assert abs(n_cycles - round(n_cycles)) < 1e-6  # a whole number of controller cycles
        s = traj.sample(limits.rate_hz)
        assert s.t[0] == 0.0 and s.t[-1] == traj.duration_s
        assert np.array_equal(s.q[0], q0) and np.array_equal(s.q[-1], q1)
        for x in (s.qd, s.qdd):
            assert np.all(x[0] == 0.0) and np.all(x[-1] == 0.0)
        assert_within_limits(s, limits, limits.rate_hz)
        check_samples(s, limits, Q_MIN, Q_MAX)
    assert_derivatives_consistent(traj, np.linspace(0.01, traj.duration_s - 0.01, 200))


def test_time_optimal_when_one_joint_limits_the_move():
    """A move dominated by one joint takes that joint's 1-DoF time-optimal time (closed form)."""
    v, a, j = LIMITS.velocity(), LIMITS.acceleration(), LIMITS.jerk()
    period = LIMITS.period_s
    for d in (4.0, 1.5, 0.3):  # cruise at top speed; top acceleration only; jerk-limited only
        q0 = np.zeros(6)
        q1 = np.array([d, 0.1 * d, -0.1 * d, 0.2 * d, 0.0, 0.3 * d])
        traj = joint_trajectory(q0, q1, LIMITS)
        t_min = rest_to_rest_time(d, v[0], a[0], j[0])
        assert t_min <= traj.duration_s < t_min + period + 1e-9, (d, t_min, traj.duration_s)
        s = traj.sample(LIMITS.rate_hz)
        moving = q1 != q0  # synchronized: every moving joint arrives only at the end
        assert np.all(np.abs(s.q[-3] - q1)[moving] > 0.0)
    # the regimes above are all exercised
    cruise_from = v[0] * (a[0] / j[0] + v[0] / a[0])  # 3.05 rad
    top_acceleration_from = 2 * a[0] ** 3 / j[0] ** 2  # 0.70 rad
    assert 4.0 > cruise_from > 1.5 > top_acceleration_from > 0.3
    # half the speed scale: twice the time (to a cycle or two)
    slow = joint_trajectory(np.zeros(6), [2.5, 0, 0, 0, 0, 0], MotionLimits(speed_scale=0.5))
    fast = joint_trajectory(np.zeros(6), [2.5, 0, 0, 0, 0, 0], LIMITS)
    assert abs(slow.duration_s - 2 * fast.duration_s) <= 2 * period + 1e-9


def test_moving_start_and_overshoot_past_position_limits():
    q0 = np.radians([0.0, 30.0, 90.0, 0.0, 0.0, 0.0])
    q1 = np.radians([20.0, 0.0, 90.0, 0.0, 0.0, 0.0])
    qd0 = np.array([1.0, -0.5, 0.0, 0.0, 0.0, 0.0])
    traj = joint_trajectory(q0, q1, LIMITS, qd_start=qd0, q_min=Q_MIN, q_max=Q_MAX)
    s = traj.sample(LIMITS.rate_hz)
    assert np.allclose(s.qd[0], qd0) and np.array_equal(s.q[-1], q1) and np.all(s.qd[-1] == 0)
    assert_within_limits(s, LIMITS, LIMITS.rate_hz)
    # joint_2 at 40 deg rising at 4 rad/s cannot stop before +45 deg
    up = np.radians([0.0, 40.0, 90.0, 0.0, 0.0, 0.0])
    with pytest.raises(
        TrajectoryError,
        match=r"^the motion of joint_2 spans \[0.523599, 1.78203\] rad \(it overshoots from its start velocity\), "
        r"outside its position limits \[-3.31613, 0.785398\] rad$",
    ):
        joint_trajectory(up, q0, LIMITS, qd_start=[0, 4.0, 0, 0, 0, 0], q_min=Q_MIN, q_max=Q_MAX)


def test_waypoints_stop_at_each():
    wps = np.radians([[0, -30, 90, 0, 20, 0], [40, -50, 120, 30, -20, 90], [-20, -10, 60, -45, 10, -90]])
    traj = joint_waypoints_trajectory(wps, LIMITS, q_min=Q_MIN, q_max=Q_MAX)
    legs = [joint_trajectory(a, b, LIMITS) for a, b in itertools.pairwise(wps)]
    assert traj.duration_s == pytest.approx(sum(leg.duration_s for leg in legs), abs=1e-12)
    at = traj.evaluate(np.array([0.0, legs[0].duration_s, traj.duration_s]))
    assert np.allclose(at.q, wps, atol=1e-12) and np.allclose(at.qd, 0.0, atol=1e-12)
    assert_within_limits(traj.sample(LIMITS.rate_hz), LIMITS, LIMITS.rate_hz)
    with pytest.raises(TrajectoryError, match="^waypoints must be at least 2 configurations, got 1$"):
        joint_waypoints_trajectory(wps[:1], LIMITS)
    with pytest.raises(
        JointError, match=r"^waypoints\[1\] must have 6 entries, one per joint joint_1..joint_6, got shape \(5,\)$"
    ):
        joint_waypoints_trajectory([wps[0], wps[1][:5]], LIMITS)


def test_same_start_and_goal_is_one_sample():
    q = np.radians([0, -30, 90, 0, 20, 0])
    traj = joint_trajectory(q, q, LIMITS)
    s = traj.sample(LIMITS.rate_hz)
    assert traj.duration_s == 0.0 and s.t.tolist() == [0.0] and np.array_equal(s.q[0], q)


def test_sampling_at_another_rate_ends_exactly_at_the_duration():
    traj = joint_trajectory(np.zeros(6), [0.3, 0, 0, 0, 0, 0], LIMITS)
    s = traj.sample(333.0)
    assert s.t[-1] == traj.duration_s and np.array_equal(s.q[-1], traj.q_end)
    assert np.all(np.diff(s.t) > 0) and np.diff(s.t)[:-1] == pytest.approx(1 / 333.0)
    assert sample_times(0.01, 500.0).tolist() == pytest.approx([0.0, 0.002, 0.004, 0.006, 0.008, 0.01])


@pytest.mark.parametrize(
    "args, kwargs, error, message",
    [
        (
            ([0.0] * 5, [0.0] * 6),
            {},
            JointError,
            r"q_start must have 6 entries, one per joint joint_1..joint_6, got shape \(5,\)",
        ),
        (
            ([0.0] * 6, [0, 0, float("nan"), 0, 0, 0]),
            {},
            JointError,
            r"q_goal\[2\] \(joint_3\) is nan; expected a finite number",
        ),
        (
            ([0.0] * 6, ["a"] * 6),
            {},
            JointError,
            r"q_goal must be 6 numbers, one per joint joint_1..joint_6, got \['a', 'a', 'a', 'a', 'a', 'a'\]",
        ),
        (
            ([0.0] * 6, [0, 1.0, 0, 0, 0, 0]),
            {"q_min": Q_MIN, "q_max": Q_MAX},
            JointError,
            r"q_goal\[1\] \(joint_2\) = 1 rad is outside its position limits \[-3.31613, 0.785398\] rad",
        ),
        (
            ([0.0] * 6, [0.0] * 6),
            {"q_min": Q_MIN},
            JointError,
            r"give both q_min and q_max \(joint position limits \[rad\]\), or neither",
        ),
        (
            ([0.0] * 6, [0.0] * 6),
            {"qd_start": [0, 0, 0, 0, 0, 20.0]},
            TrajectoryError,
            r"qd_start\[5\] \(joint_6\) = 20 rad/s exceeds its limit 10.472 rad/s",
        ),
        (
            ([0.0] * 6, [0.0] * 6),
            {"qdd_start": -30.0},
            TrajectoryError,
            r"qdd_start\[0\] \(joint_1\) = -30 rad/s\^2 exceeds its limit 8.72665 rad/s\^2",
        ),
    ],
)
def test_joint_trajectory_bad_inputs(args, kwargs, error, message):
    with pytest.raises(error, match=f"^{message}$"):
        joint_trajectory(*args, LIMITS, **kwargs)


def test_sample_rate_must_be_positive():
    traj = joint_trajectory(np.zeros(6), [0.1, 0, 0, 0, 0, 0], LIMITS)
    for bad in (0, -1.0, float("nan")):
        with pytest.raises(TrajectoryError, match=rf"^rate_hz must be a positive finite number \[Hz\], got {bad}$"):
            traj.sample(bad)


def test_check_samples_names_the_violation():
    traj = joint_trajectory(np.zeros(6), [1.0, 0, 0, 0, 0, 0], LIMITS)
    s = traj.sample(LIMITS.rate_hz)
    with pytest.raises(
        TrajectoryError, match=r"^velocity of joint_1 at t = 0\.\d+ s is \d\.\d+ rad/s, beyond its limit 2.18166 rad/s$"
    ):
        check_samples(s, MotionLimits(speed_scale=0.5))
    with pytest.raises(
        TrajectoryError,
        match=r"^position of joint_1 at t = 0\.\d+ s is 0.5\d+ rad, outside its limits \[-1, 0.5\] rad$",
    ):
        check_samples(s, LIMITS, -np.ones(6), np.full(6, 0.5))


# --- joint paths and their timing ---
def test_joint_path_bounds_are_exact():
    rng = np.random.default_rng(3)
    samples = np.cumsum(rng.normal(scale=0.05, size=(21, 6)), axis=0)
    path = JointPath(samples)
    s = np.linspace(0.0, 1.0, 200001)
    dense = [np.abs(path.evaluate(s, k)).max(axis=0) for k in (1, 2, 3)]
    for bound, seen in zip(path.derivative_bounds(), dense):
        assert np.all(bound >= seen * (1 - 1e-12)) and np.all(bound <= seen * (1 + 1e-6))
    lo, hi = path.position_bounds()
    q = path.evaluate(s)
    assert np.all(lo <= q.min(axis=0) + 1e-15) and np.all(lo >= q.min(axis=0) - 1e-9)
    assert np.all(hi >= q.max(axis=0) - 1e-15) and np.all(hi <= q.max(axis=0) + 1e-9)
    assert np.allclose(path.evaluate(path.knots), samples, rtol=0, atol=1e-15)


def test_path_speed_limits_satisfy_the_chain_rule_bounds():
    rng = np.random.default_rng(4)
    v, a, j = LIMITS.velocity(), LIMITS.acceleration(), LIMITS.jerk()
    found = 0
    for _ in range(200):
        Q1, Q2, Q3 = rng.uniform(0, 2, 6), rng.uniform(0, 5, 6), rng.uniform(0, 50, 6)
        Q1[rng.integers(6)] = 0.0  # a joint that does not move
        V, A, J = (float(x) for x in path_speed_limits(Q1, Q2, Q3, v, a, j, rng.uniform(0.05, 1), rng.uniform(0.05, 1)))
        if math.isnan(V):
            assert math.isnan(A) and math.isnan(J)
            continue
        found += 1
        assert V > 0 and A > 0 and J > 0
        assert np.all(Q1 * V <= v * (1 + 1e-12))
        assert np.all(Q2 * V**2 + Q1 * A <= a * (1 + 1e-12))
        assert np.all(Q3 * V**3 + 3 * Q2 * V * A + Q1 * J <= j * (1 + 1e-12))
    assert found > 100
    # vectorized over fractions: the same numbers
    fv, fa = np.linspace(0.1, 1.0, 7), np.linspace(1.0, 0.1, 7)
    Vs, As, Js = path_speed_limits(Q1, Q2, Q3, v, a, j, fv, fa)
    for k in range(7):
        one = path_speed_limits(Q1, Q2, Q3, v, a, j, fv[k], fa[k])
        assert np.array_equal(np.array(one), np.array([Vs[k], As[k], Js[k]]), equal_nan=True)
    with pytest.raises(TrajectoryError, match="^the joint path does not move any joint; nothing to time$"):
        path_speed_limits(np.zeros(6), np.zeros(6), np.zeros(6), v, a, j, 1.0, 1.0)


def test_timing_a_straight_joint_path_is_as_fast_as_ruckig():
    """On a straight joint-space path led by one joint in every limit, the path timing is the
    joint move's time-optimal duration."""
    q0, q1 = np.zeros(6), np.array([1.2, 0.3, -0.2, 0.0, 0.1, 0.5])
    path = JointPath(q0 + np.linspace(0, 1, 11)[:, None] * (q1 - q0))
    timed = time_path(path, LIMITS)
    direct = joint_trajectory(q0, q1, LIMITS)
    assert abs(timed.duration_s - direct.duration_s) <= LIMITS.period_s + 1e-9
    s = timed.sample(LIMITS.rate_hz)
    assert_within_limits(s, LIMITS, LIMITS.rate_hz)
    assert np.array_equal(s.q[-1], q1) and np.array_equal(s.q[0], q0)


def test_timing_a_curved_joint_path_within_limits():
    s = np.linspace(0.0, 1.0, 41)[:, None]
    q = np.radians([0.0, -30.0, 120.0, 0.0, 30.0, 0.0]) + np.hstack(
        [
            0.6 * np.sin(np.pi * s),
            0.3 * (1 - np.cos(2 * np.pi * s)),
            0.2 * np.sin(3 * np.pi * s),
            0.5 * s,
            0.4 * np.sin(2 * np.pi * s),
            1.0 * s,
        ]
    )
    timed = time_path(JointPath(q), LIMITS)
    samples = timed.sample(LIMITS.rate_hz)
    assert_within_limits(samples, LIMITS, LIMITS.rate_hz)
    assert np.array_equal(samples.q[0], q[0]) and np.array_equal(samples.q[-1], q[-1])
    assert np.all(samples.qd[[0, -1]] == 0) and np.all(samples.qdd[[0, -1]] == 0)
    assert_derivatives_consistent(timed, np.linspace(0.01, timed.duration_s - 0.01, 200))


# --- Cartesian segments ---
def _deviation_from_segment_m(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    u = np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + u[:, None] * ab), axis=1)


T_SIDE = make_pose(rot_x(np.pi), [0.55, 0.20, 0.30])  # 10 cm sideways: joint_1 turns


@pytest.mark.parametrize("T_goal", [T_BELOW, T_SIDE], ids=["down-and-turn", "sideways"])
def test_cartesian_segment_stays_on_the_line_within_limits(T_goal):
    traj = cartesian_trajectory(T_ABOVE, T_goal, dls_ik, Q_ABOVE, LIMITS, q_min=Q_MIN, q_max=Q_MAX, fk_fn=fk)
    s = traj.sample(LIMITS.rate_hz)
    assert_within_limits(s, LIMITS, LIMITS.rate_hz)
    assert np.array_equal(s.q[0], Q_ABOVE) and np.all(s.qd[0] == 0) and np.all(s.qd[-1] == 0)
    assert np.all(s.qdd[0] == 0) and np.all(s.qdd[-1] == 0)
    T = np.stack([fk(q) for q in s.q])
    p = T[:, :3, 3]
    dev = _deviation_from_segment_m(p, T_ABOVE[:3, 3], T_goal[:3, 3])
    assert dev.max() < 1e-3 and dev.max() < 1e-6  # far inside the 1 mm asked for
    assert np.abs(T[-1] - T_goal).max() < 1e-9
    # the tool advances monotonically along the line
    along = (p - T_ABOVE[:3, 3]) @ (T_goal[:3, 3] - T_ABOVE[:3, 3])
    assert np.all(np.diff(along) >= -1e-12)
    assert_derivatives_consistent(traj, np.linspace(0.01, traj.duration_s - 0.01, 200))
    # a 10 cm line well under a second, yet at least as long as the joint-space move between the ends
    direct = joint_trajectory(Q_ABOVE, s.q[-1], LIMITS)
    assert direct.duration_s <= traj.duration_s < 1.0
    slow = cartesian_trajectory(T_ABOVE, T_goal, dls_ik, Q_ABOVE, MotionLimits(speed_scale=0.25))
    assert slow.duration_s == pytest.approx(4 * traj.duration_s, abs=4 * LIMITS.period_s)


def test_cartesian_segment_within_position_limits_at_and_between_samples():
    free = cartesian_trajectory(T_ABOVE, T_BELOW, dls_ik, Q_ABOVE, LIMITS)
    q3 = free.path.samples[:, 2]  # joint_3 rises by 0.4 degrees, then falls back
    _, hi = free.path.position_bounds()
    assert 0 < hi[2] - q3.max() < 1e-5  # the spline peaks just above the highest sample
    narrow = Q_MAX.copy()
    narrow[1] = Q_ABOVE[1] + np.radians(5.0)  # joint_2 rises by 12 degrees on this line
    with pytest.raises(
        TrajectoryError,
        match=r"^the IK solution at sample 23 of 50 \(s = 0.4600\) puts joint_2 at -0.982837 rad, outside its position "
        r"limits \[-3.31613, -0.986339\] rad$",
    ):
        cartesian_trajectory(T_ABOVE, T_BELOW, dls_ik, Q_ABOVE, LIMITS, q_min=Q_MIN, q_max=narrow)
    narrow = Q_MAX.copy()
    narrow[2] = (q3.max() + hi[2]) / 2  # every sample within, the spline between two of them not
    with pytest.raises(
        TrajectoryError,
        match=r"^the joint path of joint_3 spans \[3.58689, 3.59716\] rad between samples, outside its position limits "
        r"\[-0.506145, 3.59716\] rad$",
    ):
        cartesian_trajectory(T_ABOVE, T_BELOW, dls_ik, Q_ABOVE, LIMITS, q_min=Q_MIN, q_max=narrow)


def test_cartesian_configuration_flip_is_named():
    calls = [0]

    def flipping_ik(T, q_near):
        """The DLS solution, then from the 7th call on the other wrist solution of the same pose."""
        calls[0] += 1
        q = dls_ik(T, q_near)
        return _wrist_flip(q) if calls[0] >= 7 else q

    q_flip = _wrist_flip(Q_ABOVE)
    assert np.abs(fk(q_flip) - fk(Q_ABOVE)).max() < 1e-12  # a real second solution
    with pytest.raises(
        TrajectoryError,
        match=r"^the joint path jumps at sample 7 of 50 \(s = 0.1400\): joint_4 moves 3.14\d rad from sample 6, more than "
        r"max_joint_step_rad = 0.1 rad \(a configuration flip or a singularity on the line\)$",
    ):
        cartesian_trajectory(T_ABOVE, T_BELOW, flipping_ik, Q_ABOVE, LIMITS)


def test_cartesian_same_pose_and_bad_inputs():
    still = cartesian_trajectory(T_ABOVE, T_ABOVE, dls_ik, Q_ABOVE, LIMITS)
    assert still.duration_s == 0.0 and np.array_equal(still.sample(LIMITS.rate_hz).q, Q_ABOVE[None])
    skew = T_BELOW.copy()
    skew[0, 1] += 0.1
    with pytest.raises(PoseError, match="^T_goal rotation is not rigid"):
        cartesian_trajectory(T_ABOVE, skew, dls_ik, Q_ABOVE, LIMITS)
    nan = T_ABOVE.copy()
    nan[0, 3] = np.nan
    with pytest.raises(PoseError, match=r"^T_start has non-finite entries \(NaN or inf\); expected finite numbers$"):
        cartesian_trajectory(nan, T_BELOW, dls_ik, Q_ABOVE, LIMITS)
    with pytest.raises(TrajectoryError, match="^step_m must be a positive finite number, got 0$"):
        cartesian_trajectory(T_ABOVE, T_BELOW, dls_ik, Q_ABOVE, LIMITS, step_m=0)
    with pytest.raises(
        JointError,
        match=r"^ik_fn result at sample 1 must have 6 entries, one per joint joint_1..joint_6, got shape \(3,\)$",
    ):
        cartesian_trajectory(T_ABOVE, T_BELOW, lambda T, q: q[:3], Q_ABOVE, LIMITS)
    with pytest.raises(
        TrajectoryError,
        match=r"^q_start is not at T_start: 54.3 mm and 0.158 rad from it; accepted: at most 1 mm and 0.01 rad$",
    ):
        cartesian_trajectory(T_ABOVE, T_BELOW, dls_ik, Q_ABOVE + 0.05, LIMITS, fk_fn=fk)
    far = make_pose(rot_x(np.pi), [2.0, 0.0, 0.3])  # out of reach (0.855 m to the wrist centre)

    def failing_ik(T, q_near):
        return dls_ik(T, q_near, iterations=20)

    with pytest.raises(
        TrajectoryError,
        match=r"^inverse kinematics failed at sample 151 of 727 \(s = 0.2077, TCP at \[0.8512, 0.0792, 0.3\] m\): "
        r"DLS IK did not converge, residual \S+$",
    ):
        cartesian_trajectory(T_ABOVE, far, failing_ik, Q_ABOVE, LIMITS)
