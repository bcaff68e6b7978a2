"""Speed along a path: the local speed limit, a time-optimal speed target, ruckig profiles under it.

Slowing a whole path down uniformly for its worst point (one tight bend, one
joint near its speed limit) wastes the rest of it. Instead:

1. **speed limit** ``cap(s)``: at each arc length the fastest the path may be
   passed at constant speed -- the least of ``v / |d1|``, ``sqrt(a / |d2|)``
   and ``cbrt(j / |d3|)`` over every joint and the tool (``d1..d3``: the first
   three derivatives along the arc length, from the joints' spline and the
   forward kinematics of it);
2. **target** ``V(s)``: the time-optimal speed under that limit with the
   acceleration limits of joints and tool at each point (the phase-plane
   forward/backward pass, no jerk);
3. **knots** at the target's alternating minima and maxima (swings of at least
   :data:`SWING`): there the acceleration is zero in any smooth profile, so a
   chain of rest-to-rest-like ruckig profiles (one DoF, from one speed to the
   next, acceleration 0 at both ends) can pass them exactly;
4. **one ruckig profile per stretch** between knots (``profile.moving``) with
   its own speed, acceleration and jerk limits; every limit is re-checked on
   the follower's grid, and a stretch that breaks one is slowed down towards
   the factor it broke it by (velocity r, acceleration r^2, jerk r^3 -- the
   same exact uniform rescaling as for a whole path, only local; a part
   :data:`STEP` of it per round, since slowing one stretch also eases its
   neighbours), with its knot speeds, until all hold.

No intermediate waypoints are ever given to ruckig: each stretch is its own
single-DoF calculation with a target state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from .profile import Chain, ProfileError, moving
from .spline import CubicSpline
from .types import CartesianLimits, JointLimits

#: grid of the speed limit and the target (m), and its most points (long joint-space moves)
GRID = 0.001
MAX_POINTS = 800
#: fraction of the speed limit the target aims at (room for the ramps' tangential terms)
TARGET_SHARE = 0.97
#: least rise and fall (ratio) of the target between two knots
SWING = 1.05
#: how much of its excess a stretch gives back per round (1: all at once; less overshoots less)
STEP = 0.7
#: rounds of local slow-downs before giving up
ROUNDS = 40
#: how often a stretch may get gentler ramps alone before it is slowed down (the ramps' share of
#: a violation shrinks with them: measured on the hand's figure-eight, unbounded tries took 48
#: rounds against 22 and were slower; 4 tries: 11.95 s of motion against 11.99)
RAMP_TRIES = 4
#: the ways of slowing an offending stretch (chain_under_target)
MODES = ("ramps", "halves", "whole")
#: a stretch ramps at a point where its acceleration or jerk is above this share of its own limit
RAMPING = 0.05
#: what a stretch may use of a limit after a slow-down (sampling between check points)
USE = 0.997
#: knots closer than this many grid steps are merged
MIN_KNOT_GAP = 4


@dataclass(frozen=True)
class PathDerivatives:
    """First three derivatives along the arc length on a grid ``g``: joints (|.|) and tool (vectors)."""

    g: np.ndarray
    q1: np.ndarray
    q2: np.ndarray
    q3: np.ndarray  # |third derivative|, the larger of both sides at spline knots
    x1: np.ndarray | None
    x2: np.ndarray | None
    x3: np.ndarray | None


def derivatives(spline_q: CubicSpline, length: float, fk: Callable | None,
                spline_x: CubicSpline | None, grid: float = GRID) -> PathDerivatives:
    """Joint derivatives from the spline; tool ones by central differences of ``fk`` (or ``spline_x``).

    The grid has :data:`GRID` spacing, at least 101 and at most :data:`MAX_POINTS` points.
    """
    n = min(MAX_POINTS, max(101, int(math.ceil(length / grid)) + 1))
    g = np.linspace(0.0, length, n)
    q1, q2 = spline_q.derivatives(g, 1, 2)
    eps = 1e-9 * max(length, 1e-9)
    q3 = np.maximum.reduce([np.abs(spline_q(g, 3)), np.abs(spline_q(np.minimum(g + eps, length), 3)),
                            np.abs(spline_q(np.maximum(g - eps, 0.0), 3))])
    x1 = x2 = x3 = None
    if fk is not None:
        h = g[1] - g[0]
        ext = np.concatenate([g[0] - h * np.arange(3, 0, -1), g, g[-1] + h * np.arange(1, 4)])
        q = spline_q(np.clip(ext, 0.0, length))
        # continue the path straight past its ends (the spline is clamped there)
        q[:3] += np.outer(ext[:3], spline_q(g[:1], 1)[0])
        q[-3:] += np.outer(ext[-3:] - length, spline_q(g[-1:], 1)[0])
        x = np.asarray(fk(q), dtype=float)
        x1 = (x[4:-2] - x[2:-4]) / (2 * h)
        x2 = (x[4:-2] - 2 * x[3:-3] + x[2:-4]) / h ** 2
        x3 = (x[5:-1] - 2 * x[4:-2] + 2 * x[2:-4] - x[1:-5]) / (2 * h ** 3)
    elif spline_x is not None:
        x1, x2, x3 = spline_x.derivatives(g, 1, 2, 3)
    return PathDerivatives(g, q1, q2, q3, x1, x2, x3)


def speed_cap(d: PathDerivatives, joint_limits: Sequence[JointLimits], cart: CartesianLimits) -> np.ndarray:
    """The fastest constant speed at each grid point that keeps every joint and the tool in limits."""
    caps = []
    with np.errstate(divide="ignore"):
        for c, lim in enumerate(joint_limits):
            caps += [lim.velocity / np.abs(d.q1[:, c]), np.sqrt(lim.acceleration / np.abs(d.q2[:, c])),
                     np.cbrt(lim.jerk / d.q3[:, c])]
        if d.x1 is not None:
            n1, n2, n3 = (np.linalg.norm(x, axis=1) for x in (d.x1, d.x2, d.x3))
            caps += [cart.velocity / n1, np.sqrt(cart.acceleration / n2), np.cbrt(cart.jerk / n3)]
    return np.minimum.reduce(caps)


def _quadratic_interval(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where ``A x^2 + B x + C <= 0`` (A >= 0): (lo, hi), empty as lo > hi."""
    disc = B * B - 4 * A * C
    r = np.sqrt(np.maximum(disc, 0.0))
    flat = A < 1e-12  # e.g. the tool does not move with s: only the constant term matters
    Ad = np.where(flat, 1.0, A)
    lo, hi = (-B - r) / (2 * Ad), (-B + r) / (2 * Ad)
    bad = np.where(flat, C > 0, disc < 0)
    lo = np.where(bad, np.inf, np.where(flat, -np.inf, lo))
    hi = np.where(bad, -np.inf, np.where(flat, np.inf, hi))
    return lo, hi


def accel_intervals(q1: np.ndarray, q2: np.ndarray, alim: np.ndarray, x1: np.ndarray | None,
                    x2: np.ndarray | None, amax: float, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Feasible s'' (lo, hi) at every row given s'^2 = u (rows: grid points).

    Joints: |q' s'' + q'' u| <= a_j each; tool: |x' s'' + x'' u| <= a (Euclidean),
    a quadratic in s''. An empty interval has lo > hi.
    """
    u = np.asarray(u, dtype=float)
    lo = np.full(len(u), -np.inf)
    hi = np.full(len(u), np.inf)
    for j in range(q1.shape[1]):
        a, b, lim = q1[:, j], q2[:, j] * u, alim[j]
        small = np.abs(a) < 1e-12
        with np.errstate(divide="ignore", invalid="ignore"):
            x1_, x2_ = (-lim - b) / a, (lim - b) / a
        lo = np.where(small, np.where(np.abs(b) > lim, np.inf, lo), np.maximum(lo, np.minimum(x1_, x2_)))
        hi = np.where(small, np.where(np.abs(b) > lim, -np.inf, hi), np.minimum(hi, np.maximum(x1_, x2_)))
    if x1 is not None:
        w = x2 * u[:, None]
        l2, h2 = _quadratic_interval(np.sum(x1 * x1, axis=1), 2 * np.sum(x1 * w, axis=1),
                                     np.sum(w * w, axis=1) - amax ** 2)
        lo, hi = np.maximum(lo, l2), np.minimum(hi, h2)
    return lo, hi


def max_speed_squared(q1: np.ndarray, q2: np.ndarray, alim: np.ndarray, x1: np.ndarray | None,
                      x2: np.ndarray | None, amax: float, umax: np.ndarray) -> np.ndarray:
    """The largest u <= umax at each point at which some s'' is feasible (bisection, all at once).

    The feasible set of u is an interval from 0: scaling time scales every term down.
    """
    top = np.minimum(umax, 1e6)
    lo_, hi_ = accel_intervals(q1, q2, alim, x1, x2, amax, top)
    low, high = np.zeros(len(top)), top.copy()
    for _ in range(50):
        mid = 0.5 * (low + high)
        a, b = accel_intervals(q1, q2, alim, x1, x2, amax, mid)
        feas = a <= b
        low = np.where(feas, mid, low)
        high = np.where(feas, high, mid)
    return np.where(lo_ <= hi_, top, low)


class _PointIntervals:
    """``accel_intervals`` at one grid point and one u, in plain floats (the passes call it n times):
    its upper end for the forward pass, its lower end for the backward one."""

    def __init__(self, q1, q2, alim, x1, x2, amax):
        self.q1, self.q2, self.alim = q1.tolist(), q2.tolist(), [float(a) for a in alim]
        self.tool = None
        if x1 is not None:
            self.tool = (np.sum(x1 * x1, axis=1).tolist(), (2 * np.sum(x1 * x2, axis=1)).tolist(),
                         np.sum(x2 * x2, axis=1).tolist())
        self.a2 = float(amax) ** 2

    def bound(self, k: int, u: float, side: int) -> float:
        """The most (``side`` = +1) or least (-1) s'' at grid point ``k`` with s'^2 = ``u``; -inf
        (most) or +inf (least) when none is feasible. The forward pass needs only the most, the
        backward only the least: one side is half the work of both."""
        best = math.inf * side
        for a, b0, lim in zip(self.q1[k], self.q2[k], self.alim):
            b = b0 * u
            if abs(a) < 1e-12:
                if abs(b) > lim:
                    return -math.inf * side
                continue
            p, q = (-lim - b) / a, (lim - b) / a
            if p > q:
                p, q = q, p
            best = min(best, q) if side > 0 else max(best, p)
        if self.tool is not None:
            A, B, C = self.tool[0][k], self.tool[1][k] * u, self.tool[2][k] * u * u - self.a2
            if A < 1e-12:
                if C > 0:
                    return -math.inf * side
            else:
                disc = B * B - 4 * A * C
                if disc < 0:
                    return -math.inf * side
                root = (-B + side * math.sqrt(disc)) / (2 * A)
                best = min(best, root) if side > 0 else max(best, root)
        return best


def topp_speed(g: np.ndarray, umax: np.ndarray, q1: np.ndarray, q2: np.ndarray, alim: np.ndarray,
               x1: np.ndarray | None, x2: np.ndarray | None, amax: float,
               coasting: bool = False) -> np.ndarray:
    """Time-optimal speed along ``g`` from rest to rest under the cap ``sqrt(umax)`` and the
    acceleration limits (no jerk): the forward and backward passes on the phase plane (s, s'^2).

    ``coasting``: the caller promises that ``s'' = 0`` is feasible at ``umax``
    everywhere (it is under :func:`speed_cap`, which includes each
    ``sqrt(a / |d2|)``), so the largest feasible ``u`` need not be searched.
    """
    n = len(g)
    if not coasting:
        umax = max_speed_squared(q1, q2, alim, x1, x2, amax, umax)
    at = _PointIntervals(q1, q2, alim, x1, x2, amax)
    du = np.diff(g).tolist()
    cap = umax.tolist()
    fwd = [0.0] * n
    for k in range(n - 1):
        hi = at.bound(k, fwd[k], +1)
        fwd[k + 1] = min(cap[k + 1], max(0.0, fwd[k] + 2 * du[k] * max(hi, 0.0)))
    bwd = [0.0] * n
    for k in range(n - 1, 0, -1):
        lo = at.bound(k, bwd[k], -1)
        bwd[k - 1] = min(cap[k - 1], max(0.0, bwd[k] + 2 * du[k - 1] * max(-lo, 0.0)))
    return np.sqrt(np.maximum(np.minimum(fwd, bwd), 0.0))


def zigzag(v: np.ndarray, swing: float = SWING, gap: int = MIN_KNOT_GAP) -> list[int]:
    """Indices of the alternating maxima and minima of ``v`` that rise or fall by ``swing`` (ends included)."""
    n = len(v)
    ext, cur, up = [0], 0, True
    for i in range(1, n):
        if up:
            if v[i] >= v[cur]:
                cur = i
            elif v[i] * swing < v[cur]:
                ext.append(cur)
                up, cur = False, i
        else:
            if v[i] <= v[cur]:
                cur = i
            elif v[i] > v[cur] * swing:
                ext.append(cur)
                up, cur = True, i
    ext.append(n - 1)
    out = [ext[0]]
    for e in ext[1:-1]:
        if e - out[-1] >= gap and n - 1 - e >= gap:
            out.append(e)
    out.append(n - 1)
    return out


def change_distance(v1: float, v2: float, acc: float, jerk: float) -> float:
    """Arc length a time-optimal speed change v1 -> v2 needs (acceleration 0 at both ends)."""
    dv = abs(v2 - v1)
    t = dv / acc + acc / jerk if dv >= acc * acc / jerk else 2.0 * math.sqrt(dv / jerk)
    return 0.5 * (v1 + v2) * t


def _reachable(v_from: float, v_to: float, length: float, acc: float, jerk: float) -> float:
    """The speed nearest ``v_to`` (between the two) that a change from ``v_from`` reaches in ``length``."""
    if change_distance(v_from, v_to, acc, jerk) <= length:
        return v_to
    lo, hi = v_from, v_to
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if change_distance(v_from, mid, acc, jerk) <= length:
            lo = mid
        else:
            hi = mid
    return lo


def feasible_knots(w: Sequence[float], lengths: Sequence[float], acc: Sequence[float],
                   jerk: Sequence[float]) -> list[float]:
    """Knot speeds lowered until every stretch can make its speed change (forward, then backward)."""
    w = list(w)
    for i, length in enumerate(lengths):
        if w[i + 1] > w[i]:
            w[i + 1] = _reachable(w[i], w[i + 1], length, acc[i], jerk[i])
    for i in range(len(lengths) - 1, -1, -1):
        if w[i] > w[i + 1]:
            w[i] = _reachable(w[i + 1], w[i], lengths[i], acc[i], jerk[i])
    return w


Usage = Callable[[object], tuple[np.ndarray, np.ndarray]]


def chain_under_target(d: PathDerivatives, v: np.ndarray, joint_limits: Sequence[JointLimits],
                       cart: CartesianLimits, usage: Usage, rounds: int = ROUNDS) -> Chain | None:
    """A chain of ruckig profiles under the target ``v``, every limit checked by ``usage``.

    ``usage(profile)`` returns, at each check point, the largest
    ``(value / limit) ** (1 / order)`` over every joint and tool limit (what
    the follower checks), and the profile's arc length there (which stretch
    broke a limit). Returns ``None`` if the slow-downs do not converge.

    Three ways of slowing an offending stretch: the first two are both tried and
    the faster chain kept (gentler ramps alone were slower on 2 of 52 random
    KPO carries, by 3.6 and 9 %), the third only if neither converges:

    1. ``ramps``: a stretch that breaks a limit where it changes speed (its
       ramps' tangential acceleration and jerk add to the bend's own) gets
       gentler ramps alone, its speeds kept, up to :data:`RAMP_TRIES` times;
       otherwise as in 2. Measured on the overhand: SCARA 13.35 -> 13.04 s of
       motion, hand 11.02 -> 10.56 s (the gap to the bound was in curved moves
       slowed as a whole where only their ramps broke a limit);
    2. ``halves``: a stretch that breaks a limit only on the half next to its
       slower knot (a run braking into a bend) is slowed there alone;
       otherwise as in 3;
    3. ``whole``: every offending stretch is slowed as a whole (which always
       gets there: measured on the granny for the hand, the second way alone
       left a carry to the uniform profile, 9 s slower).
    """
    found = [c for c in (_chain(d, v, joint_limits, cart, usage, rounds, "ramps") if RAMP_TRIES else None,
                         _chain(d, v, joint_limits, cart, usage, rounds, "halves")) if c is not None]
    if not found:
        return _chain(d, v, joint_limits, cart, usage, rounds, "whole")
    return min(found, key=lambda c: c.duration)  # (the first, ramps, on a tie)


def _stretch_limits(d: PathDerivatives, a: int, b: int, joint_limits: Sequence[JointLimits],
                    cart: CartesianLimits, tool: np.ndarray | None) -> tuple[float, float]:
    """The arc length's own acceleration and jerk limits on grid points ``a..b``: what keeps
    each joint (and the tool) in at the stretch's steepest point."""
    qs = np.abs(d.q1[a:b + 1]).max(axis=0)
    ta = [cart.acceleration / max(float(tool[a:b + 1].max()), 1e-12)] if tool is not None else []
    tj = [cart.jerk / max(float(tool[a:b + 1].max()), 1e-12)] if tool is not None else []
    return (min(ta + [lim.acceleration / max(float(qs[c]), 1e-12) for c, lim in enumerate(joint_limits)]),
            min(tj + [lim.jerk / max(float(qs[c]), 1e-12) for c, lim in enumerate(joint_limits)]))


def _chain(d: PathDerivatives, v: np.ndarray, joint_limits: Sequence[JointLimits],
           cart: CartesianLimits, usage: Usage, rounds: int, mode: str) -> Chain | None:
    assert mode in MODES, mode
    ki = zigzag(v)
    sk = d.g[ki]
    lengths = np.diff(sk).tolist()
    nseg = len(lengths)
    w = [float(v[i]) for i in ki]
    w[0] = w[-1] = 0.0
    speed = [float(v[a:b + 1].max()) for a, b in zip(ki, ki[1:])]
    tool = np.linalg.norm(d.x1, axis=1) if d.x1 is not None else None
    acc, jerk = (list(x) for x in zip(*(_stretch_limits(d, a, b, joint_limits, cart, tool)
                                       for a, b in zip(ki, ki[1:]))))
    eased = [0] * nseg  # how often each stretch got gentler ramps alone
    for _ in range(rounds):
        w = feasible_knots(w, lengths, acc, jerk)
        speed = [max(speed[i], w[i], w[i + 1]) for i in range(nseg)]
        try:
            chain = Chain(tuple(moving(lengths[i], speed[i], acc[i], jerk[i], w[i], w[i + 1])
                                for i in range(nseg)))
        except ProfileError:  # a stretch cannot change speed that much: slow its knots
            w = [x * 0.9 for x in w]
            continue
        ratio, s_at = usage(chain)
        if float(ratio.max()) <= USE + 0.002:
            return chain
        seg = np.clip(np.searchsorted(sk, s_at, side="right") - 1, 0, nseg - 1)
        over = ratio > USE + 0.002
        worst = np.zeros(nseg)
        np.maximum.at(worst, seg[over], ratio[over])
        lo = np.full(nseg, np.inf)
        hi = np.full(nseg, -np.inf)
        np.minimum.at(lo, seg[over], s_at[over])
        np.maximum.at(hi, seg[over], s_at[over])
        at = None  # the chain's arc length and its derivatives on a fine time grid, when needed
        for i in np.nonzero(worst)[0].tolist():
            ramping = False
            if mode == "ramps" and eased[i] < RAMP_TRIES:
                # a stretch that breaks a limit while it changes speed (its ramps add to the
                # bend's own acceleration and jerk) gets gentler ramps, its speeds kept
                mine = over & (seg == i)
                s_w = float(s_at[mine][np.argmax(ratio[mine])])
                if at is None:
                    at = chain(np.linspace(0.0, chain.duration, 4001))
                m = int(np.clip(np.searchsorted(at[0], s_w), 0, len(at[0]) - 1))
                ramping = abs(float(at[2][m])) > RAMPING * acc[i] or abs(float(at[3][m])) > RAMPING * jerk[i]
            r = float(worst[i]) / USE if ramping else (float(worst[i]) / USE) ** STEP
            acc[i] /= r * r
            jerk[i] /= r ** 3
            if ramping:
                eased[i] += 1
                continue
            # a stretch that breaks a limit only on the half next to its slower knot (a run
            # braking into a bend) is slowed there: gentler ramps and that knot slower; its
            # faster knot and top speed stay
            mid = 0.5 * (sk[i] + sk[i + 1])
            if mode != "whole" and w[i + 1] < w[i] and lo[i] >= mid:
                w[i + 1] /= r
            elif mode != "whole" and w[i] < w[i + 1] and hi[i] <= mid:
                w[i] /= r
            else:
                speed[i] /= r
                w[i] /= r
                w[i + 1] /= r
    return None
