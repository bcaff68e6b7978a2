"""Follow a path with one jerk-limited profile along its arc length, time-scaled until limits hold.

Per-axis time synchronization (ruckig's default with several DoFs) bends
straight lines: every axis gets its own profile shape. Instead, one DoF -- the
arc length ``s`` of the tool along the path -- gets a time-optimal rest-to-rest
ruckig profile with the Cartesian limits, and the joints follow through the
path's inverse kinematics ``q(s)`` (a C2 cubic spline through the backend's
IK samples). By the chain rule::

    q'  = dq/ds * s'
    q'' = d2q/ds2 * s'^2 + dq/ds * s''
    q''' = d3q/ds3 * s'^3 + 3 d2q/ds2 * s' s'' + dq/ds * s'''

and likewise for the tool point (its acceleration grows with curvature, so
the Cartesian limits are re-checked, not assumed). If any limit is exceeded by
a factor ``r`` (velocity r, acceleration r^2, jerk r^3), all three 1-D limits
are scaled by 1/r, 1/r^2, 1/r^3: the time-optimal profile of scaled limits is
the old profile slowed down uniformly by r, so one rescale meets the worst
limit exactly; a small margin and a re-check make it hold on a grid four times
finer than the output.

A path slowed down that way for one tight bend or one joint near its speed
limit is slow everywhere. So a slowed path is also timed under its *local*
speed limit (:mod:`.speed`): a chain of ruckig profiles, one per stretch
between the speed target's minima and maxima, each slowed down only as much
as its own stretch needs; the faster timing is kept. A straight line in joint
space with no moving tool gets its exact optimum instead (each of velocity,
acceleration and jerk may be bound by another joint).

Position limits: ruckig (free build) ignores them, so :func:`follow` checks
every joint sample against its range and reports the first violation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, NamedTuple, Sequence

import numpy as np

from .profile import Profile1D, rest_to_rest
from .spline import CubicSpline
from .types import CartesianLimits, JointLimits

#: fraction of each limit actually used after scaling (room for sampling between check points)
MARGIN = 0.995
#: points of the check grid per output sample
CHECK_DENSITY = 4
#: spacing of the spline knots along the path (m). Third derivatives of a cubic
#: spline through points h apart amplify any irregularity of the samples by
#: 1/h^3; at 1 mm the joint jerk of a smooth path came out noisy (sign flips
#: sample to sample, 60 % of the limit), at 5 mm it is smooth, and the spline
#: still passes within micrometres of the IK samples (tests measure it).
KNOT_SPACING = 0.005


class PositionLimitError(ValueError):
    """A joint leaves its position range along the path: ``joint``, ``value``, ``s`` (m)."""

    def __init__(self, joint: str, value: float, lo: float, hi: float, s: float):
        super().__init__(f"joint {joint} would reach {value:.6g}, outside [{lo:.6g}, {hi:.6g}], "
                         f"{s * 1000:.1f} mm along the path")
        self.joint, self.value, self.lo, self.hi, self.s = joint, value, lo, hi, s


@dataclass(frozen=True)
class Motion:
    """A timed rest-to-rest move: samples at ``times`` (from 0) of joints and tool point.

    ``scale`` is the duration over that of the optimal profile under the path
    parameter's own caps (the Cartesian limits, raised where the parameter runs
    ahead of the tool; 1.0: they alone decided the timing); ``binding`` names
    the limit that forced the slow-down (``"cartesian"``, ``"j1 velocity"``,
    ``"tool acceleration"``...).
    """

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    tool: np.ndarray  # M x 3 (or M x 0 when no Cartesian samples were given)
    profile: Profile1D
    scale: float
    binding: str
    length: float

    @property
    def duration(self) -> float:
        return self.profile.duration


def _peaks(spline_q: CubicSpline, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray,
           sddd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-column |velocity|, |acceleration|, |jerk| along the samples (M x d each)."""
    d1, d2, d3 = spline_q.derivatives(s, 1, 2, 3)
    v = d1 * sd[:, None]
    a = d2 * (sd ** 2)[:, None] + d1 * sdd[:, None]
    j = d3 * (sd ** 3)[:, None] + 3 * d2 * (sd * sdd)[:, None] + d1 * sddd[:, None]
    return v, a, j


#: a profile's arc length, speed, acceleration and jerk at some times
ProfileState = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


class Checked(NamedTuple):
    """How much of each limit a timing uses at check points: ``use[c, i]`` is
    ``(value / limit) ** (1 / order)`` of the limit ``names[c]`` at ``times[i]``,
    where the path parameter is ``s[i]`` (so a caller can place an excess on the path).
    A row per limit: maxima per limit and per point are then both fast reductions."""

    times: np.ndarray
    s: np.ndarray
    use: np.ndarray  # len(names) x len(times)
    names: tuple[str, ...]


def _usage(spline_q: CubicSpline, joint_limits: Sequence[JointLimits],
           spline_x: CubicSpline | None, cart: CartesianLimits, prof, times: np.ndarray,
           names: Sequence[str], fk=None, period: float = 0.01,
           state: ProfileState | None = None) -> list[Checked]:
    """Every limit's use: the joints' (velocity, acceleration, jerk of each joint in turn) at
    ``times``, then the tool's.

    Joints (and a tool spline) are evaluated at ``times`` by the chain rule, all joints in one
    array operation per order; with ``fk`` the tool is measured as verification measures it:
    divided differences of forward kinematics of the joints as written, on the uniform part of
    the grid (near-equal times would make third differences cancel to noise); each window's
    value counts at every one of its samples. ``state``: ``prof(times)`` when the caller has it.
    """
    s, sd, sdd, sddd = prof(times) if state is None else state
    v, a, j = _peaks(spline_q, s, sd, sdd, sddd)
    n = len(joint_limits)
    use = np.empty((3 * n, len(times)))
    for order, val, limits in ((1, v, [lim.velocity for lim in joint_limits]),
                               (2, a, [lim.acceleration for lim in joint_limits]),
                               (3, j, [lim.jerk for lim in joint_limits])):
        use[order - 1::3] = ((np.abs(val[:, :n]) / np.array(limits, dtype=float)) ** (1.0 / order)).T
    out = [Checked(times, s, use, tuple(f"{names[k]} {kind}" for k in range(n)
                                        for kind in ("velocity", "acceleration", "jerk")))]
    if fk is not None:
        t_u = sample_times(prof.duration, period, CHECK_DENSITY)
        s_u = _at(t_u, times, s)
        if s_u is None:
            s_u = prof(t_u)[0]
        diff = np.asarray(fk(spline_q(s_u)), dtype=float)
        cols, kinds = [], []
        for order, limit, kind in ((1, cart.velocity, "velocity"), (2, cart.acceleration, "acceleration"),
                                   (3, cart.jerk, "jerk")):
            if len(t_u) > order:
                diff = next_difference(t_u, diff, order)  # divided_differences, one order at a time
                dd = (_row_norms(diff) / limit) ** (1.0 / order)
                r = np.zeros(len(t_u))
                for o in range(order + 1):
                    r[o:len(r) - order + o] = np.maximum(r[o:len(r) - order + o], dd)
                cols.append(r)
                kinds.append(f"tool {kind}")
        out.append(Checked(t_u, s_u, np.array(cols).reshape(len(cols), len(t_u)), tuple(kinds)))
    elif spline_x is not None:
        xv, xa, xj = _peaks(spline_x, s, sd, sdd, sddd)
        cols = [(_row_norms(val) / limit) ** (1.0 / order)
                for val, limit, order in ((xv, cart.velocity, 1), (xa, cart.acceleration, 2),
                                          (xj, cart.jerk, 3))]
        out.append(Checked(times, s, np.array(cols), ("tool velocity", "tool acceleration", "tool jerk")))
    return out


def _row_norms(x: np.ndarray) -> np.ndarray:
    """``np.linalg.norm(x, axis=1)`` of a float array, computed as it computes it (the square
    root of the sum of squares along the row), without its argument handling on every call."""
    return np.sqrt(np.add.reduce(x * x, axis=1))


def _at(t: np.ndarray, times: np.ndarray, values: np.ndarray) -> np.ndarray | None:
    """``values`` (given at the sorted ``times``) at ``t``, if every ``t`` is one of ``times``, else None.

    A profile is evaluated time by time, so a value looked up is the value evaluated again.
    """
    if not len(times):
        return None
    i = np.minimum(np.searchsorted(times, t), len(times) - 1)
    return values[i] if np.array_equal(times[i], t) else None


def _ratio(spline_q: CubicSpline, joint_limits: Sequence[JointLimits],
           spline_x: CubicSpline | None, cart: CartesianLimits, prof: Profile1D,
           times: np.ndarray, names: Sequence[str], fk=None, period: float = 0.01,
           state: ProfileState | None = None) -> tuple[float, str]:
    """The largest ``(value / limit) ** (1 / order)`` over joints and tool, and what it is."""
    best, what = 0.0, "cartesian"
    for group in _usage(spline_q, joint_limits, spline_x, cart, prof, times, names, fk, period, state):
        if not len(group.times):
            continue
        for name, r in zip(group.names, group.use.max(axis=1).tolist()):
            if r > best:  # the first limit at the peak names it
                best, what = r, name
    return best, what


def divided_differences(t: np.ndarray, x: np.ndarray, order: int) -> np.ndarray:
    """``order! * x[t_i..t_{i+order}]`` for every window (rows of ``x`` are vectors).

    By the Peano kernel theorem each is a weighted mean of the ``order``-th
    derivative over its window, so its norm never exceeds the true peak.
    """
    d = np.asarray(x, dtype=float)
    for k in range(1, order + 1):
        d = next_difference(t, d, k)
    return d


def next_difference(t: np.ndarray, d: np.ndarray, k: int) -> np.ndarray:
    """The ``k``-th divided differences (times ``k!``) from the ``k - 1``-th ones, ``d``."""
    return (d[1:] - d[:-1]) / (t[k:] - t[:-k])[:, None] * k


def sample_times(duration: float, period: float, density: int = 1) -> np.ndarray:
    """0, period, 2 period, ... below ``duration``, then ``duration`` itself (density: finer grid)."""
    step = period / density
    n = int(np.floor(duration / step + 1e-9))
    t = np.arange(n + 1) * step
    if duration - t[-1] > 1e-9 * max(1.0, duration):
        t = np.append(t, duration)
    else:
        t[-1] = duration
    return t


def thin(s: np.ndarray, spacing: float) -> np.ndarray:
    """Indices of samples at least ``spacing`` apart along ``s``, first and last always kept."""
    if len(s) <= 2 or spacing <= 0:
        return np.arange(len(s))
    out = [0]
    for i in range(1, len(s) - 1):
        if s[i] - s[out[-1]] >= spacing and s[-1] - s[i] >= 0.5 * spacing:
            out.append(i)
    out.append(len(s) - 1)
    return np.array(out)


def _check_points(prof: Profile1D, knots: np.ndarray, period: float) -> tuple[np.ndarray, ProfileState]:
    """A grid four times finer than the output, plus the moments each spline knot is passed;
    and the profile's state at those times.

    The joint jerk is piecewise smooth between knots (the spline's third
    derivative is constant on each interval), so its peaks sit at knot
    crossings or inside the grid; both sides of every crossing are checked.
    The knots are placed in time on a grid 16 times finer than the output;
    the check times that lie on it take their state from that evaluation
    (the profile is evaluated time by time, so the values are the same).
    """
    grid = sample_times(prof.duration, period, CHECK_DENSITY)
    fine = sample_times(prof.duration, period, 16)
    at_fine = prof(fine)
    sf = at_fine[0]
    tk = np.interp(knots, sf, fine)
    eps = 1e-7 * max(prof.duration, 1e-9)
    times = np.unique(np.concatenate([grid, tk, np.clip(tk - eps, 0.0, None),
                                      np.clip(tk + eps, None, prof.duration)]))
    i = np.minimum(np.searchsorted(fine, times), len(fine) - 1)
    on = fine[i] == times
    state = tuple(v[i] for v in at_fine)
    if not on.all():
        rest = prof(times[~on])
        for v, w in zip(state, rest):
            v[~on] = w
    return times, state


#: relative slack on "limit met" (rounding of divided differences; verification allows the same)
RTOL = 1e-7
def _fit(length: float, caps: tuple[float, float, float], ratio,
         max_rounds: int = 6) -> tuple[Profile1D, str]:
    """A rest-to-rest profile over ``length`` within every limit ``ratio`` checks; what bound it.

    The uniform slow-down: one profile, its limits scaled by the worst ratio
    found (exact in one round up to the margin).
    """
    v, a, j = caps
    scale, binding = 1.0, "cartesian"
    prof = rest_to_rest(length, v, a, j)
    for _ in range(max_rounds):
        r, what = ratio(prof)
        if r <= 1.0 + RTOL:  # a limit met exactly (a straight move at full jerk) is met
            break
        scale *= r / MARGIN
        binding = what
        prof = rest_to_rest(length, v / scale, a / scale ** 2, j / scale ** 3)
    else:  # pragma: no cover - one rescale suffices in exact arithmetic
        raise RuntimeError("time scaling did not converge")
    return prof, binding


def _tool_rate(s: np.ndarray, tool: np.ndarray | None) -> float:
    """The most tool path per unit of the path parameter between samples (1 without a tool)."""
    if tool is None:
        return 1.0
    ds = np.diff(s)
    dx = np.linalg.norm(np.diff(np.asarray(tool, dtype=float), axis=0), axis=1)
    return float(np.max(dx / np.maximum(ds, 1e-300))) if len(ds) else 1.0


def _joint_line_limits(s: np.ndarray, q: np.ndarray, tool: np.ndarray | None, fk,
                       joint_limits: Sequence[JointLimits],
                       caps: tuple[float, float, float]) -> tuple[float, float, float] | None:
    """The arc length's exact limits on a straight line in joint space with no moving tool, else None.

    Along ``q(s) = q0 + k s`` each joint's velocity, acceleration and jerk are
    ``|k|`` times the arc length's, so the time-optimal move is the 1-D
    profile with ``min(V / |k|)``, ``min(A / |k|)``, ``min(J / |k|)`` (each may
    come from another joint) and the path's own caps.
    """
    if fk is not None:
        return None
    if tool is not None and float(np.ptp(np.asarray(tool, dtype=float), axis=0).max(initial=0.0)) > 1e-12:
        return None
    span = float(s[-1] - s[0])
    u = (s - s[0]) / span
    line = q[0] + np.outer(u, q[-1] - q[0])
    if float(np.abs(q - line).max()) > 1e-9 * (1.0 + float(np.abs(q).max())):
        return None
    k = np.abs(q[-1] - q[0]) / span
    out = list(caps)
    for kc, lim in zip(k.tolist(), joint_limits):
        if kc > 0:
            out = [min(out[0], lim.velocity / kc), min(out[1], lim.acceleration / kc),
                   min(out[2], lim.jerk / kc)]
    return out[0], out[1], out[2]


def _under_speed_limit(spline_q: CubicSpline, joint_limits: Sequence[JointLimits],
                       spline_x: CubicSpline | None, cart: CartesianLimits, fk, length: float,
                       knots: np.ndarray, names: Sequence[str], period: float):
    """A chain of ruckig profiles under the path's local speed limit (:mod:`.speed`), or None."""
    from . import speed as S

    d = S.derivatives(spline_q, length, fk, spline_x)
    cap = np.minimum(S.speed_cap(d, joint_limits, cart), 1e6)  # finite where nothing binds
    alim = np.array([lim.acceleration for lim in joint_limits])
    target = S.topp_speed(d.g, (S.TARGET_SHARE * cap) ** 2, d.q1, d.q2, alim, d.x1, d.x2,
                          cart.acceleration, coasting=True)

    def usage(prof):
        times, state = _check_points(prof, knots, period)
        groups = [g for g in _usage(spline_q, joint_limits, spline_x, cart, prof, times, names, fk,
                                    period, state) if len(g.names)]
        return (np.concatenate([g.use.max(axis=0) for g in groups]),
                np.concatenate([g.s for g in groups]))

    return S.chain_under_target(d, target, joint_limits, cart, usage)


def follow(s: np.ndarray, q: np.ndarray, joint_limits: Sequence[JointLimits],
           cartesian: CartesianLimits, *, tool: np.ndarray | None = None,
           joint_names: Sequence[str] | None = None, period: float = 0.01,
           knot_spacing: float = KNOT_SPACING, max_rounds: int = 6, relax: bool = True,
           fk: Callable[[np.ndarray], np.ndarray] | None = None) -> Motion:
    """Time a path given as IK samples: arc lengths ``s`` (N, from 0), joints ``q`` (N x n).

    ``tool``: the Cartesian tool point at the samples (N x 3), checked against
    the Cartesian limits (the arc length should be its arc length). The
    spline's knots are the samples thinned to ``knot_spacing`` (ends kept).
    ``fk``: the tool point of joint rows (M x n -> M x 3); when given, the
    Cartesian limits are checked on it -- exactly what verification measures --
    instead of on a spline through ``tool``.
    ``relax``: when the uniform slow-down binds, also time the path under its
    local speed limit (:func:`_under_speed_limit`) and keep the faster.
    Raises :class:`PositionLimitError` if a joint sample is out of range.
    """
    s = np.asarray(s, dtype=float)
    q = np.asarray(q, dtype=float).reshape(len(s), -1)
    names = list(joint_names or (f"q{i}" for i in range(q.shape[1])))
    for k, lim in enumerate(joint_limits):
        lo, hi = lim.position
        bad = np.nonzero((q[:, k] < lo - 1e-12) | (q[:, k] > hi + 1e-12))[0]
        if len(bad):
            i = int(bad[0])
            raise PositionLimitError(names[k], float(q[i, k]), lo, hi, float(s[i]))
    length = float(s[-1] - s[0]) if len(s) > 1 else 0.0
    if length <= 0.0:
        prof = rest_to_rest(0.0, cartesian.velocity, cartesian.acceleration, cartesian.jerk)
        t = np.array([0.0])
        z = np.zeros((1, q.shape[1]))
        x = np.asarray(tool, dtype=float)[:1] if tool is not None else np.zeros((1, 0))
        return Motion(t, q[:1].copy(), z, z.copy(), x, prof, 1.0, "none", 0.0)
    s = s - s[0]
    keep = thin(s, knot_spacing)
    spline_q = CubicSpline.fit(s[keep], q[keep])
    spline_x = (CubicSpline.fit(s[keep], np.asarray(tool, dtype=float)[keep])
                if tool is not None else None)
    v, a, j = cartesian.velocity, cartesian.acceleration, cartesian.jerk
    # where the path parameter runs ahead of the tool (wrist roll counted as length), the
    # Cartesian limits allow the parameter more; the joints' own limits are checked anyway
    rate = _tool_rate(s, tool)
    caps = (v, a, j) if rate >= 1.0 else (v / max(rate, 1e-3), a / max(rate, 1e-3), j / max(rate, 1e-3))

    def ratio(p) -> tuple[float, str]:
        times, state = _check_points(p, s[keep], period)
        return _ratio(spline_q, joint_limits, spline_x, cartesian, p, times, names, fk, period, state)

    prof, binding = _fit(length, caps, ratio, max_rounds)
    line = _joint_line_limits(s, q, tool, fk, joint_limits, caps) if binding != "cartesian" else None
    if line is not None:  # the exact optimum of a straight joint-space move
        exact = rest_to_rest(length, *line)
        if exact.duration < prof.duration and ratio(exact)[0] <= 1.0 + RTOL:
            prof = exact
    elif relax and binding != "cartesian":
        chained = _under_speed_limit(spline_q, joint_limits, spline_x, cartesian, fk, length,
                                     s[keep], names, period)
        if chained is not None and chained.duration < prof.duration * (1 - 1e-9):
            prof = chained
    scale = prof.duration / rest_to_rest(length, *caps).duration
    times = sample_times(prof.duration, period)
    ss, sd, sdd, sddd = prof(times)
    pos = spline_q(ss)
    vel, acc, _ = _peaks(spline_q, ss, sd, sdd, sddd)
    # ends are exact (rest at the IK samples)
    pos[0], pos[-1] = q[0], q[-1]
    vel[0] = vel[-1] = 0.0
    acc[0] = acc[-1] = 0.0
    x = spline_x(ss) if spline_x is not None else np.zeros((len(times), 0))
    return Motion(times, pos, vel, acc, x, prof, scale, binding, length)


def lower_bound(length: float, cartesian: CartesianLimits, q_start: np.ndarray, q_end: np.ndarray,
                joint_limits: Sequence[JointLimits]) -> float:
    """The time no profile of :func:`follow` can beat: 1-D optimal over the arc length, and per joint.

    :func:`follow` keeps the arc length's own speed, acceleration and jerk
    within the Cartesian limits, so it never covers ``length`` faster than the
    time-optimal 1-D profile; each joint must get from its start to its end
    value within its own limits. For *any* trajectory this is a lower bound
    only on a straight move (a curved one may turn its acceleration sideways
    instead of ramping it down): :mod:`.bounds` has the bounds that hold for
    every trajectory.
    """
    t = rest_to_rest(length, cartesian.velocity, cartesian.acceleration, cartesian.jerk).duration
    for k, lim in enumerate(joint_limits):
        d = abs(float(q_end[k]) - float(q_start[k]))
        t = max(t, rest_to_rest(d, lim.velocity, lim.acceleration, lim.jerk).duration)
    return t
