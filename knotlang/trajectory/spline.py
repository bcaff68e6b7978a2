"""Cubic interpolating splines of joint (or Cartesian) coordinates against arc length.

A path arrives as dense samples: arc lengths ``s`` and, at each, the joint
positions the backend's inverse kinematics gives. Following the path in time
needs q(s) and its first three derivatives (chain rule for velocity,
acceleration and jerk); a C2 cubic spline gives all of them consistently, so
the written velocities are the exact derivatives of the written positions.
Ends are *not-a-knot* (the third derivative does not jump at the second and
second-to-last knots), which follows an analytic IK curve closely at the
ends, where a natural spline would force a false zero curvature.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class CubicSpline:
    """Piecewise cubic through ``(x[i], y[i])``; ``y`` is N x d. Coefficients per interval."""

    x: np.ndarray
    c: np.ndarray  # (N-1) x 4 x d: y = c0 + c1 h + c2 h^2 + c3 h^3, h = s - x[i]

    @classmethod
    def fit(cls, x: np.ndarray, y: np.ndarray) -> "CubicSpline":
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if y.ndim == 1:
            y = y[:, None]
        n = len(x)
        if n < 2 or np.any(np.diff(x) <= 0):
            raise ValueError("spline knots must be strictly increasing, at least two")
        h = np.diff(x)
        if n == 2:
            slope = (y[1] - y[0]) / h[0]
            c = np.zeros((1, 4, y.shape[1]))
            c[0, 0], c[0, 1] = y[0], slope
            return cls(x, c)
        if n == 3:  # not-a-knot with three points: the parabola through them
            m = _solve_parabola(x, y)
        else:
            m = _not_a_knot_second_derivatives(x, y, h)
        # m: second derivatives at knots (N x d)
        dy = np.diff(y, axis=0) / h[:, None]
        c = np.empty((n - 1, 4, y.shape[1]))
        c[:, 0] = y[:-1]
        c[:, 1] = dy - h[:, None] * (2 * m[:-1] + m[1:]) / 6.0
        c[:, 2] = m[:-1] / 2.0
        c[:, 3] = (m[1:] - m[:-1]) / (6.0 * h[:, None])
        return cls(x, c)

    def __call__(self, s: np.ndarray, order: int = 0) -> np.ndarray:
        """Values (order 0) or derivatives (1..3) at ``s`` (M) -> M x d; ``s`` is clamped."""
        return self.derivatives(s, order)[0]

    def derivatives(self, s: np.ndarray, *orders: int) -> list[np.ndarray]:
        """``[self(s, o) for o in orders]``, locating ``s`` among the knots and gathering each
        interval's coefficients once."""
        if any(o not in (0, 1, 2, 3) for o in orders):
            raise ValueError("order must be 0..3")
        s = np.clip(np.asarray(s, dtype=float), self.x[0], self.x[-1])
        i = np.clip(np.searchsorted(self.x, s, side="right") - 1, 0, len(self.x) - 2)
        h = (s - self.x[i])[:, None]
        lowest = min(orders, default=3)
        c0, c1, c2, c3 = (np.take(ck, i, axis=0) if k >= lowest else None
                          for k, ck in enumerate(self._columns))
        out = []
        for order in orders:
            if order == 0:
                out.append(c0 + h * (c1 + h * (c2 + h * c3)))
            elif order == 1:
                out.append(c1 + h * (2 * c2 + 3 * h * c3))
            elif order == 2:
                out.append(2 * c2 + 6 * h * c3)
            else:
                out.append(6 * c3)
        return out

    @cached_property
    def _columns(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``c[:, k]`` for k = 0..3, each contiguous: gathering rows of them is several times
        faster than indexing ``c`` (evaluation is most of following a path)."""
        return tuple(np.ascontiguousarray(self.c[:, k]) for k in range(4))


def _solve_parabola(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    h0, h1 = x[1] - x[0], x[2] - x[1]
    d0, d1 = (y[1] - y[0]) / h0, (y[2] - y[1]) / h1
    second = 2 * (d1 - d0) / (h0 + h1)
    return np.vstack([second, second, second])


def _not_a_knot_second_derivatives(x: np.ndarray, y: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Second derivatives at the knots: a tridiagonal system with not-a-knot ends (Thomas)."""
    n = len(x)
    d = y.shape[1]
    dy = np.diff(y, axis=0) / h[:, None]
    # unknowns m1..m_{n-2}; m0 and m_{n-1} eliminated by the not-a-knot conditions
    # m0 = ((h0 + h1) m1 - h0 m2) / h1, m_{n-1} = ((h_{n-2} + h_{n-3}) m_{n-2} - h_{n-2} m_{n-3}) / h_{n-3}
    k = n - 2
    rhs = 6.0 * (dy[1:] - dy[:-1])  # k x d
    # row r (knot r + 1): h[r], 2 (h[r] + h[r + 1]), h[r + 1]
    lower = h[:k].copy()
    diag = 2 * (h[:k] + h[1:k + 1])
    upper = h[1:k + 1].copy()
    # fold in the not-a-knot ends
    h0, h1 = h[0], h[1]
    diag[0] += h0 * (h0 + h1) / h1
    if k > 1:
        upper[0] -= h0 * h0 / h1
    hl, hm = h[-1], h[-2]
    if k > 1:
        diag[-1] += hl * (hl + hm) / hm
        lower[-1] -= hl * hl / hm
    else:  # n == 3 handled elsewhere; n == 4 has k == 2
        pass
    m_inner = _thomas(lower, diag, upper, rhs)
    m = np.empty((n, d))
    m[1:-1] = m_inner
    m[0] = ((h0 + h1) * m[1] - h0 * m[2]) / h1
    m[-1] = ((hl + hm) * m[-2] - hl * m[-3]) / hm
    return m


def _thomas(a: np.ndarray, b: np.ndarray, c: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Solve a tridiagonal system (sub a, diagonal b, super c) for every column of r.

    In plain floats, row by row (the same IEEE operations numpy would do, without its
    per-call overhead on rows of a few numbers).
    """
    n = len(b)
    a, b, c = a.tolist(), b.tolist(), c.tolist()
    rows = np.asarray(r, dtype=float).reshape(n, -1).tolist()
    cp = [0.0] * n
    beta = b[0]
    cp[0] = c[0] / beta
    dp = [[x / beta for x in rows[0]]]
    for i in range(1, n):
        beta = b[i] - a[i] * cp[i - 1]
        cp[i] = c[i] / beta if i < n - 1 else 0.0
        ai, prev = a[i], dp[i - 1]
        dp.append([(x - ai * p) / beta for x, p in zip(rows[i], prev)])
    out = [None] * n
    out[-1] = dp[-1]
    for i in range(n - 2, -1, -1):
        ci, nxt = cp[i], out[i + 1]
        out[i] = [d - ci * x for d, x in zip(dp[i], nxt)]
    return np.array(out, dtype=float).reshape(np.shape(r))
