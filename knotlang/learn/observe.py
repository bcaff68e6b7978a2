"""One frame of a demonstration -> its crossing state and K-data, robust to jitter.

The projection (:mod:`knotlang.topology.projection`) is exact: it reports every
crossing of the tracked centreline, including the ones tracker noise makes up.
A real rope has a diameter ``d``, so some crossings cannot be real:

* a **kink** whose loop is shorter than ``d`` along the rope (two neighbouring
  points zig-zagging across each other);
* a **flicker pair**: two crossings between the same two strands whose visits
  are closer than ``d`` along *both* strands (two nearly parallel strands, or
  one strand brushing another: the RII-like flicker of noisy points);
* an **end touch**: the crossing next to an end whose end sticks out less than
  ``d`` past the crossed strand (an end resting on a strand, not across it).

Before that, the tracked points are smoothed along the rope over about one
diameter (a binomial filter; a rope cannot bend tighter than its diameter, so
real crossings keep their places): tracker zig-zags would otherwise make many
such features and lengthen the rope's measured arc length (by 60% at noise of
half a diameter on points a diameter apart).

Each is removed by the uncrossing move that removes it (UO_I, UO_II, UO_IV of
:mod:`knotlang.topology.moves`, face rule included), shortest first, so what is
left is always a state some rope can lie in, and the positions of the crossings
that stay are untouched.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..topology import State
from ..topology import moves as M
from ..topology.projection import project_shape
from ..topology.word import canonical, remove_crossings

if TYPE_CHECKING:
    import numpy as np


@dataclass(frozen=True)
class Visit:
    """A crossing point on the rope (K-data): canonical crossing number, level, arc length."""

    crossing: int
    upper: bool
    s: float


@dataclass(frozen=True)
class Observation:
    """What one frame shows: the state and where its crossings lie.

    ``visits`` is aligned with ``state.word[0]``; ``points`` and ``arc`` (arc length
    at every point) are the frame's polyline; ``dropped`` counts the jitter
    crossings removed.
    """

    index: int  # frame index in the demonstration
    state: State
    visits: tuple[Visit, ...]
    points: "np.ndarray"
    arc: "np.ndarray"
    dropped: int

    @property
    def length(self) -> float:
        return float(self.arc[-1])

    def visit(self, crossing: int, upper: bool) -> Visit:
        for v in self.visits:
            if v.crossing == crossing and v.upper == upper:
                return v
        raise KeyError((crossing, upper))

    def crossing_point(self, crossing: int) -> "np.ndarray":
        """The (x, y) point of a crossing (on its upper strand)."""
        return self.at(self.visit(crossing, True).s)[:2]

    def at(self, s: float) -> "np.ndarray":
        """The rope's point at arc length ``s`` (clamped to the rope)."""
        import numpy as np

        return np.array([np.interp(s, self.arc, self.points[:, c]) for c in range(3)])

    def direction(self, s: float, half: float, side: int = 0) -> "np.ndarray":
        """Unit (x, y) direction of the rope at ``s`` from ``E_l`` to ``E_r``: the chord
        over ``s +- half`` (a chord averages out the tracker's noise), or, ``side`` +1 / -1,
        the chord of that length just after / before ``s`` (the rope may turn at ``s``: an
        end laid across a strand bends over it)."""
        import numpy as np

        lo, hi = (s - half, s + half) if side == 0 else (s, s + 2 * half) if side > 0 else (s - 2 * half, s)
        a = self.at(max(0.0, lo))[:2]
        b = self.at(min(self.length, hi))[:2]
        v = b - a
        n = float(np.hypot(*v))
        return v / n if n > 0 else v


class FrameError(ValueError):
    """A frame that no rope can be in (its centreline meets itself in 3D)."""


def observe(index: int, points: "np.ndarray", diameter: float) -> Observation:
    """The state of one frame after removing the crossings that jitter made up."""
    import numpy as np

    pts = smooth(np.asarray(points, dtype=float), diameter)
    try:
        proj = project_shape([pts])
    except ValueError as e:
        raise FrameError(str(e)) from None
    word = proj.state.word
    vis = [Visit(v.crossing, v.upper, v.s) for v in proj.visits[0]]
    length = proj.lengths[0]
    dropped = 0
    while True:
        best = _shortest_jitter(word, vis, length, diameter)
        if best is None:
            break
        gone = set(best)
        word, mapping = canonical(remove_crossings(word, gone))
        vis = [Visit(mapping[v.crossing], v.upper, v.s) for v in vis if v.crossing not in gone]
        dropped += len(gone)
    state = State(word)
    if not state.realizable:  # cannot happen for a real polyline; guards the filter
        raise FrameError(f"the state read from this frame is not realizable: {state}")
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    return Observation(index, state, tuple(vis), pts, arc, dropped)


def smoothing_passes(points: "np.ndarray", diameter: float) -> int:
    """Passes of the (1/4, 1/2, 1/4) filter whose spread is one diameter: ``m``
    passes spread a point over ``sqrt(m / 2)`` neighbours."""
    import numpy as np

    if len(points) < 3:
        return 0
    step = float(np.median(np.linalg.norm(np.diff(points, axis=0), axis=1)))
    if step <= 0:
        return MAX_PASSES
    return int(min(MAX_PASSES, round(2 * (diameter / step) ** 2)))


MAX_PASSES = 200


def smooth(points: "np.ndarray", diameter: float) -> "np.ndarray":
    """The centreline smoothed over about one diameter; the ends stay where they are."""
    p = points.copy()
    for _ in range(smoothing_passes(points, diameter)):
        p[1:-1] = 0.25 * p[:-2] + 0.5 * p[1:-1] + 0.25 * p[2:]
    return p


def _shortest_jitter(word, vis: list[Visit], length: float, d: float) -> tuple[int, ...] | None:
    """The crossings of the shortest jitter feature (kink, flicker pair, end touch), if any."""
    if not word[0]:
        return None
    where: dict[tuple[int, bool], float] = {(v.crossing, v.upper): v.s for v in vis}
    found: list[tuple[float, int, tuple[int, ...]]] = []
    for m in M.uo1(word):
        (x,) = m.crossings
        span = abs(where[(x, True)] - where[(x, False)])
        if span < d:
            found.append((span, len(found), m.crossings))
    for m in M.uo2(word):
        x, y = m.crossings
        span = max(abs(where[(x, True)] - where[(y, True)]), abs(where[(x, False)] - where[(y, False)]))
        if span < d:
            found.append((span, len(found), m.crossings))
    for m in M.uo4(word):
        (x,) = m.crossings
        code = word[0][0] if m.end[1] == "E_l" else word[0][-1]
        s = where[(x, bool(code & 2))]
        span = s if m.end[1] == "E_l" else length - s
        if span < d:
            found.append((span, len(found), m.crossings))
    return min(found)[2] if found else None
