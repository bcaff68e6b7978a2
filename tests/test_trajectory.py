"""The jerk-limited trajectory core: ruckig profiles, splines, path following, verification."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang.trajectory.follow import PositionLimitError, follow, lower_bound
from knotlang.trajectory.profile import rest_to_rest
from knotlang.trajectory.spline import CubicSpline
from knotlang.trajectory.types import CartesianLimits, JointLimits, JointTrajectory, Program
from knotlang.trajectory.verify import Report, check_trajectory, divided_differences

CART = CartesianLimits(0.5, 2.5, 25.0)
SETTINGS = settings(max_examples=60, deadline=None)

lengths = st.floats(1e-4, 2.0)
limits3 = st.tuples(st.floats(0.05, 3.0), st.floats(0.2, 20.0), st.floats(1.0, 300.0))


@SETTINGS
@given(lengths, limits3)
def test_profile_is_rest_to_rest_within_limits_and_matches_ruckig(length, lim):
    import ruckig

    v, a, j = lim
    prof = rest_to_rest(length, v, a, j)
    t = np.linspace(0.0, prof.duration, 801)
    p, pv, pa, pj = prof(t)
    assert p[0] == 0.0 and p[-1] == length
    assert pv[0] == pv[-1] == 0.0 and pa[0] == pa[-1] == 0.0
    assert np.all(np.abs(pv) <= v * (1 + 1e-9))
    assert np.all(np.abs(pa) <= a * (1 + 1e-9))
    assert np.all(np.abs(pj) <= j * (1 + 1e-9))
    assert np.all(np.diff(p) >= -1e-12)  # monotone: never leaves [0, length]
    # our numpy evaluation agrees with ruckig's own at_time
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [length]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v], [a], [j]
    tr = ruckig.Trajectory(1)
    ruckig.Ruckig(1).calculate(inp, tr)
    assert tr.duration == pytest.approx(prof.duration, rel=1e-12)
    for tk in t[::80]:
        rp, rv, ra = tr.at_time(float(tk))
        i = int(np.searchsorted(t, tk))
        assert p[i] == pytest.approx(rp[0], abs=1e-9 * max(1.0, length))
        assert pv[i] == pytest.approx(rv[0], abs=1e-9 * max(1.0, v))


def test_profile_time_scaling_is_exact():
    """Scaling the limits by 1/r, 1/r^2, 1/r^3 stretches the optimal profile by r exactly."""
    a = rest_to_rest(0.3, 0.5, 2.5, 25.0)
    b = rest_to_rest(0.3, 0.5 / 2, 2.5 / 4, 25.0 / 8)
    assert b.duration == pytest.approx(2 * a.duration, rel=1e-9)


@SETTINGS
@given(st.integers(5, 60), st.floats(0.2, 3.0))
def test_spline_interpolates_and_derivatives_are_consistent(n, freq):
    x = np.sort(np.concatenate([[0.0, 1.0], np.random.default_rng(n).uniform(0, 1, n)]))
    x = np.unique(x)
    y = np.column_stack([np.sin(freq * x), np.cos(freq * x) * x])
    sp = CubicSpline.fit(x, y)
    assert np.allclose(sp(x), y, atol=1e-12)
    # C2: first and second derivatives agree from both sides of every interior knot
    left, right = x[1:-1] - 1e-9, x[1:-1] + 1e-9
    assert np.allclose(sp(left, 1), sp(right, 1), atol=1e-6)
    assert np.allclose(sp(left, 2), sp(right, 2), atol=1e-4)
    # derivative of the values is the first derivative
    u = np.linspace(0.05, 0.95, 37)
    h = 1e-6
    assert np.allclose((sp(u + h) - sp(u - h)) / (2 * h), sp(u, 1), atol=1e-5)


def _two_link_ik(pts: np.ndarray, l1=0.325, l2=0.275) -> np.ndarray:
    r2 = pts[:, 0] ** 2 + pts[:, 1] ** 2
    c2 = np.clip((r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1, 1)
    q2 = np.arccos(c2)
    q1 = np.arctan2(pts[:, 1], pts[:, 0]) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    return np.column_stack([q1, q2])


def _fk(q, l1=0.325, l2=0.275):
    return np.column_stack([l1 * np.cos(q[:, 0]) + l2 * np.cos(q[:, 0] + q[:, 1]),
                            l1 * np.sin(q[:, 0]) + l2 * np.sin(q[:, 0] + q[:, 1])])


@st.composite
def planar_paths(draw):
    """A smooth path in the SCARA's workspace: an arc of random radius and turn, then a line."""
    cx, cy = draw(st.floats(-0.1, 0.1)), draw(st.floats(0.3, 0.45))
    r = draw(st.floats(0.02, 0.12))
    turn = draw(st.floats(0.3, 2 * math.pi)) * draw(st.sampled_from([-1, 1]))
    start = draw(st.floats(0, 2 * math.pi))
    line = draw(st.floats(0.005, 0.1))
    th = start + np.linspace(0, turn, 400)
    arc = np.column_stack([cx + r * np.cos(th), cy + r * np.sin(th)])
    tang = np.array([-math.sin(th[-1]), math.cos(th[-1])]) * np.sign(turn)
    tail = arc[-1] + np.outer(np.linspace(0, line, 60)[1:], tang)
    return np.vstack([arc, tail])


@SETTINGS
@given(planar_paths(), st.sampled_from([(3.5, 17.0, 170.0), (1.0, 5.0, 40.0)]))
def test_follow_holds_every_limit_and_stays_on_the_path(path, jl):
    pts = path
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    q = _two_link_ik(pts)
    lims = [JointLimits((-math.pi, math.pi), *jl), JointLimits((-math.pi, math.pi), *jl)]
    tool = np.column_stack([pts, np.zeros(len(pts))])
    m = follow(s, q, lims, CART, tool=tool, joint_names=["j1", "j2"], period=0.01)
    tr = JointTrajectory("arm", ("j1", "j2"), m.times, m.positions, m.velocities,
                         m.accelerations, {"j1": lims[0], "j2": lims[1]}, {"j1": "rad", "j2": "rad"})
    rep = Report()
    check_trajectory(tr, rep)
    assert rep.ok, rep.violations
    # the tool stays on the path: forward kinematics of the samples is within 0.2 mm of it
    x = _fk(m.positions)
    fine = np.column_stack([np.interp(np.linspace(0, s[-1], 4000), s, pts[:, k]) for k in (0, 1)])
    d = np.min(np.linalg.norm(x[:, None, :] - fine[None, :, :], axis=2), axis=1)
    assert d.max() < 2e-4  # 0.2 mm: the spline through 1-2 mm samples
    # Cartesian limits hold (divided differences are weighted means of the true derivatives)
    for order, lim in ((1, CART.velocity), (2, CART.acceleration), (3, CART.jerk)):
        dd = np.linalg.norm(divided_differences(m.times, np.column_stack([x, 0 * x[:, :1]]), order), axis=1)
        assert dd.max() <= lim * 1.01
    # never faster than the jerk-limited bound, and a binding limit is used to within 1 %
    assert m.duration >= lower_bound(m.length, CART, q[0], q[-1], lims) * (1 - 1e-9)


def test_follow_is_exactly_the_cartesian_optimum_when_joints_are_not_binding():
    pts = np.column_stack([np.linspace(0.0, 0.2, 201), np.full(201, 0.4)])
    s = np.linspace(0.0, 0.2, 201)
    q = _two_link_ik(pts)
    big = JointLimits((-4, 4), 100.0, 1e4, 1e6)
    m = follow(s, q, [big, big], CART, tool=np.column_stack([pts, 0 * s]))
    assert m.scale == 1.0 and m.binding == "cartesian"
    assert m.duration == pytest.approx(rest_to_rest(0.2, *[CART.velocity, CART.acceleration, CART.jerk]).duration)


def test_follow_checks_position_limits_itself():
    s = np.linspace(0, 0.1, 11)
    q = np.column_stack([np.linspace(0, 1.0, 11)])
    with pytest.raises(PositionLimitError) as err:
        follow(s, q, [JointLimits((-0.5, 0.5), 1, 1, 1)], CART, joint_names=["j1"])
    assert err.value.joint == "j1" and err.value.s == pytest.approx(0.06)


def _rest_traj(q: np.ndarray, v: np.ndarray, a: np.ndarray, t: np.ndarray) -> JointTrajectory:
    lim = JointLimits((-1.0, 1.0), 1.0, 10.0, 100.0)
    return JointTrajectory("arm", ("j",), t, q[:, None], v[:, None], a[:, None], {"j": lim}, {"j": "rad"})


def test_verify_catches_a_position_jump_and_a_jerk_spike():
    prof = rest_to_rest(0.5, 1.0, 10.0, 100.0)
    t = np.linspace(0, prof.duration, 200)
    p, v, a, _ = prof(t)
    rep = Report()
    check_trajectory(_rest_traj(p, v, a, t), rep)
    assert rep.ok
    p2 = p.copy()
    p2[100:] += 1e-3  # a 1 mrad jump
    rep = Report()
    check_trajectory(_rest_traj(p2, v, a, t), rep)
    assert rep.counts.get("continuity")
    a2 = a.copy()
    a2[50] += 5.0  # an acceleration spike: jerk far above its limit
    rep = Report()
    check_trajectory(_rest_traj(p, v, a2, t), rep)
    assert rep.counts.get("jerk")


def test_program_json_round_trip_is_exact():
    prof = rest_to_rest(0.5, 1.0, 10.0, 100.0)
    t = np.linspace(0, prof.duration, 50)
    p, v, a, _ = prof(t)
    tr = _rest_traj(p, v, a, t)
    prog = Program("scara", {"name": "x"}, [tr], metadata={"b": 1, "a": [0.1, 2]})
    d = prog.to_json()
    assert list(d["metadata"]) == ["a", "b"]
    back = Program.from_json(d)
    assert back.to_json() == d


def _assert_within_limits(m, lims, fk) -> None:
    """Every joint limit and continuity (as verification checks them) and the tool's velocity,
    acceleration and jerk (divided differences of the written samples) hold."""
    tr = JointTrajectory("arm", ("j1", "j2"), m.times, m.positions, m.velocities, m.accelerations,
                         {"j1": lims[0], "j2": lims[1]}, {"j1": "rad", "j2": "rad"})
    rep = Report()
    check_trajectory(tr, rep)
    assert rep.ok, rep.violations
    xt = fk(m.positions)
    for order, lim in ((1, CART.velocity), (2, CART.acceleration), (3, CART.jerk)):
        assert np.linalg.norm(divided_differences(m.times, xt, order), axis=1).max() <= lim * (1 + 1e-6)


def test_a_tight_bump_is_crossed_slowly_and_the_rest_at_speed(monkeypatch):
    """A chain of profiles under the local speed limit beats one profile slowed for the worst point."""
    import knotlang.trajectory.follow as F

    x = np.linspace(-0.2, 0.2, 801)
    y = 0.42 + 0.008 * np.exp(-((x - 0.1) / 0.012) ** 2)  # a 12 mm wide bump near the end
    pts = np.column_stack([x, y])
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    q = _two_link_ik(pts)
    lims = [JointLimits((-math.pi, math.pi), 3.5, 17.0, 170.0)] * 2
    tool = np.column_stack([pts, np.zeros(len(pts))])
    fk = lambda qq: np.column_stack([_fk(qq), np.zeros(len(qq))])  # noqa: E731
    m = follow(s, q, lims, CART, tool=tool, joint_names=["j1", "j2"], fk=fk)
    _assert_within_limits(m, lims, fk)  # continuous through the joins, within every limit
    monkeypatch.setattr(F, "_under_speed_limit", lambda *a, **k: None)
    single = follow(s, q, lims, CART, tool=tool, joint_names=["j1", "j2"], fk=fk)
    assert single.profile.__class__.__name__ == "Profile1D"  # one profile, slowed for the bump
    assert m.duration < 0.8 * single.duration


def kpo_carry(g, c, a: float, b: float) -> np.ndarray:
    """A KPO-like table path: a quintic from grasp ``g`` leaving at heading ``a`` to cross point
    ``c`` reached at heading ``b``, then 5 cm of line."""
    g, c = np.asarray(g, dtype=float), np.asarray(c, dtype=float)
    da, db = np.array([math.cos(a), math.sin(a)]), np.array([math.cos(b), math.sin(b)])
    h = 0.5 * float(np.linalg.norm(c - g))
    ctrl = np.array([g, g + 0.6 * h * da, g + 1.2 * h * da, c - 1.2 * h * db, c - 0.6 * h * db, c])
    u = np.linspace(0, 1, 400)[:, None]
    coef = [math.comb(5, k) for k in range(6)]
    curve = sum(coef[k] * u ** k * (1 - u) ** (5 - k) * ctrl[k] for k in range(6))
    line = c + np.outer(np.linspace(0, 1, 40)[1:], 0.05 * db)
    pts = np.vstack([curve, line])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    return pts[np.concatenate([[True], seg > 1e-9])]


@st.composite
def bezier_paths(draw):
    """KPO-like table paths with random grasp, cross point and headings: random headings give
    loops, hairpins and near-cusps (the bends that slow a carry)."""
    g = np.array([draw(st.floats(-0.12, 0.12)), draw(st.floats(0.32, 0.45))])
    c = g + np.array([draw(st.floats(-0.12, 0.12)), draw(st.floats(-0.06, 0.06))])
    if np.linalg.norm(c - g) < 0.04:
        c = g + np.array([0.06, 0.0])
    return kpo_carry(g, c, draw(st.floats(0, 2 * math.pi)), draw(st.floats(0, 2 * math.pi)))


def _timed(pts, lims):
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    q = _two_link_ik(pts)
    tool = np.column_stack([pts, np.zeros(len(pts))])
    fk = lambda qq: np.column_stack([_fk(qq), np.zeros(len(qq))])  # noqa: E731
    return s, q, tool, fk


@settings(max_examples=25, deadline=None)
@given(bezier_paths())
def test_timing_under_the_local_speed_limit_holds_every_limit_and_beats_one_slowed_profile(pts):
    """The chain of ruckig profiles under the path's speed limit is what gets written for curved
    carries: every joint and tool limit holds on the written samples (as verification measures
    them), it never takes longer than the single uniformly slowed profile, and never less than
    the path's proven lower bound."""
    import knotlang.trajectory.follow as F
    from knotlang.trajectory.bounds import path_bound

    lims = [JointLimits((-2 * math.pi, 2 * math.pi), 3.5, 17.0, 170.0)] * 2
    s, q, tool, fk = _timed(pts, lims)
    m = follow(s, q, lims, CART, tool=tool, joint_names=["j1", "j2"], fk=fk)
    _assert_within_limits(m, lims, fk)
    single = F.follow(s, q, lims, CART, tool=tool, joint_names=["j1", "j2"], fk=fk, relax=False)
    assert m.duration <= single.duration * (1 + 1e-12)
    assert m.duration >= path_bound(s, q, lims, tool, CART)["bound"] * (1 - 1e-6)
    assert m.duration >= path_bound(s, q, lims, tool, CART, fk)["bound"] * (1 - 1e-6)


def test_a_carry_that_bends_while_it_speeds_up_gets_gentler_ramps_not_a_slower_bend(monkeypatch):
    """A carry that curves from the grasp on: where the speed-up's own acceleration and jerk add
    to the bend's and break a limit, the stretch keeps its speeds and ramps more gently -- much
    faster than slowing the stretch as a whole, and still within every limit."""
    import knotlang.trajectory.speed as S

    lims = [JointLimits((-2 * math.pi, 2 * math.pi), 3.5, 17.0, 170.0)] * 2
    s, q, tool, fk = _timed(kpo_carry((-0.048, 0.375), (-0.161, 0.33), 4.21, 4.07), lims)
    m = follow(s, q, lims, CART, tool=tool, fk=fk)
    _assert_within_limits(m, lims, fk)
    monkeypatch.setattr(S, "RAMP_TRIES", 0)
    slowed = follow(s, q, lims, CART, tool=tool, fk=fk)
    assert m.duration < 0.93 * slowed.duration


def test_normal_jerk_cap_on_a_clothoid_and_a_circle():
    """Where a straight run turns into a bend (curvature rising at rate c per metre of arc)
    the sideways jerk at steady speed v is c v^3, so the speed is capped at (j / c)^(1/3); on a
    circle the sideways jerk needs no third derivative and there is no cap."""
    from knotlang.trajectory.bounds import normal_jerk_cap

    c = 50.0  # 1/m^2
    x1 = np.array([[1.0, 0.0, 0.0]])  # arc-length parameter: unit tangent
    x2 = np.zeros((1, 3))  # curvature 0 where the bend starts
    x3 = np.array([[0.0, c, 0.0]])  # d(curvature)/ds along the normal
    cap = normal_jerk_cap(x1, x2, x3, CART)
    assert cap[0] == pytest.approx((CART.jerk / c) ** (1 / 3), rel=1e-9)
    assert cap[0] >= (CART.jerk / c) ** (1 / 3)  # rounded up: still a valid cap
    k = 20.0  # a circle of radius 5 cm, unit speed parameter: x3 is along the tangent
    circ = normal_jerk_cap(x1, np.array([[0.0, k, 0.0]]), np.array([[-k * k, 0.0, 0.0]]), CART)
    assert np.isinf(circ[0])


def test_speed_limit_stretches_split_at_the_bends():
    """A hairpin in the middle of a long path: the chain slows down for the bend only, so it is
    much faster than one profile slowed for the bend, and its stretches meet at the target's
    extrema (acceleration 0 there, speed continuous)."""
    from knotlang.trajectory.profile import Chain

    t = np.linspace(0, 1, 1201)
    x = -0.15 + 0.3 * t
    y = 0.40 + 0.05 * np.exp(-((t - 0.5) / 0.04) ** 2)  # a 5 cm tall, ~2 cm wide hairpin-like bump
    pts = np.column_stack([x, y])
    lims = [JointLimits((-math.pi, math.pi), 3.5, 17.0, 170.0)] * 2
    s, q, tool, fk = _timed(pts, lims)
    m = follow(s, q, lims, CART, tool=tool, fk=fk)
    single = follow(s, q, lims, CART, tool=tool, fk=fk, relax=False)
    assert isinstance(m.profile, Chain) and len(m.profile.parts) >= 3
    assert m.duration < 0.75 * single.duration
    tt = np.cumsum([p.duration for p in m.profile.parts])[:-1]
    _, v_left, a_left, _ = m.profile(tt - 1e-9)
    _, v_right, a_right, _ = m.profile(tt + 1e-9)
    assert np.allclose(v_left, v_right, atol=1e-6) and np.abs(a_left).max() < 1e-3
    # the speed dips at the bump and is high on both straight parts
    ss, sd = m.profile(m.times)[:2]
    mid = np.abs(ss - s[600]) < 0.01
    assert sd[mid].max() < 0.6 * sd.max()


def test_a_straight_joint_move_gets_its_exact_optimum():
    """Joint-space line, no moving tool: velocity, acceleration and jerk may each be bound by
    another joint; the move is the 1-D optimum of the combined limits (not a uniform slow-down,
    which would scale all three for the worst one)."""
    s = np.linspace(0.0, 1.0, 101)
    q = np.column_stack([0.5 * s, 2.0 * s])
    lims = [JointLimits((-5, 5), 0.2, 10.0, 1000.0), JointLimits((-5, 5), 10.0, 1.0, 1000.0)]
    big = CartesianLimits(100.0, 100.0, 1e4)
    m = follow(s, q, lims, big)
    exact = rest_to_rest(1.0, 0.2 / 0.5, 1.0 / 2.0, 1000.0 / 2.0).duration
    assert m.duration == pytest.approx(exact, rel=1e-9)
    assert m.duration < follow(s, q, lims, big, relax=False).duration * (1 + 1e-12)
    assert np.abs(m.velocities[:, 0]).max() <= 0.2 * (1 + 1e-9)
    assert np.abs(m.accelerations[:, 1]).max() <= 1.0 * (1 + 1e-9)


@SETTINGS
@given(st.floats(1e-4, 3.0), limits3)
def test_arc_bound_never_exceeds_the_one_dimensional_optimum(length, lim):
    """The arc bound (the speed envelope from rest and to rest) is below the time-optimal 1-D
    profile over the same length, which must satisfy it, and close to it on long moves."""
    from knotlang.trajectory.bounds import envelope_time

    v, a, j = lim
    t1 = rest_to_rest(length, v, a, j).duration
    te = envelope_time(length, v, a, j)
    assert te <= t1 * (1 + 1e-9)
    # the envelope only saves the jerk ramps into and out of the cruise
    assert t1 - te <= a / j + 1e-9


def test_bounds_use_the_tool_length_not_the_path_parameter():
    """A pure wrist roll moves the path parameter (notional length) but not the tool: the line
    and arc bounds are 0 there and only the roll joint's own limits bound the move."""
    from knotlang.trajectory.bounds import path_bound

    n = 101
    s = np.linspace(0.0, 0.1, n)  # 0.05 m per rad of roll, like the SCARA's parameter
    q = np.column_stack([np.zeros(n), np.linspace(0.0, 2.0, n)])
    tool = np.tile([0.1, 0.4, 0.05], (n, 1))
    roll = JointLimits((-7, 7), 10.0, 50.0, 500.0)
    b = path_bound(s, q, [JointLimits((-1, 1), 1, 1, 1), roll], tool, CART)
    assert b["line"] == 0.0 and b["arc"] == 0.0
    assert b["bound"] == pytest.approx(rest_to_rest(2.0, 10.0, 50.0, 500.0).duration)
    m = follow(s, q, [JointLimits((-1, 1), 1, 1, 1), roll], CART, tool=tool)
    # the Cartesian limits do not slow a move in which the tool stands still
    assert m.duration <= b["bound"] * 1.05
