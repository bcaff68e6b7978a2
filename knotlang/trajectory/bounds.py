"""Lower bounds on the time to traverse a path rest to rest, for the benchmark and the metadata.

Every bound here is a proof, not an estimate: no trajectory that starts and
ends at rest, follows the path forward and keeps the tool within its
velocity ``v``, acceleration ``a`` and jerk ``j`` (Euclidean norms) and every
joint within its limits is faster. Their maximum is the bound reported.

* **line**: the tool's displacement projected on the chord, ``e . x(t)``, is a
  1-D motion from rest to rest over the chord length whose velocity,
  acceleration and jerk are bounded by the tool's (a projection never
  lengthens a vector), so it takes at least the time-optimal 1-D profile
  (ruckig). For a straight move this is exact.
* **arc**: the tool's speed ``|x'(t)|`` is at most ``v``, and -- since
  ``x'' = int x'''`` and ``x' = int x''`` from rest -- at most
  ``W(t) = int_0^t min(a, j tau) dtau`` after the start and ``W(T - t)``
  before the end. The arc length, the integral of the speed, therefore
  cannot exceed ``D(T) = int_0^T min(v, W(t), W(T - t)) dt``; the bound is the
  ``T`` with ``D(T) = length``. On a curved path this is all jerk can be said
  to cost without more: a tool may keep its acceleration at ``a`` while
  reaching ``v`` by turning it sideways (the 1-D profile along the arc length,
  which must ramp its acceleration down first, is *not* a bound there).
* **joints**: each joint goes from its start to its end value, rest to rest,
  within its own limits: at least its 1-D time-optimal profile.
* **curved**: time-optimal path parametrisation under the velocity and
  acceleration limits of joints and tool *along this path* (centripetal
  acceleration included), without jerk: the classic forward-backward pass on
  the phase plane (s, u = s'^2) on a grid (:func:`.speed.topp_speed`; exact up
  to the grid's discretisation), with one jerk term: the speed cap that the tool's jerk
  *across* the path imposes (:func:`normal_jerk_cap`, proof there: its normal component has no
  ``s'''`` in it). Every other use of jerk can only add time.

Lengths are the tool's own (the path parameter ``s`` of a backend may add a
notional length for pure wrist roll, which no Cartesian limit applies to).
:func:`path_bound` is what "the path's jerk-limited lower bound" means in
``docs/backends.md``.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .follow import KNOT_SPACING, thin
from .profile import rest_to_rest
from .spline import CubicSpline
from .types import CartesianLimits, JointLimits

#: grid of the phase-plane pass (m)
GRID = 0.0005


def _ramp_integral(t: float, a: float, j: float) -> float:
    """``int_0^t W(x) dx`` with ``W`` the fastest speed reached from rest (acceleration ramp, then a)."""
    t1 = a / j
    if t <= t1:
        return j * t ** 3 / 6.0
    return j * t1 ** 3 / 6.0 + a * (t * t - t1 * t1) / 2.0 - a * a / (2.0 * j) * (t - t1)


def envelope_time(length: float, v: float, a: float, j: float) -> float:
    """The least ``T`` whose speed envelope ``min(v, W(t), W(T - t))`` covers ``length`` (the arc bound)."""
    if length <= 0.0:
        return 0.0
    # W reaches v at t_v
    t_v = math.sqrt(2.0 * v / j) if v <= a * a / (2.0 * j) else (v + a * a / (2.0 * j)) / a

    def covered(T: float) -> float:
        h = T / 2.0  # the envelope is symmetric about T / 2
        return 2.0 * (_ramp_integral(min(h, t_v), a, j) + v * max(0.0, h - t_v))

    lo, hi = 0.0, 1.0
    while covered(hi) < length:
        hi *= 2.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if covered(mid) < length:
            lo = mid
        else:
            hi = mid
    return hi


def tool_length(tool: np.ndarray) -> float:
    """Length of the polyline through the tool points (m)."""
    x = np.asarray(tool, dtype=float)
    return float(np.sum(np.linalg.norm(np.diff(x, axis=0), axis=1))) if len(x) > 1 else 0.0


def simple_bounds(q: np.ndarray, joint_limits: Sequence[JointLimits], tool: np.ndarray | None,
                  cart: CartesianLimits) -> dict[str, float]:
    """The line, arc and joint bounds (cheap: every program's metadata carries them), seconds."""
    out = {"line": 0.0, "arc": 0.0}
    if tool is not None and len(tool) > 1:
        x = np.asarray(tool, dtype=float)
        chord = float(np.linalg.norm(x[-1] - x[0]))
        out["line"] = rest_to_rest(chord, cart.velocity, cart.acceleration, cart.jerk).duration
        out["arc"] = envelope_time(tool_length(x), cart.velocity, cart.acceleration, cart.jerk)
    q = np.asarray(q, dtype=float)
    out["joints"] = max((rest_to_rest(abs(float(q[-1, k] - q[0, k])), lim.velocity, lim.acceleration,
                                      lim.jerk).duration for k, lim in enumerate(joint_limits)),
                        default=0.0)
    out["bound"] = max(out.values())
    return out


def normal_jerk_cap(x1: np.ndarray, x2: np.ndarray, x3: np.ndarray, cart: CartesianLimits) -> np.ndarray:
    """The most path speed ``s'`` at each point that the tool's jerk *across* the path allows.

    With ``x1, x2, x3`` the tool's first three derivatives along the path parameter, the tool's
    acceleration is ``x1 s'' + x2 s'^2`` and its jerk ``x1 s''' + 3 x2 s' s'' + x3 s'^3``. For a
    unit vector ``n`` square to ``x1`` the jerk's component ``n . jerk = 3 (n . x2) s' s'' +
    (n . x3) s'^3`` has no ``s'''`` in it, and is at most the jerk's norm, ``j``. The
    acceleration's component along ``t = x1 / |x1|`` gives ``|s''| <= (a + |t . x2| s'^2) / |x1|``.
    So every trajectory along the path has, at every point (``s' >= 0``),
    ``c3 s'^3 - c1 s' - j <= 0`` with ``c3 = |n . x3| - 3 |n . x2| |t . x2| / |x1|`` and
    ``c1 = 3 |n . x2| a / |x1|``; when ``c3 > 0`` the cubic is ``-j`` at 0 and has one positive
    root, beyond which it is positive: ``s'`` is at most that root. Any such ``n`` gives a valid
    cap; two are taken (the least cap is kept): the parts of ``x3`` and of ``x2`` square to
    ``x1``. It binds where the curvature changes fast on a nearly straight path (a line running
    into a tight bend: turning the acceleration sideways takes jerk), not on a circle (there
    ``n . x3 = 0``).
    """
    n1 = np.linalg.norm(x1, axis=1)
    inv = 1.0 / np.maximum(n1, 1e-300)
    t = x1 * inv[:, None]
    tx2 = np.abs(np.sum(t * x2, axis=1))
    cap = np.full(len(x1), np.inf)
    for w in (x3, x2):
        perp = w - np.sum(w * t, axis=1)[:, None] * t
        norm = np.linalg.norm(perp, axis=1)
        ok = (norm > 1e-9 * (1.0 + np.linalg.norm(w, axis=1))) & (n1 > 0)
        n = perp / np.where(ok, norm, 1.0)[:, None]
        nx2 = np.abs(np.sum(n * x2, axis=1))
        c3 = np.abs(np.sum(n * x3, axis=1)) - 3.0 * nx2 * tx2 * inv
        c1 = 3.0 * nx2 * cart.acceleration * inv
        use = ok & (c3 > 0)
        cap = np.minimum(cap, np.where(use, _cubic_root(np.where(use, c3, 1.0), c1, cart.jerk), np.inf))
    return cap


def _cubic_root(c3: np.ndarray, c1: np.ndarray, j: float) -> np.ndarray:
    """The positive root of ``c3 x^3 - c1 x - j`` (``c3 > 0``, ``c1 >= 0``, ``j > 0``), by bisection,
    rounded up (a cap from it stays a valid cap)."""
    lo = np.zeros_like(c3)
    hi = np.cbrt(j / c3) + np.sqrt(c1 / c3) + 1e-12  # there the cubic is >= 0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        neg = (c3 * mid * mid - c1) * mid - j < 0
        lo, hi = np.where(neg, mid, lo), np.where(neg, hi, mid)
    return hi


def curved_bound(s: np.ndarray, q: np.ndarray, joint_limits: Sequence[JointLimits],
                 tool: np.ndarray | None, cart: CartesianLimits, grid: float = GRID,
                 jerk: bool = True, fk=None) -> float:
    """Time-optimal traversal of the path under the acceleration limits and the tool's
    normal-jerk speed cap (:func:`normal_jerk_cap`; ``jerk=False``: acceleration alone), rest to rest.

    The jerk cap needs third derivatives of the path, which depend on how the path is
    represented more than the second do: the spline through the tool points and the forward
    kinematics ``fk`` of the joints' spline (what is followed and verified) differ by a few
    per cent there. With ``fk`` the larger of both caps is used -- a valid cap for either."""
    from .speed import topp_speed

    s = np.asarray(s, dtype=float) - float(s[0])
    length = float(s[-1])
    if length <= 0:
        return 0.0
    keep = thin(s, KNOT_SPACING)
    sq = CubicSpline.fit(s[keep], np.asarray(q, dtype=float)[keep])
    sx = CubicSpline.fit(s[keep], np.asarray(tool, dtype=float)[keep]) if tool is not None else None
    n = max(51, int(np.ceil(length / grid)) + 1)  # short paths still get a real grid
    g = np.linspace(0.0, length, n)
    q1, q2 = sq(g, 1), sq(g, 2)
    vlim = np.array([lim.velocity for lim in joint_limits])
    alim = np.array([lim.acceleration for lim in joint_limits])
    with np.errstate(divide="ignore"):
        umax = np.min((vlim / np.maximum(np.abs(q1), 1e-150)) ** 2, axis=1)
    x1 = x2 = None
    if sx is not None:
        x1, x2 = sx(g, 1), sx(g, 2)
        umax = np.minimum(umax, (cart.velocity / np.maximum(np.linalg.norm(x1, axis=1), 1e-150)) ** 2)
        if jerk:
            cap = normal_jerk_cap(x1, x2, sx(g, 3), cart)
            if fk is not None:  # the path as followed: forward kinematics of the joints' spline
                cap = np.maximum(cap, normal_jerk_cap(*_fk_derivatives(sq, fk, g, length), cart))
            umax = np.minimum(umax, cap ** 2)
    speed = topp_speed(g, umax, q1, q2, alim, x1, x2, cart.acceleration)
    return float(np.sum(2 * np.diff(g) / np.maximum(speed[1:] + speed[:-1], 1e-300)))


def _fk_derivatives(sq: CubicSpline, fk, g: np.ndarray, length: float):
    """First three derivatives of ``fk(sq(s))`` on the uniform grid ``g`` (central differences;
    the path continued straight past its ends, as :func:`.speed.derivatives` does)."""
    h = float(g[1] - g[0])
    ext = np.concatenate([g[0] - h * np.arange(3, 0, -1), g, g[-1] + h * np.arange(1, 4)])
    q = sq(np.clip(ext, 0.0, length))
    q[:3] += np.outer(ext[:3], sq(g[:1], 1)[0])
    q[-3:] += np.outer(ext[-3:] - length, sq(g[-1:], 1)[0])
    x = np.asarray(fk(q), dtype=float)
    x1 = (x[4:-2] - x[2:-4]) / (2 * h)
    x2 = (x[4:-2] - 2 * x[3:-3] + x[2:-4]) / h ** 2
    x3 = (x[5:-1] - 2 * x[4:-2] + 2 * x[2:-4] - x[1:-5]) / (2 * h ** 3)
    return x1, x2, x3


def path_bound(s: np.ndarray, q: np.ndarray, joint_limits: Sequence[JointLimits],
               tool: np.ndarray | None, cart: CartesianLimits, fk=None) -> dict[str, float]:
    """All four bounds and their maximum (``bound``), in seconds (``fk``: see :func:`curved_bound`)."""
    out = simple_bounds(q, joint_limits, tool, cart)
    out["curved"] = curved_bound(s, q, joint_limits, tool, cart, fk=fk)
    out["bound"] = max(out["line"], out["arc"], out["joints"], out["curved"])
    return out
