"""Gripper paths on the table: KPO's grasp -> cross -> destination path, curvature-continuous.

KPO §4.4 moves the grasped point along a cubic Bezier from the grasp point to
the cross point, its inner control points half the grasp-cross distance out
along the rope tangents, then along a straight line to the destination. That
cubic has the right end tangents but, in general, non-zero curvature where it
meets the line: the curvature jumps at the cross point, and a time-optimal
trajectory along the path gets a jerk spike there.

We keep KPO's end points, tangents and handle length (the path leaves the grasp
point and reaches the cross point with the velocity the cubic has, ``3 * D/2``
per unit parameter) and raise the degree to five with *zero second
derivative at both ends*: curvature is 0 where the curve meets the straight
line, as on the line itself, so the join is G2 (curvature continuous). A route
through a face may need waypoints; every piece is such a quintic, so every
join has curvature 0 on both sides. The cubic KPO would use is kept for
reference (:func:`kpo_cubic`).

Everything here is planar (x, y on the table). The carried part travels at
one height, ``lift`` above the highest rope part (:mod:`.lower` adds the
vertical moves up at the grasp point and down at the destination, each from
rest to rest, so they need no blending).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

#: KPO's lift height over the table while a rope part is carried (§4.5: 10 cm)
LIFT_HEIGHT = 0.10


def unit(v: np.ndarray) -> np.ndarray:
    n = float(np.hypot(v[0], v[1]))
    if n == 0.0:
        raise ValueError("zero-length direction")
    return np.asarray(v, dtype=float) / n


def kpo_cubic(p0: np.ndarray, t0: np.ndarray, p1: np.ndarray, t1: np.ndarray) -> np.ndarray:
    """KPO's cubic: handles of half the grasp-cross distance along the tangents (4 x 2)."""
    h = 0.5 * float(np.hypot(*(p1 - p0)))
    return np.array([p0, p0 + h * unit(t0), p1 - h * unit(t1), p1], dtype=float)


def g2_quintic(p0: np.ndarray, t0: np.ndarray, p1: np.ndarray, t1: np.ndarray,
               handle: float | None = None) -> np.ndarray:
    """The degree-5 Bezier (6 x 2) with KPO's end tangents and speed and zero curvature at both ends.

    ``handle`` defaults to KPO's half distance; the end derivative is ``3 * handle``
    (that of the cubic), so the inner control points sit at 3/5 and 6/5 of it.
    """
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    h = 0.5 * float(np.hypot(*(p1 - p0))) if handle is None else float(handle)
    a, b = unit(t0), unit(t1)
    return np.array([p0, p0 + 0.6 * h * a, p0 + 1.2 * h * a,
                     p1 - 1.2 * h * b, p1 - 0.6 * h * b, p1], dtype=float)


def _bernstein(n: int, u: np.ndarray) -> np.ndarray:
    k = np.arange(n + 1)
    coef = np.array([math.comb(n, i) for i in k], dtype=float)
    return coef * (u[:, None] ** k) * ((1.0 - u[:, None]) ** (n - k))


_BASES: dict[tuple[int, int], np.ndarray] = {}
_FINE = np.linspace(0.0, 1.0, 129)  # the parameters a piece is measured at before resampling


def _basis(degree: int, n: int) -> np.ndarray:
    """Bernstein basis of ``degree`` at ``n + 1`` even parameters (cached)."""
    key = (degree, n)
    if key not in _BASES:
        _BASES[key] = _bernstein(degree, np.linspace(0.0, 1.0, n + 1))
    return _BASES[key]


def bezier(ctrl: np.ndarray, u: np.ndarray, derivative: int = 0) -> np.ndarray:
    """Points (or derivatives) of a Bezier curve at parameters ``u``."""
    c = np.asarray(ctrl, dtype=float)
    n = len(c) - 1
    for _ in range(derivative):
        c = n * np.diff(c, axis=0)
        n -= 1
    if n < 0:
        return np.zeros((len(u), c.shape[1] if c.ndim == 2 else 2))
    return _bernstein(n, np.asarray(u, dtype=float)) @ c


def curvature(d1: np.ndarray, d2: np.ndarray) -> np.ndarray:
    """Signed curvature from first and second derivatives (any parametrisation)."""
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    speed = np.hypot(d1[:, 0], d1[:, 1])
    return cross / np.maximum(speed, 1e-300) ** 3


@dataclass(frozen=True)
class Piece:
    """One piece of a path: a Bezier (``control`` n x 2) or a straight line (2 x 2)."""

    kind: str  # "bezier" | "line"
    control: np.ndarray

    def points(self, u: np.ndarray) -> np.ndarray:
        if self.kind == "line":
            a, b = self.control
            return a + np.outer(u, b - a)
        return bezier(self.control, u)

    def velocity(self, u: np.ndarray) -> np.ndarray:
        """First derivative only (what tangents need)."""
        if self.kind == "line":
            a, b = self.control
            return np.tile(b - a, (len(u), 1))
        return bezier(self.control, u, 1)

    def derivatives(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.kind == "line":
            a, b = self.control
            d = np.tile(b - a, (len(u), 1))
            return d, np.zeros_like(d)
        return bezier(self.control, u, 1), bezier(self.control, u, 2)

    def even_points(self, n: int) -> np.ndarray:
        """Points at ``n + 1`` even parameters (a Bezier's basis there is cached)."""
        if self.kind == "line":
            return self.points(np.linspace(0.0, 1.0, n + 1))
        return _basis(len(self.control) - 1, n) @ self.control

    def length(self, n: int = 64) -> float:
        """Arc length (polygon of ``n`` chords: 1e-4 relative for the shapes used here)."""
        if self.kind == "line":
            a, b = self.control
            return float(np.hypot(*(b - a)))
        p = self.even_points(n)
        return float(np.hypot(*np.diff(p, axis=0).T).sum())


@dataclass(frozen=True)
class Path:
    """A planar gripper path: pieces joined end to start (tangent and curvature continuous)."""

    pieces: tuple[Piece, ...]

    @property
    def start(self) -> np.ndarray:
        return self.pieces[0].control[0]

    @property
    def end(self) -> np.ndarray:
        return self.pieces[-1].control[-1]

    def length(self) -> float:
        return sum(p.length() for p in self.pieces)

    def sample(self, ds: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points (M x 2), unit tangents (M x 2) and arc lengths (M) at spacing about ``ds``.

        Sampled by arc length (re-parametrised per piece), both ends included,
        so a drag along the samples moves the gripper at an even pace.
        """
        pts, tans, arcs = [], [], []
        base = 0.0
        for k, pc in enumerate(self.pieces):
            fine = _FINE
            p = pc.even_points(len(fine) - 1)
            seg = np.hypot(*np.diff(p, axis=0).T)
            cum = np.concatenate([[0.0], np.cumsum(seg)])
            total = float(cum[-1])
            m = max(1, int(math.ceil(total / ds)))
            s = np.linspace(0.0, total, m + 1)
            if k:
                s = s[1:]
            u = np.interp(s, cum, fine)
            d1 = pc.velocity(u)
            speed = np.maximum(np.hypot(d1[:, 0], d1[:, 1]), 1e-300)[:, None]
            pts.append(pc.points(u))
            tans.append(d1 / speed)
            arcs.append(base + s)
            base += total
        return np.vstack(pts), np.vstack(tans), np.concatenate(arcs)

    def curvature_at_joins(self) -> list[tuple[float, float]]:
        """(curvature before, curvature after) at every join: equal for a G2 path."""
        out = []
        for a, b in zip(self.pieces, self.pieces[1:]):
            ka = curvature(*a.derivatives(np.array([1.0])))[0]
            kb = curvature(*b.derivatives(np.array([0.0])))[0]
            out.append((float(ka), float(kb)))
        return out

    def max_curvature(self, n: int = 200) -> float:
        best = 0.0
        for pc in self.pieces:
            if pc.kind == "bezier":
                k = curvature(*pc.derivatives(np.linspace(0.0, 1.0, n)))
                best = max(best, float(np.abs(k).max()))
        return best


def kpo_path(grasp: np.ndarray, grasp_dir: np.ndarray, cross: np.ndarray, cross_dir: np.ndarray,
             dest: np.ndarray, via: Sequence[tuple[np.ndarray, np.ndarray]] = ()) -> Path:
    """Grasp -> (waypoints) -> cross point by G2 quintics, then the straight line to ``dest``.

    ``via``: optional ``(point, direction)`` waypoints inside the face the path
    must stay in (the direct curve would leave it); KPO's path is ``via=()``.
    """
    knots = [(np.asarray(grasp, float), unit(grasp_dir))]
    for p, d in [*via, (cross, cross_dir)]:
        p = np.asarray(p, float)
        if float(np.hypot(*(p - knots[-1][0]))) < 1e-9:  # a repeated point adds nothing
            knots[-1] = (p, unit(d))
        else:
            knots.append((p, unit(d)))
    if len(knots) < 2:
        raise ValueError("the cross point is the grasp point")
    pieces = [Piece("bezier", g2_quintic(a, ta, b, tb)) for (a, ta), (b, tb) in zip(knots, knots[1:])]
    pieces.append(Piece("line", np.array([knots[-1][0], np.asarray(dest, float)])))
    return Path(tuple(pieces))

