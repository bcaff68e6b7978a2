"""Geometric realization of one move: where to grasp, which path, what the rope does.

A move (semantics §4) says which strands cross; it does not say where the
gripper goes. For a move on a :class:`.layout.Layout` whose state is the move's
source, :func:`realize` tries candidate *manipulations* — a grasped rope point,
the anchors the moved part hangs between, a gripper path on the table and the
side the part is carried on — in a fixed order, drags the rope along each path
with :mod:`.rope_model`, projects the result with the topology core, and keeps
the first whose state is the move's result and whose strands stay clear of each
other. The search is the whole point: the projection, not a formula, decides
that a path is right.

Candidates follow KPO §4.4 (grasp point near the end, cross point on the
crossed segment, destination beyond it) and the face rule: the path starts in
the face the move's end (CO_IV) or strands (CO_II) lie in, crosses the target
segment out of that face, and ends in the face on the other side.

* **end** (CO_IV): the terminal segment is dragged by a grasp a few cm from
  the end, over (front) or under (rear) the crossed segment;
* **bight** (CO_II): a grasp inside one strand pushes a bight of it across the
  other; both legs cross it;
* **swing** (CO_I): the rope is held at the kink, the grasp swings the rope
  beyond it round the held point until the rope past the grasp crosses the
  held side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Callable, Iterator, NamedTuple, Sequence

import numpy as np

from ..topology import Move
from ..topology.word import sign as code_sign
from .geometry import Path, Piece, g2_quintic, kpo_path, unit
from .layout import Layout
from .rope_model import RopeTaut, _arc, _at, crossings, drag, restack

#: strands that do not cross keep their centres this many (mean) diameters apart: they
#: may touch, never overlap
MIN_SEPARATION = 1.0
#: crossings keep this many diameters apart (two ropes' widths: room for each to pass)
MIN_SPACING = 2.0
#: smallest angle at which two strands may cross (deg): flatter crossings slip apart
MIN_ANGLE = 20.0
#: rope in a loop (m) beyond which a bigger one is no better: about 8 cm across, an opening
#: a carried end or bight passes through with room (a smaller loop scores less)
LOOP_ROOM = 0.25
#: successful candidates compared before the best is kept
CHOICES = 6
#: most candidate manipulations dragged for one move
BUDGET = 400
#: most drags for a whole plan (its backtracking included)
TOTAL = 1500
#: how far past its cross point an end may be carried into open room (m): short, KPO-like carries
#: first; the longer reach is the search's second try, for knots whose later tucks need the rope
#: that a short carry leaves in the standing part
CARRY_REACH = (0.3, 0.45)


class Search(NamedTuple):
    """How one search of a plan places its carries."""

    reach: float  # how far past the cross point an end may be carried into open room (m)
    near: str  # cross points nearest the grasped end ("grasp") or its anchor ("anchor") first
    drawn_first: bool = False  # carries that first draw rope through the end's last crossing first


#: the searches a plan is given in turn: short carries with cross points near the grasped end
#: first, then long carries, then short ones with cross points near the rope's last crossing (the
#: knot: a carry from there uses the least rope, which a knot with many tucks needs), then short
#: ones that first pull the slack out of the rope before the end's last crossing (a hitch: the
#: standing part, bent by the first carry round the rod, is drawn straight and its rope goes to
#: the end, which the turns round the rod use up)
SEARCHES = (Search(CARRY_REACH[0], "grasp"), Search(CARRY_REACH[1], "grasp"), Search(CARRY_REACH[0], "anchor"),
            Search(CARRY_REACH[0], "grasp", True))
#: most candidates looked at for one move
GENERATED = 2500


class NotRealizable(Exception):
    """No candidate manipulation gives the planned state; ``reason`` says what was tried."""

    def __init__(self, reason: str, tried: int = 0):
        super().__init__(reason)
        self.reason, self.tried = reason, tried


@dataclass(frozen=True)
class Manipulation:
    """One way to perform a move: grasp, anchors, path, carrying side."""

    family: str  # "end" | "bight" | "swing"
    component: int
    grasp: int  # material vertex held by the gripper
    holds: tuple[int, ...]  # vertices the robot (or a weight) keeps still
    anchors: tuple[int, ...]  # crossings and clamped ends bounding the moved part
    tail: str | None  # the end carried rigidly beyond the grasp
    level: str  # "over" | "under": the side the moved part passes the others on
    path: Path
    cross: np.ndarray  # where the gripper passes the target strand
    cross_dir: np.ndarray
    dest: np.ndarray
    target: tuple[int, float]  # (component, arc length) of the crossed strand at ``cross``
    params: dict = field(default_factory=dict)  # the candidate's parameters, for the record
    passes: int = 1  # times the gripper's path crosses the target segment (-1: at most once)
    hang: str | None = None  # the side (towards this end) that hangs from the gripper though free
    own: bool = False  # the end crosses its own terminal segment (behind a hold)
    taut: bool = False  # designed for a rope pulled straight from its anchor
    base: object = None  # the shape the carry starts from (the rope drawn through its last crossing)
    moving: tuple[float, float] | None = None  # arc lengths of the rope that moves, when not the pins'
    result: np.ndarray | None = None  # the moved component's new polyline, when known in closed form

    @property
    def pins(self) -> tuple[int, ...]:
        return tuple(sorted(set(self.holds) | set(self.anchors)))


@dataclass
class Realized:
    manipulation: Manipulation
    before: Layout
    after: Layout
    tried: int


# --------------------------------------------------------------------------
# helpers on a layout
# --------------------------------------------------------------------------

def _perp(v: np.ndarray) -> np.ndarray:
    return np.array([-v[1], v[0]])


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _rot(v: np.ndarray, ang: float) -> np.ndarray:
    c, s = math.cos(ang), math.sin(ang)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def new_sign(move: Move) -> int:
    """Sign of the (first) crossing a crossing move makes."""
    n = move.result.number(move.crossings[0])
    for comp in move.result.word:
        for code in comp:
            if code >> 2 == n:
                return code_sign(code)
    raise AssertionError("created crossing missing")  # pragma: no cover


class _Frame:
    """A layout plus the fixed ends, answering anchor and side questions."""

    def __init__(self, layout: Layout, fixed: frozenset[tuple[int, str]], search: Search = SEARCHES[0]):
        self.lay = layout
        self.shape = layout.shape
        self.fixed = fixed
        self.reach, self.near, self.drawn_first = search
        #: why carries of the end were left out before any was made (for the diagnostic)
        self.dropped: dict[str, int] = {}

    def drop(self, why: str) -> None:
        self.dropped[why] = self.dropped.get(why, 0) + 1

    def h(self, c: int) -> float:
        return self.shape.spacing(c)

    def n(self, c: int) -> int:
        return len(self.shape.xy[c])

    def anchors(self, c: int, k: int, depth: int = 1) -> list[int]:
        """Pins bounding the moved part around vertex ``k``: the edges holding the
        ``depth``-th nearest crossing on either side stay put (the rope slides
        through nearer ones), and so do clamped ends."""
        h = self.h(c)
        out = []
        below = sorted(s for s in self.lay.visit_s[c] if s < k * h)
        above = sorted(s for s in self.lay.visit_s[c] if s > k * h)
        if len(below) >= depth:
            out.append(min(k - 1, int(math.floor(below[-depth] / h)) + 1))
        elif (c, "E_l") in self.fixed:
            out.append(0)
        if len(above) >= depth:
            out.append(max(k + 1, int(math.floor(above[depth - 1] / h))))
        elif (c, "E_r") in self.fixed:
            out.append(self.n(c) - 1)
        return out

    def side_faces(self, c: int, s: float, need: float = 0.012
                   ) -> tuple[int, int, np.ndarray, np.ndarray, float]:
        """Regions (faces, outer faces of separate parts merged) left and right of the rope
        at ``(c, s)``, the point, tangent, and
        the free room around the point: the distance to any other rope, the strand's
        own rope within 1.3 ``need`` along it left out (so a sharp bend nearby counts)."""
        p = self.shape.point(c, s)
        t = self.shape.tangent(c, s)
        room = float(self.lay.clearance(p[None], (c, s - 1.3 * need, s + 1.3 * need))[0])
        eps = min(0.004, 0.4 * room)
        nrm = _perp(t)
        return self.lay.region_at(p + eps * nrm), self.lay.region_at(p - eps * nrm), p, t, room

    def interval(self, g: int) -> tuple[int, float, float]:
        sp = self.lay.span(g)
        return sp.component, sp.start, sp.end

    def target_span(self, move: Move, m: "Manipulation") -> tuple[int, float, float]:
        """The stretch of rope the manipulation must cross: the crossed segment, or
        for a strand crossed by itself the part left lying still."""
        c, s = m.target
        if "crosses" in m.params:  # the strand's own end carried across (:func:`_strand_end_candidates`)
            g = m.params["crosses"]
        elif m.family in ("swing", "loop", "twist"):
            g = move.raw.segments[0]
        elif m.family == "bight" or m.passes == 2:
            g = self.lay.segment_at(c, min(max(s, 1e-6), self.shape.lengths[c] - 1e-6))
        else:
            g = move.raw.segments[0]
        return self.interval(g)


@dataclass(frozen=True)
class Quality:
    """How well a layout can be worked with: strands apart, crossings apart and open."""

    separation: float  # least gap between two strands' surfaces away from their crossings (m)
    spacing: float  # closest two crossings (m)
    angle: float  # smallest crossing angle (deg)
    slack: float  # rope left on the free ends' terminal segments (m), for the moves to come
    end_room: float = math.inf  # least length between a crossing and a rigid object's end (m)
    loop: float = math.inf  # rope in the smallest loop (a segment from a crossing back to it), m:
    # the opening the moves to come pass rope through

    def acceptable(self, diameter: float) -> bool:
        """``diameter``: the ropes' (the thickest rope's) diameter."""
        return (self.separation >= (MIN_SEPARATION - 1.0) * diameter and self.spacing >= MIN_SPACING * diameter
                and self.angle >= MIN_ANGLE)

    def score(self) -> float:
        return (min(max(self.separation + 0.006, 0.0), 0.03) / 0.03 + min(self.spacing, 0.06) / 0.06
                + min(self.angle, 60.0) / 60.0 + 2.0 * min(self.slack, 0.25) / 0.25
                + min(self.end_room, 0.06) / 0.06 + min(self.loop, LOOP_ROOM) / LOOP_ROOM)


def quality(lay: Layout, fixed: frozenset[tuple[int, str]] = frozenset()) -> Quality:
    """Measure a layout (material points only; pairs that touch by construction left out:
    close along the rope, or both next to the same crossing)."""
    pts, ss, cs = [], [], []
    for c, xy in enumerate(lay.shape.xy):
        pts.append(xy)
        ss.append(np.arange(len(xy)) * lay.shape.spacing(c))
        cs.append(np.full(len(xy), c))
    P, S, C = np.vstack(pts), np.concatenate(ss), np.concatenate(cs)
    R = np.concatenate([np.full(len(xy), 0.5 * lay.shape.diameters[c]) for c, xy in enumerate(lay.shape.xy)])
    X = lay.projection.points
    d_rope = max((d for d, k in zip(lay.shape.diameters, lay.shape.kinds) if k == "rope"), default=0.006)
    d_max = max(lay.shape.diameters)
    ignore = max(0.02, 4 * d_rope)
    near = 2.5 * d_rope + (0.5 * d_max if d_max > d_rope else 0.0)  # an object's half-width too
    near_x = np.hypot(P[:, None, 0] - X[None, :, 0], P[:, None, 1] - X[None, :, 1]) < near \
        if len(X) else np.zeros((len(P), 0), dtype=bool)
    # a rigid object stands clear of the table (its underside above a flat rope's top,
    # :func:`.rope_model.straight`): rope whose top is below the object's underside (lying on the
    # table, not raised over a crossing) may lie under the object's edge without touching it
    Z = np.concatenate([np.interp(np.arange(len(xy)) * lay.shape.spacing(c), s_all, p3[:, 2])
                        for c, (xy, (p3, s_all)) in enumerate(zip(lay.shape.xy, lay.polylines))])
    rigid = np.array([k != "rope" for k in lay.shape.kinds])[C]
    top, under = np.where(rigid, np.inf, Z + R), np.where(rigid, Z - R, -np.inf)
    sep = math.inf
    for lo in range(0, len(P), 200):
        Q = P[lo:lo + 200]
        d = np.hypot(Q[:, None, 0] - P[None, :, 0], Q[:, None, 1] - P[None, :, 1])
        d = d - R[lo:lo + 200, None] - R[None, :]  # the gap between the surfaces
        same = (C[lo:lo + 200, None] == C[None, :]) & (np.abs(S[lo:lo + 200, None] - S[None, :]) < ignore)
        same |= (top[lo:lo + 200, None] < under[None, :]) | (under[lo:lo + 200, None] > top[None, :])
        if len(X):
            same |= (near_x[lo:lo + 200, None, :] & near_x[None, :, :]).any(axis=2)
        d = np.where(same, np.inf, d)
        sep = min(sep, float(d.min()) if d.size else math.inf)
    spacing = math.inf
    if len(X) > 1:
        dx = np.hypot(X[:, None, 0] - X[None, :, 0], X[:, None, 1] - X[None, :, 1])
        spacing = float(dx[np.triu_indices(len(X), 1)].min())
    angle = 90.0
    for num in range(1, len(X) + 1):
        dirs = [lay.shape.tangent(c, s) for c, s, _ in lay.crossing_s(num)]
        if len(dirs) == 2:
            cosang = abs(float(dirs[0] @ dirs[1]))
            angle = min(angle, math.degrees(math.acos(min(1.0, cosang))))
    slack = math.inf  # the shortest free end: either may be the one the next moves (or the pull) need
    loop = math.inf
    dg = lay.state.diagram
    for c in range(len(lay.state.word)):
        if not lay.state.components[c].movable:
            continue
        for end in ("E_l", "E_r"):
            if (c, end) not in fixed:
                slack = min(slack, lay.end_span(c, end).length)
        for seg in lay.state.segments(c):
            if seg.start is not None and seg.start == seg.end:
                loop = min(loop, lay.span(dg.global_index(c, seg.index)).length)
    slack = 0.0 if slack == math.inf else slack
    end_room = math.inf  # rigid objects only: a rope's free end is the slack term's business
    for c, vs in enumerate(lay.visit_s):
        if vs and lay.shape.kinds[c] != "rope":
            end_room = min(end_room, min(vs), lay.shape.lengths[c] - max(vs))
    return Quality(sep, spacing, angle, slack, end_room, loop)


# --------------------------------------------------------------------------
# candidate families
# --------------------------------------------------------------------------

_FRACTIONS = (0.5, 0.35, 0.65, 0.2, 0.8, 0.1, 0.9, 0.42, 0.58, 0.27, 0.73)
_ANGLES = (90.0, 65.0, 115.0, 45.0, 135.0)
_DEPTHS = (0.08, 0.06, 0.04, 0.025)
_TAILS = (0.04, 0.025, 0.06, 0.012)


def _depths(fr: "_Frame", P: np.ndarray, u: np.ndarray, tail: float, target: tuple[int, float]) -> list[float]:
    """Destination distances beyond the cross point, longest first: the end goes as deep
    into the face beyond as it has room for (rope left there serves the moves to come),
    then KPO-like short ones."""
    c, s = target
    free = float(fr.lay.ray_reach(P + 0.002 * u, np.array([math.atan2(u[1], u[0])]),
                                  (c, s - 0.02, s + 0.02))[0])
    room = min(free, 1.0) - tail - 0.015
    out = [d for d in sorted({min(0.8 * room, fr.reach), min(0.5 * room, 0.15)}, reverse=True) if d > 0.06]
    out += [d for d in _DEPTHS if d < room and all(abs(d - q) > 0.01 for q in out)]
    return out


def _nearest(fr: "_Frame", fracs, c: int, s0: float, s1: float, here: np.ndarray) -> list[float]:
    """Positions along a segment, near ``here`` and the segment's middle first: the end
    travels least and keeps most rope for the moves to come, and the two segments the
    crossing cuts this one into keep room for later crossings (ties: the given order)."""
    pts = [fr.shape.point(c, s0 + f * (s1 - s0)) for f in fracs]

    def key(i: int) -> tuple:
        off = abs(fracs[i] - 0.5)
        return (round(float(np.hypot(*(pts[i] - here))) * (1.0 + 2.0 * off) + 0.05 * off, 3), i)

    return [fracs[i] for i in sorted(range(len(fracs)), key=key)]


def _starts(tangent: np.ndarray, towards: np.ndarray) -> list[np.ndarray]:
    """Start directions of a path: KPO's (along the rope) first; where that points away
    from the goal, turning the gripper first (half way, then straight at the goal)."""
    t = unit(tangent)
    if float(np.hypot(*towards)) < 1e-9:
        return [t]
    g = unit(towards)
    out = [t]
    if float(t @ g) < 0.7:
        mid = t + g
        if float(np.hypot(*mid)) > 1e-6:
            out.append(unit(mid))
        out.append(g)
    return out


def _fan_route(fr: "_Frame", origin: np.ndarray, start: np.ndarray, goal: np.ndarray,
               skip: tuple[int, float, float], hug: float) -> list[tuple[np.ndarray, np.ndarray]] | None:
    """Waypoints from ``start`` to ``goal`` inside the region ``origin`` sees.

    In polar coordinates round the origin the path turns the short way that stays
    clear of rope (``hug`` of the way out to the nearest rope at every angle),
    its radius moving evenly from the start's to the goal's; ``None`` when
    neither way round is clear.
    """
    a0 = math.atan2(*(start - origin)[::-1])
    a1 = math.atan2(*(goal - origin)[::-1])
    r0 = float(np.hypot(*(start - origin)))
    r1 = float(np.hypot(*(goal - origin)))
    best = None
    for turn in (1, -1):
        sweep = (a1 - a0) % (2 * math.pi) if turn == 1 else -((a0 - a1) % (2 * math.pi))
        steps = max(2, int(abs(sweep) / math.radians(10)) + 1)
        ang = a0 + np.linspace(0.0, sweep, steps + 1)
        rad = np.linspace(r0, r1, steps + 1)
        reach = fr.lay.ray_reach(origin, ang, skip)
        inner = rad[1:-1] if steps > 1 else rad[:0]
        if len(inner) and np.any(hug * reach[1:-1] < min(0.03, 0.5 * min(r0, r1))):
            continue
        rad[1:-1] = np.minimum(inner, hug * reach[1:-1])
        cost = abs(sweep)
        if best is None or cost < best[0]:
            best = (cost, ang, rad)
    if best is None:
        return None
    _, ang, rad = best
    pts = origin[None, :] + rad[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
    keep = list(range(3, len(pts) - 1, 3))  # a waypoint every 30 degrees
    out = []
    for i in keep:
        d = pts[min(i + 1, len(pts) - 1)] - pts[i - 1]
        if float(np.hypot(*d)) > 1e-9:
            out.append((pts[i], unit(d)))
    return out


#: a step's `at` is kept within this much of the segment, its `angle` within this many degrees:
#: the value itself first, then its neighbours (a measured or hand-written value is a target
#: that a slightly different layout may miss by a little, as a loop's `at` and `size` are)
AT_STEER = 0.05
ANGLE_STEER = 10.0


def _steering(step) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Positions along the crossed segment and crossing angles (deg) to try: the recipe step's
    `at` / `angle` and their near neighbours when it gives them, else the defaults."""
    if step is not None and step.at is not None:
        a = step.at
        fracs = tuple(dict.fromkeys(min(1.0, max(0.0, round(a + d * AT_STEER, 6))) for d in (0, -0.5, 0.5, -1, 1)))
    else:
        fracs = _FRACTIONS
    if step is not None and step.angle is not None:
        g = math.degrees(step.angle.si)
        angles = tuple(dict.fromkeys(min(179.0, max(1.0, g + d * ANGLE_STEER)) for d in (0, -0.5, 0.5, -1, 1)))
    else:
        angles = _ANGLES
    return fracs, angles


def _wanted_length(step, rope: float) -> float | None:
    """The recipe's ``length`` in metres (a bare number is a fraction of the ``rope``): of the new
    terminal segment (CO_IV), or of the moved rope between the two new crossings (CO_II);
    ``None`` when the step leaves it to the compiler."""
    if step is None or step.length is None:
        return None
    return step.length.si if step.length.unit else step.length.si * rope


def _carried_span(fr: "_Frame", c: int, end: str, pin: int | None, base) -> tuple[int, float, float]:
    """The rope a carried end moves (left out of the hit tests): beyond its pin, or, when it
    draws rope through its last crossing (``base``), everything past the crossing before that."""
    if base is not None:
        vs = sorted(fr.lay.visit_s[c])
        L = fr.shape.lengths[c]
        return (c, vs[-2] if len(vs) >= 2 else 0.0, L) if end == "E_r" else (c, 0.0, vs[1] if len(vs) >= 2 else L)
    h, n = fr.h(c), fr.n(c)
    lo_p, hi_p = (-1 if pin is None else pin, n) if end == "E_r" else (-1, n if pin is None else pin)
    return (c, (lo_p + 1) * h - 1e-9, (hi_p - 1) * h + 1e-9)


def _cross_points(fr: "_Frame", move: Move, xc: int, x0: float, x1: float, fracs, angles,
                  near: np.ndarray) -> Iterator[tuple]:
    """Where and which way a carried end can cross segment ``(xc, x0, x1)`` for a CO_IV:
    ``(position, s, side, face beyond, point, tangent, [(angle, direction)])`` for cross points
    with room, approached from the end's face, the directions giving the move's sign;
    positions near ``near`` first."""
    c, end = move.raw.end
    over = bool(move.raw.over)
    want = new_sign(move)
    dg = fr.lay.state.diagram
    face = dg.region(dg.end_face(c, end))
    for f, s_x, side, f_here, f_there, P, v in _crossing_sides(fr, xc, x0, x1, fracs, near, 0.012):
        if f_here == face:
            dirs = []
            for ang in angles:
                a = math.radians(ang)
                u = math.cos(a) * v - side * math.sin(a) * _perp(v)
                u_rope = u if end == "E_r" else -u
                sgn = _cross(u_rope, v) if over else _cross(v, u_rope)
                if (sgn > 0) == (want > 0):
                    dirs.append((ang, u))
            if dirs:
                yield f, s_x, side, f_there, P, v, dirs


def _crossing_sides(fr: "_Frame", xc: int, x0: float, x1: float, fracs, near: np.ndarray, room: float
                    ) -> Iterator[tuple]:
    """Points of segment ``(xc, x0, x1)`` with ``room`` about them, nearest ``near`` first, each
    with both ways across: ``(fraction, s, side, face here, face there, point, tangent)``."""
    for f in _nearest(fr, fracs, xc, x0, x1, near):
        s_x = x0 + f * (x1 - x0)
        left, right, P, v, free = fr.side_faces(xc, s_x, room)
        if free < room:
            continue
        for side, f_here, f_there in ((1, left, right), (-1, right, left)):
            yield f, s_x, side, f_here, f_there, P, v


def _taut_candidates(fr: _Frame, move: Move, step) -> Iterator[Manipulation]:
    """CO_IV with a terminal segment that has no slack (laid straight, say after a loop).

    Carried far, such a rope is pulled straight from its anchor A and only the last
    part of the gripper's trail is laid. So the path is designed backwards: the rope
    runs straight from A to a turning point W (in a direction A sees clear of rope),
    turns there and is laid through the cross point P to the destination; W sits at
    the distance from A that uses the rope up exactly. The gripper reaches W along
    the straight line's direction, then lays the turn.
    """
    raw = move.raw
    c, end = raw.end
    over = bool(raw.over)
    dg = fr.lay.state.diagram
    g_t = dg.end_segment(c, end)
    xc, x0, x1 = fr.interval(raw.segments[0])
    if xc == c and raw.segments[0] == g_t:
        return
    h = fr.h(c)
    L = fr.shape.lengths[c]
    fracs, angles = _steering(step)
    wanted = _wanted_length(step, L)
    rays = np.radians(np.arange(0.0, 360.0, 15.0))
    t0, t1 = fr.interval(g_t)[1:]
    holds = [q for q in (0.3, 0.2) if (t1 - t0) > q + 0.12
             and not (xc == c and x0 - 0.02 < (L - q if end == "E_r" else q) < x1 + 0.02)]
    for drawn, tail, held in ((dr, tl, q) for dr in (False, True) for tl in (0.04, 0.025)
                              for q in (None, *holds)):
        if drawn and held is not None:
            continue
        sg = L - tail if end == "E_r" else tail
        k = fr.shape.vertex(c, sg)
        base = None
        hold_v = None
        if held is not None:  # a second hand or a weight holds the terminal part way
            hold_v = fr.shape.vertex(c, L - held if end == "E_r" else held)
            anchors = [hold_v]
            pin = hold_v
        elif drawn:
            got = _drawn_through(fr, c, end, k)
            if got is None:
                continue
            base, pin, _ = got
            anchors = [pin]
        else:
            anchors = [a for a in fr.anchors(c, k) if (a < k if end == "E_r" else a > k)]
            if not anchors:
                continue
            pin = anchors[0]
        src_shape = base if base is not None else fr.shape
        A = src_shape.xy[c][pin]
        ell = abs(k - pin) * h
        skip = _carried_span(fr, c, end, pin, base)
        if base is not None and xc == c and x1 > skip[1] and x0 < skip[2]:
            continue
        reach = fr.lay.ray_reach(A, rays, skip, near=1e-6)
        gpt = fr.shape.xy[c][k]
        for f, s_x, side, f_there, P, v, dirs in _cross_points(fr, move, xc, x0, x1, fracs, angles,
                                                               A if fr.near == "anchor" else gpt):
            for ang, u in dirs:
                depths = (max(0.01, wanted - tail),) if wanted is not None else _depths(fr, P, u, tail, (xc, s_x))[:3]
                for d in depths:
                    dest = P + d * u
                    if fr.lay.region_at(dest) != f_there:
                        continue
                    if fr.lay.clearance(dest + np.outer(np.linspace(0.0, tail, 5), u)).min() < 0.01:
                        continue
                    for th, r_max in sorted(zip(rays, reach), key=lambda t: -t[1])[:8]:
                        e = np.array([math.cos(th), math.sin(th)])

                        def excess(r: float) -> float:
                            W = A + r * e
                            return r + Piece("bezier", g2_quintic(W, e, P, u)).length(24) + d - ell

                        lo_r, hi_r = 0.04, min(ell, r_max - 0.015)
                        if hi_r <= lo_r or excess(lo_r) > 0 or excess(hi_r) < 0:
                            continue  # no turning point uses the rope up (the excess grows with r)
                        for _ in range(16):
                            mid = 0.5 * (lo_r + hi_r)
                            lo_r, hi_r = (mid, hi_r) if excess(mid) < 0 else (lo_r, mid)
                        W = A + hi_r * e
                        start = unit(W - gpt) if float(np.hypot(*(W - gpt))) > 1e-6 else e
                        path = kpo_path(gpt, start, P, u, dest, via=[(W, e)])
                        yield Manipulation("end", c, k, () if hold_v is None else (hold_v,),
                                           tuple(anchors) if hold_v is None else (), end,
                                           "over" if over else "under", path, P, u, dest, (xc, s_x),
                                           {"tail": tail, "position": f, "argument": ang, "depth": d,
                                            "turn_at": round(float(hi_r), 4), "waypoints": 1, "drawn": drawn,
                                            "hold": held},
                                           taut=True, base=base,
                                           moving=skip[1:] if base is not None else None)


def _drawn_through(fr: "_Frame", c: int, end: str, k: int, trail: np.ndarray | None = None,
                   cross: np.ndarray | None = None) -> tuple[object, int, float] | None:
    """The rope as it is when the carried end draws rope through its last crossing.

    Pulling an end slides the rope through the crossing it passed last: the segment
    before that crossing gets shorter and the rope it gives up goes to the end's side.
    Returns the shape the carry starts from (the released rope lies squeezed along the
    terminal segment's old course, between the crossing and the grasp vertex ``k``, for
    the drag to lay out), the new pin just past the crossing, and the length released;
    ``None`` when there is nothing to draw.

    Without ``trail``: the segment pulled straight, from as near the crossing before as
    stays clear of rope -- the most rope, for designing carries (and for the carries
    designed to use it all up). With the carry's ``trail`` (its path sampled as the drag
    samples it) and its ``cross`` point only the rope that path pulls through is drawn: the
    crossing slides while the rope from it to the gripper is taut (up to the cross point;
    past it the rope rests on the strand it crosses and is laid along the path's last leg),
    and the drag lays all of it out. The segment
    gives the rope up by being pulled in towards its chord (it bends nowhere sharply) or,
    where that meets rope, by being pulled straight from where it bends least. ``None`` when
    the path needs no rope drawn (the carry without drawing covers it) or neither way stays
    clear of rope.
    """
    lay, shape = fr.lay, fr.shape
    L, h, n = shape.lengths[c], shape.spacing(c), len(shape.xy[c])
    vs = sorted(lay.visit_s[c])
    rev = end == "E_l"
    if rev:  # work on the reversed rope, arc length from E_r
        vs = sorted(L - x for x in vs)
    if not vs:
        return None
    other = "E_r" if rev else "E_l"
    s_x = vs[-1]
    s_a = vs[-2] if len(vs) >= 2 else (0.0 if (c, other) in fr.fixed else None)
    if s_a is None:
        return None
    X = shape.xy[c]
    index = np.arange(n, dtype=float)
    s_of = (n - 1 - index) * h if rev else index * h  # each vertex's arc length, from the far end

    def pts(s: np.ndarray | float) -> np.ndarray:
        x = np.atleast_1d(np.asarray(s, dtype=float)) / h
        x = (n - 1) - x if rev else x
        return np.column_stack([np.interp(x, index, X[:, 0]), np.interp(x, index, X[:, 1])])

    d = 0.012
    s_0, s_1 = s_a + d, s_x - d  # the segment's rope that can move, clear of both crossings
    s_g = (n - 1 - k) * h if rev else k * h
    if s_1 - s_0 < 0.02 or s_g <= s_x + 0.02:
        return None
    x_pt = pts(s_1)[0]
    lo, hi = (L - s_x, L - s_a) if rev else (s_a, s_x)

    def clear(course: np.ndarray) -> bool:
        return not lay.hits(course, (c, lo, hi))

    def straight(s_q: float) -> np.ndarray:
        """The segment's old course up to ``s_q``, then straight to the crossing."""
        m = max(2, int(math.ceil((s_q - s_0) / h)) + 1)
        return np.vstack([pts(np.linspace(s_0, s_q, m)), x_pt[None]])

    old = pts(np.linspace(s_0, s_1, max(8, int(math.ceil((s_1 - s_0) / h)) + 1)))
    line = old[0] + np.outer(np.linspace(0.0, 1.0, len(old)), old[-1] - old[0])

    def pulled_in(lam: float) -> np.ndarray:
        """The segment's old course moved a fraction ``lam`` of the way to its chord."""
        return (1.0 - lam) * old + lam * line

    def draw(course: np.ndarray) -> tuple[object, int, float]:
        """Lay the segment's rope along ``course`` (from ``s_0`` to the crossing)."""
        arc = _arc(course)
        c_end = s_0 + float(arc[-1])  # arc length where the course meets the old one again
        s_cross = c_end + d  # where the crossing now lies along the rope
        ratio = (s_g - s_x) / (s_g - s_cross)  # the rope past it is squeezed until the carry
        xy = X.copy()
        on_course = (s_of > s_0) & (s_of <= c_end)
        on_near = (s_of > c_end) & (s_of <= s_cross)
        on_old = (s_of > s_cross) & (s_of < s_g)
        xy[on_course] = _at(course, arc, s_of[on_course] - s_0)
        xy[on_near] = pts(s_1 + (s_of[on_near] - c_end))
        xy[on_old] = pts(s_x + (s_of[on_old] - s_cross) * ratio)
        pin = int(math.floor(s_cross / h)) + 1
        pin = n - 1 - pin if rev else pin
        return shape.with_xy(c, xy, shape.upper), pin, (s_1 - s_0) - float(arc[-1])

    most, s_most = None, s_0
    for q in (0.0, 0.25, 0.5, 0.7):  # straighten as much of the segment as stays clear of rope
        s_most = s_0 + q * (s_1 - s_0)
        course = straight(s_most)
        if (s_1 - s_0) - float(_arc(course)[-1]) >= 0.02 and clear(course):
            most = course
            break
    if most is None:
        return None
    if trail is None:
        return draw(most)
    arc = _arc(trail)
    total = float(arc[-1])
    at = int(np.argmin(np.hypot(trail[:, 0] - cross[0], trail[:, 1] - cross[1])))  # the cross point

    def spare(course: np.ndarray, laid: bool = False) -> float:
        """Rope between the pin and the grasp beyond what the carry takes (negative: the
        gripper cannot get there, or the rope would not lie across the target at the cross
        point) or, ``laid``, beyond the chord to the grasp and the whole trail (positive:
        some is left bunched). Until the cross point the rope is taut from the pin, so it
        takes the gripper's farthest distance from there; past it the rope rests on the
        strand it crosses and is laid along the path's last leg."""
        base, pin, _ = draw(course)
        if laid:
            return _unlaid(base, c, k, pin, total)
        A, ell = base.xy[c][pin], abs(k - pin) * h
        far = float(np.hypot(trail[:at + 1, 0] - A[0], trail[:at + 1, 1] - A[1]).max())
        return ell - max(far, float(np.hypot(*(trail[at] - A))) + total - float(arc[at]))

    def boundary(family: Callable[[float], np.ndarray], a: float, b: float, laid: bool = False) -> float:
        """Where between parameters ``a`` (the test fails) and ``b`` (it holds) the carry
        starts reaching (or, ``laid``, leaving rope bunched); the side where it holds."""
        for _ in range(30):
            mid = 0.5 * (a + b)
            sp = spare(family(mid), laid)
            a, b = (a, mid) if (sp <= 0.0 if laid else sp >= 0.0) else (mid, b)
        return b

    if spare(most) < 0.0:
        return draw(most)  # all there is to draw does not reach: the drag will tell
    if spare(old) >= 0.0:
        return None  # the carry needs no rope drawn
    if spare(pulled_in(1.0)) >= 0.0:  # pulled in just enough: no sharp bend anywhere
        course = pulled_in(boundary(pulled_in, 0.0, 1.0))
        if clear(course):
            return draw(course)
    # else pulled straight: anything from what the carry takes to laid along the whole trail
    # leaves none bunched; the rope leaves its old course where that bends least towards the
    # crossing (a sharp bend there would be pulled out: the rope is taut)
    s_hi = boundary(straight, s_1 - 1e-6, s_most)
    s_lo = s_most if spare(most, True) <= 0.0 else boundary(straight, s_most, s_hi, laid=True)

    def bend(s: float) -> float:
        a_pt = pts(s)[0]
        t_old, t_ch = a_pt - pts(s - h)[0], x_pt - a_pt
        cos = t_old @ t_ch / max(1e-12, float(np.hypot(*t_old) * np.hypot(*t_ch)))
        return float(np.arccos(np.clip(cos, -1.0, 1.0)))

    for s in sorted(np.linspace(s_lo, s_hi, 9), key=lambda s: bend(float(s))):
        course = straight(float(s))
        if clear(course):
            return draw(course)
    return None


def _end_candidates(fr: _Frame, move: Move, step) -> Iterator[Manipulation]:
    """CO_IV: carry the end across the target segment (KPO's Cross move).

    Cross points the anchor cannot see from inside the end's face are left out
    (the rope pulled tight from the anchor would cut across other strands), and
    so are destinations the anchor's chord reaches across anything but the target.
    Deeper destinations come first: they leave the most rope beyond the new
    crossing for the moves to come. Carries that draw rope through the end's last
    crossing first (:func:`_drawn_through`) come after the others, or before them in a
    search with ``drawn_first``.
    """
    raw = move.raw
    c, end = raw.end
    over = bool(raw.over)
    dg = fr.lay.state.diagram
    g_t = dg.end_segment(c, end)
    tc, t0, t1 = fr.interval(g_t)
    xc, x0, x1 = fr.interval(raw.segments[0])
    h = fr.h(c)
    L = fr.shape.lengths[c]
    own = xc == c and raw.segments[0] == g_t  # the end is laid across its own terminal segment
    holds_for: dict[float, tuple[int, float, float]] = {}
    if own:  # hold the terminal part way: the end curls back across the part behind the hold
        for q in (0.55, 0.4, 0.7):
            s_h = x0 + q * (x1 - x0) if end == "E_r" else x1 - q * (x1 - x0)
            lo_x, hi_x = (x0, s_h - 0.04) if end == "E_r" else (s_h + 0.04, x1)
            if hi_x - lo_x > 0.05:
                holds_for[q] = (fr.shape.vertex(c, s_h), lo_x, hi_x)
    else:
        holds_for[0.0] = (-1, x0, x1)
        # a long terminal segment may be held part way (a second hand or a weight): only
        # the rope beyond the hold follows the gripper, the rest stays where it lies
        for q in (0.3, 0.2):
            s_h = L - q if end == "E_r" else q
            if (t1 - t0) > q + 0.12 and not (xc == c and x0 - 0.02 < s_h < x1 + 0.02):
                holds_for[-q] = (fr.shape.vertex(c, s_h), x0, x1)
    fracs, angles = _steering(step)
    wanted = _wanted_length(step, L)
    for depth, tail, hq in ((dp, tl, q) for dp in ((0, 1) if fr.drawn_first else (1, 0))
                            for tl in _TAILS for q in holds_for):
        hold, x0, x1 = holds_for[hq]
        if own and depth != 1:
            continue
        tail = min(tail, 0.4 * (t1 - t0))
        if tail < 2 * h:
            continue
        sg = L - tail if end == "E_r" else tail
        k = fr.shape.vertex(c, sg)
        base = None
        if depth == 0:  # draw rope through the last crossing first
            drawn = _drawn_through(fr, c, end, k)
            if drawn is None:
                continue
            base, pin, _ = drawn
            anchors = [pin]
        else:
            anchors = [a for a in fr.anchors(c, k, depth) if (a < k if end == "E_r" else a > k)]
        if own or hq < 0:
            if depth != 1:
                continue
            anchors = [hold]
        src = base if base is not None else fr.shape
        gpt = fr.shape.xy[c][k]
        out_dir = fr.shape.tangent(c, sg) * (1 if end == "E_r" else -1)
        origin = src.xy[c][anchors[0]] if anchors else None
        # the straightened segment (drawn through) moved too: the span looks past it
        skip = _carried_span(fr, c, end, anchors[0] if anchors else None, base)
        if base is not None and xc == c and x1 > skip[1] and x0 < skip[2]:
            continue  # the segment to cross is the one drawn straight
        reach = abs(k - anchors[0]) * h if anchors else math.inf
        near = origin if fr.near == "anchor" and origin is not None else gpt
        points = 0
        for f, s_x, side, f_there, P, v, dirs in _cross_points(fr, move, xc, x0, x1, fracs, angles, near):
            points += 1
            n_in = side * _perp(v)  # from the target into the end's face
            if origin is not None and not own:
                if float(np.hypot(*(P - origin))) > reach:
                    fr.drop("far")
                    continue
                if fr.lay.chord_hits(origin, (P + 0.004 * n_in)[None], skip, near=1e-6)[0]:
                    fr.drop("hidden")
                    continue  # the anchor does not see the cross point
            routes: list | None = None
            for ang, u in dirs:
                depths = (max(0.01, wanted - tail),) if wanted is not None else _depths(fr, P, u, tail, (xc, s_x))
                good = []
                stage = 0  # how far the best destination got: face, room, reach, the anchor's chord
                for d in depths:
                    dest = P + d * u
                    if fr.lay.region_at(dest) != f_there:
                        continue
                    land = dest + np.outer(np.linspace(0.0, tail, 5), u)
                    if fr.lay.clearance(land).min() < 0.01:
                        stage = max(stage, 1)
                        continue
                    if origin is not None:
                        if float(np.hypot(*(dest - origin))) > reach:
                            stage = max(stage, 2)
                            continue
                        if own:
                            good.append((d, dest))
                            if len(good) == 2:
                                break
                            continue
                        hs = fr.lay.chord_hits(origin, dest[None], skip, near=1e-6)[0]
                        if len(hs) != 1 or hs[0][0] != xc or not (x0 <= hs[0][1] <= x1):
                            stage = 3
                            continue
                    good.append((d, dest))
                    if len(good) == 2:
                        break
                if not good:
                    fr.drop(("landing_face", "landing_room", "landing_reach", "landing_chord")[stage])
                    continue
                if routes is None:
                    routes = [(start, ()) for start in _starts(out_dir, P - gpt)]
                    if origin is not None and not own:
                        for hug in (0.6, 0.35):
                            via = _fan_route(fr, origin, gpt, P + 0.04 * n_in, skip, hug)
                            if via and float(np.hypot(*(via[0][0] - gpt))) > 1e-6:
                                routes.append((unit(via[0][0] - gpt), tuple(via)))
                for d, dest in good:
                    for start, via in routes:
                        path = kpo_path(gpt, start, P, u, dest, via=via)
                        held = own or hq < 0
                        for b_, a_, piled in _draws(fr, c, end, k, path, P, base, anchors):
                            yield Manipulation("end", c, k, (hold,) if held else (),
                                               tuple(a for a in a_ if not held), end,
                                               "over" if over else "under", path, P, u, dest, (xc, s_x),
                                               {"tail": tail, "position": f, "argument": ang, "depth": d,
                                                "drawn": depth == 0, "waypoints": len(via), "hold": hq,
                                                "piled": piled},
                                               own=own, base=b_,
                                               moving=skip[1:] if b_ is not None else None)
        if not points:
            fr.drop("no_cross_point")


def _draws(fr: "_Frame", c: int, end: str, k: int, path, cross: np.ndarray, most, anchors: list[int]
           ) -> Iterator[tuple[object, list[int], float]]:
    """The starts of one carry: ``(shape, anchors, rope left piled)``. Without drawing
    (``most`` is ``None``): the layout as it is. Drawing rope through the end's last
    crossing: first only what the path pulls through (:func:`_drawn_through`), then, when
    that is more, all the segment gives up (``most``, pin ``anchors[0]``). The path lays out
    only part of that; the rest stays piled on the end's old course (the ``piled`` metres,
    reported in the IR) until a later carry lays it out."""
    if most is None:
        yield None, anchors, 0.0
        return
    trail = path.sample(fr.h(c) / 3.0)[0]  # as the drag samples it
    fit = _drawn_through(fr, c, end, k, trail, cross)
    if fit is not None:
        yield fit[0], [fit[1]], 0.0
    piled = _unlaid(most, c, k, anchors[0], float(_arc(trail)[-1]))
    if fit is None or piled > PILED:
        yield most, anchors, round(max(0.0, piled), 4)


def _unlaid(shape, c: int, k: int, pin: int, trail: float) -> float:
    """Rope between ``pin`` and the grasp ``k`` beyond the chord from the pin to the grasp and
    a ``trail`` that long: what a carry along it leaves piled (negative: none)."""
    A = shape.xy[c][pin]
    return abs(k - pin) * shape.spacing(c) - float(np.hypot(*(shape.xy[c][k] - A))) - trail


#: rope (m) a carry may leave piled before its alternative that piles it counts as another start
PILED = 0.01


def _bight_candidates(fr: _Frame, move: Move, step) -> Iterator[Manipulation]:
    """CO_II: lift a bight of one strand and put it down across the other.

    A leg tied to an anchor hangs straight from the gripper to where it leaves its
    old course (:func:`.rope_model.leave_point`), so the legs follow from where the
    gripper ends: destinations are kept only when each tied leg's straight stretch
    crosses the other strand once and nothing else, and the legs do not cross.
    A leg ending at a free end trails along the path, across the strand where the
    gripper crossed it. The two segments may be one: the bight is then laid across a part of
    its own segment that its legs leave where it lies (at least :data:`FOLD_GAP` away).
    """
    from .rope_model import leave_point

    raw = move.raw
    a, b = raw.segments
    folded = a == b  # a bight of a segment laid across another part of the same segment
    dg = fr.lay.state.diagram
    movable = move.source.movable
    # the planned crossings put ``a`` on top: carry it over ``b`` (front), or ``b`` under it (rear)
    options = []  # (moved segment, crossed segment, level)
    for moved, crossed, level in ((a, b, "over"), (b, a, "under")):
        if movable[dg.segment(moved).component]:
            options.append((moved, crossed, level))
    fracs, _ = _steering(step)
    for moved, crossed, level in options:
        mc, m0, m1 = fr.interval(moved)
        xc, x0, x1 = fr.interval(crossed)
        shared = shared_faces(dg, moved, crossed)
        h = fr.h(mc)
        X = fr.shape.xy[mc]
        for fa in (0.5, 0.35, 0.65, 0.2, 0.8):
            sg = m0 + fa * (m1 - m0)
            k = fr.shape.vertex(mc, sg)
            anchors = fr.anchors(mc, k)
            if k in anchors:
                continue
            lo = max((p for p in anchors if p < k), default=None)
            hi = min((p for p in anchors if p > k), default=None)
            if lo is None and hi is None:
                continue  # no leg tied down: that strand is carried by its end (another family)
            gpt = X[k]
            for fb, s_x, side, f_here, f_there, P, v in _crossing_sides(fr, xc, x0, x1, fracs, gpt, 0.015):
                if folded and abs(s_x - sg) < 2 * FOLD_GAP:
                    continue
                if f_here in shared:
                    for ang in (90.0, 65.0, 115.0, 45.0, 135.0):
                        u = math.cos(math.radians(ang)) * v - side * math.sin(math.radians(ang)) * _perp(v)
                        for d in BIGHT_DEPTHS:
                            dest = P + d * u
                            if fr.lay.region_at(dest) != f_there:
                                continue
                            legs, lo_s, hi_s = [], 0.0, fr.shape.lengths[mc]
                            # folded towards a free end: that leg hangs too (friction keeps the rope
                            # beyond it, the part to cross, where it lies)
                            hang = None
                            if folded and (lo if s_x < sg else hi) is None:
                                hang = "E_l" if s_x < sg else "E_r"
                            try:
                                for towards, pin in (("E_l", lo), ("E_r", hi)):
                                    if pin is None and hang == towards:
                                        pin = 0 if towards == "E_l" else len(X) - 1  # the free end
                                    if pin is None:
                                        continue
                                    step_ = -1 if pin < k else 1
                                    sig, q = leave_point(X[k:pin + step_:step_] if step_ > 0 else X[k:pin - 1 if pin > 0 else None:-1],
                                                         h, dest)
                                    legs.append(q)
                                    if step_ < 0:
                                        lo_s = k * h - sig
                                    else:
                                        hi_s = k * h + sig
                            except RopeTaut:
                                continue
                            if lo is None and hang != "E_l":
                                lo_s = 0.0
                            if hi is None and hang != "E_r":
                                hi_s = fr.shape.lengths[mc]
                            if folded and lo_s - FOLD_GAP <= s_x <= hi_s + FOLD_GAP:
                                continue  # the part to cross would be lifted with the bight
                            skip = (mc, lo_s - 1e-6, hi_s + 1e-6)
                            ok = True
                            for q in legs:
                                hs = fr.lay.chord_hits(q, dest[None], skip, near=1e-6)[0]
                                if len(hs) != 1 or hs[0][0] != xc or not (x0 <= hs[0][1] <= x1):
                                    ok = False
                                    break
                            if not ok:
                                continue
                            approach = P - u * 0.5 * float(np.hypot(*(P - gpt)))
                            start = unit(approach - gpt) if np.hypot(*(approach - gpt)) > 1e-6 else u
                            path = kpo_path(gpt, start, P, u, dest)
                            yield Manipulation("bight", mc, k, (), tuple(anchors), None, level,
                                               path, P, u, dest, (xc, s_x),
                                               {"position": fb, "grasp": fa, "argument": ang, "depth": d},
                                               hang=hang, moving=(lo_s, hi_s) if folded else None)


#: for a bight laid across its own segment: the rope it is laid across stays this far (m) from the
#: lifted part (its legs' leave points)
FOLD_GAP = 0.03
#: how far (m) beyond the strand it crosses a bight's apex is put down (along the direction of
#: the carry, 45-135 degrees to that strand)
BIGHT_DEPTHS = (0.03, 0.05, 0.08)


def _double_candidates(fr: _Frame, move: Move, step) -> Iterator[Manipulation]:
    """CO_II with a strand that ends free: drag its end across the other strand and
    back (the rope behind the end crosses it twice, in the order the path does)."""
    raw = move.raw
    a, b = raw.segments
    dg = fr.lay.state.diagram
    source = move.source
    for moved, crossed, level in ((a, b, "over"), (b, a, "under")):
        mc = dg.segment(moved).component
        if not source.movable[mc] or not dg.is_terminal(moved):
            continue
        idx = dg.segment(moved).index
        ends = [e for e, ok in (("E_r", idx == len(source.word[mc])), ("E_l", idx == 0))
                if ok and (mc, e) not in fr.fixed]
        for end in ends:
            yield from _double_end(fr, moved, crossed, level, mc, end, shared_faces(dg, moved, crossed))


def shared_faces(dg, a: int, b: int) -> set[int]:
    """Regions both segments bound (the outer faces of separate parts are one region)."""
    return {dg.region(f) for f in dg.faces_of_segment(a)} & {dg.region(f) for f in dg.faces_of_segment(b)}


def _double_end(fr: _Frame, moved: int, crossed: int, level: str, mc: int, end: str,
                shared: set[int]) -> Iterator[Manipulation]:
    """The path crosses the target segment twice. Either the end is carried (the rope
    behind it, tied to its anchor, is laid across twice) or a point inside the strand
    is, and the free rope beyond it trails across twice. Candidates whose rope would
    not reach are left out before any drag."""
    c0, m0, m1 = fr.interval(moved)
    xc, x0, x1 = fr.interval(crossed)
    L = fr.shape.lengths[mc]
    toward = 1 if end == "E_r" else -1
    splits = (0.45, 0.35, 0.55) if moved == crossed else (None,)
    for split in splits:
        if split is not None:  # the end's own segment: cross the part nearer the other end
            sp = m0 + split * (m1 - m0) if end == "E_r" else m1 - split * (m1 - m0)
            x0, x1 = (m0, sp - 0.03) if end == "E_r" else (sp + 0.03, m1)
            hold_s = sp + 0.02 * toward
            free0 = hold_s  # the moved part starts at the hold
        else:
            hold_s, free0 = None, (m0 if end == "E_r" else m1)
        grips = [("carry", 0.04), ("carry", 0.025)] + [("trail", q) for q in (0.15, 0.3)]
        for how, q in grips:
            if how == "carry":
                sg = L - q if end == "E_r" else q
            else:  # the grasp part-way along the moved part, the rest trails behind
                sg = free0 + toward * q * abs((L if end == "E_r" else 0.0) - free0)
            k = fr.shape.vertex(mc, sg)
            holds = [fr.shape.vertex(mc, hold_s)] if hold_s is not None else []
            if any(hp == k for hp in holds):
                continue
            anchors = [p for p in fr.anchors(mc, k) if p not in holds]
            pins = sorted(set(holds) | set(anchors))
            behind = [p for p in pins if (p < k if end == "E_r" else p > k)]
            rope_behind = abs(k - behind[-1 if end == "E_r" else 0]) * fr.h(mc) if behind else math.inf
            rope_ahead = abs((L if end == "E_r" else 0.0) - k * fr.h(mc))
            gpt = fr.shape.xy[mc][k]
            out_dir = fr.shape.tangent(mc, sg) * toward
            pairs = ((0.75, 0.9), (0.9, 0.75), (0.6, 0.85), (0.85, 0.6), (0.5, 0.75), (0.75, 0.5),
                     (0.3, 0.6), (0.6, 0.3))
            for f1, f2 in pairs:
                s1, s2 = x0 + f1 * (x1 - x0), x0 + f2 * (x1 - x0)
                l1, r1, P1, v1, room1 = fr.side_faces(xc, s1, 0.015)
                l2, r2, P2, v2, room2 = fr.side_faces(xc, s2, 0.015)
                if min(room1, room2) < 0.015:
                    continue
                for side in (1, -1):
                    here1, there1 = (l1, r1) if side == 1 else (r1, l1)
                    here2, there2 = (l2, r2) if side == 1 else (r2, l2)
                    if here1 not in shared or here2 != here1 or there1 != there2:
                        continue
                    u1 = -side * _perp(v1)
                    u2 = side * _perp(v2)
                    for d in (0.06, 0.04):
                        dest = P2 + d * u2
                        if fr.lay.region_at(dest) != here1:
                            continue
                        if how == "carry" and fr.lay.clearance(dest + np.outer(np.linspace(0.0, q, 5), u2)).min() < 0.01:
                            continue
                        for start in _starts(out_dir, P1 - gpt):
                            path = kpo_path(gpt, start, P2, u2, dest, via=[(P1, u1)])
                            pts, _, arc = path.sample(0.01)
                            i1 = int(np.argmin(np.hypot(*(pts - P1).T)))
                            laid = float(arc[-1] - arc[i1]) + 0.03  # rope that must lie along the trail
                            if how == "carry" and behind:
                                pin_pt = fr.shape.xy[mc][behind[-1 if end == "E_r" else 0]]
                                if laid + float(np.hypot(*(pts[max(0, i1 - 3)] - pin_pt))) > rope_behind:
                                    continue
                            if how == "trail" and laid > rope_ahead:
                                continue
                            yield Manipulation("end" if how == "carry" else "bight", mc, k, tuple(holds),
                                               tuple(anchors), end if how == "carry" else None, level, path,
                                               P2, u2, dest, (xc, s2),
                                               {"grasp": how, "at": q, "first": f1, "second": f2, "depth": d,
                                                "split": split},
                                               passes=2)


def _loop_candidates(fr: _Frame, move: Move, step) -> Iterator[Manipulation]:
    """CO_I on a strand with a free end: grasp the rope just before the kink and lead the
    gripper up, round a small loop and back across its own first stretch. The free part
    beyond the grasp trails along the path and lays the loop; the part on the other
    side hangs back to where it leaves its old course. The rope laid last (nearest the
    gripper) lies on top, so a loop carried over has its first visit upper when the
    free part is the later one."""
    raw = move.raw
    g = raw.segments[0]
    c, s0, s1 = fr.interval(g)
    dg = fr.lay.state.diagram
    comp = move.source.word[c]
    first_over = bool(raw.over)
    at = step.at if step is not None and step.at is not None else 0.5
    for free, toward in (("E_r", 1), ("E_l", -1)):
        seg_end = len(comp) if free == "E_r" else 0
        if dg.segment(g).index != seg_end or (c, free) in fr.fixed:
            continue
        # the part nearest the gripper is the earlier one when the free part is E_r's
        level = "over" if first_over == (free == "E_r") else "under"
        # the loop's rope is about 1.5 pi rho + 1.6 rho + 0.035 (see ``length`` below)
        asked = ()
        if step is not None and step.size is not None:
            asked = (min(0.12, max(0.015, (step.size * fr.shape.lengths[c] - 0.035) / (1.5 * math.pi + 1.6))),)
        for rho in (*asked, 0.04, 0.03, 0.05, 0.022):
            e = 0.035 if rho > 0.025 else 0.025
            for d in (0.04, 0.03, 0.022):
                length = e + 1.5 * math.pi * rho + 1.6 * rho + d  # about the path's length
                s_mid = s0 + at * (s1 - s0)
                sg = s_mid - toward * 0.5 * length
                far = s1 if free == "E_r" else s0
                if not (s0 + 0.02 < sg < s1 - 0.02) or abs(far - sg) < length + 0.03:
                    continue
                k = fr.shape.vertex(c, sg)
                anchors = [a for a in fr.anchors(c, k) if (a < k if free == "E_r" else a > k)]
                holds = ()
                gpt = fr.shape.xy[c][k]
                t = fr.shape.tangent(c, sg) * toward  # along the free part
                for sigma in (1, -1):
                    n = sigma * _perp(t)

                    def at_(x: float, y: float) -> np.ndarray:
                        return gpt + x * t + y * n

                    via = [(at_(0.0, e), n), (at_(-rho, e + rho), n), (at_(0.0, e + 2 * rho), t),
                           (at_(rho, e + rho), -n)]
                    X = at_(0.0, 0.5 * e)
                    u = unit(-t + 0.15 * n)
                    dest = X + d * u
                    path = kpo_path(gpt, n, X, u, dest, via=via)
                    yield Manipulation("loop", c, k, holds, tuple(anchors), None, level, path, X, u, dest,
                                       (c, sg), {"free": free, "radius": rho, "position": at, "turn": sigma,
                                                 "depth": d}, passes=0, hang="E_l" if free == "E_r" else "E_r")


#: a swung kink's middle (the language's ``at``) lies about this many grasp distances past the
#: held point, towards the grasp (measured 0.40-0.52 on the overhand's swung loops, grasp 0.08 and
#: 0.1 m from the held point; with it, loops asked `at` 0.3-0.7 land 0.009 past it)
MIDDLE_PAST_HELD = 0.45


def _swing_candidates(fr: _Frame, move: Move, step) -> Iterator[Manipulation]:
    """CO_I: hold the rope at the kink and swing the part beyond round the held point."""
    raw = move.raw
    g = raw.segments[0]
    c, s0, s1 = fr.interval(g)
    first_over = bool(raw.over)
    aimed = step is not None and step.at is not None
    if aimed:
        positions = (step.at, step.at - 0.1, step.at + 0.1)
    else:  # nearer a fixed end first: the free part keeps the rope the later steps work with
        lean = -1 if (c, "E_l") in fr.fixed else 1 if (c, "E_r") in fr.fixed else 0
        positions = tuple(0.5 + lean * q for q in (0.2, 0.1, 0.0, 0.3)) if lean else (0.5, 0.4, 0.6, 0.3, 0.7)
    for moved_side, level in (("next", "under" if first_over else "over"),
                              ("prev", "over" if first_over else "under")):
        for frac in positions:
            for r in (0.08, 0.1, 0.06, 0.13):
                sign_dir = 1 if moved_side == "next" else -1
                sH = s0 + frac * (s1 - s0) - (sign_dir * MIDDLE_PAST_HELD * r if aimed else 0.0)
                sG = sH + sign_dir * r
                if not (s0 + 0.02 < sH < s1 - 0.02) or not (0 < sG < fr.shape.lengths[c]):
                    continue
                q = 0.9
                rho = 0.9 * q * r
                s_x = sH - sign_dir * rho  # where the swung rope lands on the held side
                if not (s0 + 0.015 < s_x < s1 - 0.015):
                    continue
                H = fr.shape.vertex(c, sH)
                k = fr.shape.vertex(c, sG)
                if H == k:
                    continue
                anchors = fr.anchors(c, k)
                if (c, "E_l" if moved_side == "prev" else "E_r") in fr.fixed and not any(
                        (a < k) if moved_side == "prev" else (a > k) for a in anchors):
                    anchors.append(0 if moved_side == "prev" else fr.n(c) - 1)
                pH = fr.shape.xy[c][H]
                t = fr.shape.tangent(c, sH) * sign_dir  # from the held point towards the grasp
                for sigma in (1, -1):
                    n = sigma * _perp(t)
                    Rw = q * r
                    via = []
                    for deg in (45.0, 90.0, 135.0):
                        ang = math.radians(deg)
                        via.append((pH + Rw * (math.cos(ang) * t + math.sin(ang) * n),
                                    -math.sin(ang) * t + math.cos(ang) * n))
                    X = pH - rho * t
                    gpt = fr.shape.xy[c][k]
                    for beta in (90.0, 60.0, 40.0):
                        b = math.radians(180.0 + beta)
                        dest = pH + Rw * (math.cos(b) * t + math.sin(b) * n)
                        u = unit(dest - X)
                        path = kpo_path(gpt, unit(n - 0.6 * t), X, u, dest, via=via)
                        yield Manipulation("swing", c, k, (H,), tuple(a for a in anchors if a != H), None, level,
                                           path, X, u, dest, (c, s_x),
                                           {"moved": moved_side, "radius": r, "position": frac, "turn": sigma,
                                            "overshoot": beta})


def _curl(n: int, length: float, sigma: int, k: float = 0.8) -> np.ndarray:
    """``n + 1`` points of a curl of rope ``length`` in a local frame (x along the rope,
    y to its left): the heading turns a full turn, slowly at both ends and fast in the
    middle (theta = 2 pi (v - k sin(2 pi v) / 2 pi)), so the way out passes back across
    the way in and the curve ends on the x axis, heading along it again."""
    v = np.linspace(0.0, 1.0, n + 1)
    theta = sigma * 2.0 * math.pi * (v - k * np.sin(2.0 * math.pi * v) / (2.0 * math.pi))
    mid = 0.5 * (theta[1:] + theta[:-1])
    steps = (length / n) * np.column_stack([np.cos(mid), np.sin(mid)])
    return np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])


@lru_cache(maxsize=1)
def _curl_loop_fraction() -> float:
    """The part of a curl's rope (:func:`_curl`) between its self-crossing's two visits."""
    n = 200
    i, j, _ = _self_cross(_curl(n, 1.0, 1))
    return (j - i) / n


def _self_cross(pts: np.ndarray) -> tuple[int, int, np.ndarray] | None:
    """The first self-crossing of a polyline (by its earlier edge, then the later one):
    ``(edge i, edge j > i + 1, point)``, from the topology core's projection."""
    found = [(min(x.a[1], x.b[1]), max(x.a[1], x.b[1]), x.point) for x in crossings([pts])]
    if not found:
        return None
    i, j, p = min(found, key=lambda t: (t[0], t[1]))
    return i, j, np.asarray(p, dtype=float)


def _twist_candidates(fr: _Frame, move: Move, step) -> Iterator[Manipulation]:
    """CO_I from the front: grasp the rope where the loop's apex will be, lift it, carry it
    to the apex and turn the gripper half a turn (T3 + R3 + T2, Wakamatsu's loop from
    above): the legs cross below the gripper as it lays the rope down, and the rope on the
    free side is drawn in along its own course. The leg held higher lies on top; the
    loop's handedness then fixes the sign: both are tried and the projection decides."""
    raw = move.raw
    g = raw.segments[0]
    c, s0, s1 = fr.interval(g)
    comp = move.source.word[c]
    dg = fr.lay.state.diagram
    first_over = bool(raw.over)
    L = fr.shape.lengths[c]
    h = fr.h(c)
    X = fr.shape.xy[c]
    at = (step.at,) if step is not None and step.at is not None else (0.5, 0.35, 0.65, 0.25, 0.75)
    for free in ("E_r", "E_l"):
        if (c, free) in fr.fixed:
            continue
        seg_end = len(comp) if free == "E_r" else 0
        # the rope drawn in slides along its course: only where no crossing lies beyond the loop
        if dg.segment(g).index != seg_end:
            continue
        # rope in the curl (a loop 7-10 cm across takes 0.3-0.47 m, and draws the free side in
        # by about two thirds of that: rope the later steps need)
        # the loop (rope between the crossing's visits) is a fixed part of the curl's rope
        asked = ((step.size * L / _curl_loop_fraction(),) if step is not None and step.size is not None
                 else ())
        for length in (*asked, 0.377, 0.471, 0.302):
            m = max(8, int(round(length / h)))
            length = m * h
            for frac in at:
                s_mid = s0 + frac * (s1 - s0)
                s_a = s_mid - 0.5 * length
                if s_a < s0 + 0.03 or s_a + length > s1 - 0.03:
                    continue
                if free == "E_r" and L - (s_a + length) < 0.08 or free == "E_l" and s_a < 0.08:
                    continue
                for sigma in (1, -1):
                    new = _twisted(X, h, s_a, m, sigma, free)
                    if new is None:
                        continue
                    xy, (ia, ib), cross_pt = new
                    # the gripper holds the curl's apex, whose rope turns right round (R3 by half a
                    # turn); held a little towards the strand that is to lie on top, which it lifts
                    # higher (the part nearer the gripper lies down last)
                    apex = (ia + ib) // 2
                    kk = apex - 2 if first_over else apex + 2
                    gpt_old, gpt_new = X[kk], xy[kk]
                    t_new = unit(xy[min(kk + 1, len(xy) - 1)] - xy[max(kk - 1, 0)])
                    d = gpt_new - gpt_old
                    start = unit(d) if float(np.hypot(*d)) > 1e-6 else t_new
                    cross = gpt_new - 0.01 * t_new
                    if float(np.hypot(*(cross - gpt_old))) < 1e-4:
                        cross = gpt_new - 0.02 * t_new
                    path = kpo_path(gpt_old, start, cross, t_new, gpt_new)
                    level = "over"
                    yield Manipulation("twist", c, kk, (), (), None, level, path, cross_pt, t_new, gpt_new,
                                       (c, s_mid), {"free": free, "length": length, "position": frac,
                                                    "turn": sigma}, passes=-1, result=xy)


def _twisted(X: np.ndarray, h: float, s_a: float, m: int, sigma: int, free: str
             ) -> tuple[np.ndarray, tuple[int, int], np.ndarray] | None:
    """The polyline after a curl of ``m`` links starting at ``s_a`` (towards ``free``),
    the vertex indices next to its crossing on the way in and out, and the crossing point."""
    pts = X if free == "E_r" else X[::-1]
    n = len(pts)
    ia = int(round((s_a if free == "E_r" else (n - 1) * h - s_a - m * h) / h))
    if ia < 1 or ia + m >= n - 2:
        return None
    t = unit(pts[ia + 1] - pts[ia - 1])
    nrm = _perp(t)
    local = _curl(m, m * h, sigma)
    loop = pts[ia] + local[:, :1] * t + local[:, 1:] * nrm
    shift = loop[-1] - pts[ia]
    rest = pts[ia + 1:n - m] + shift  # material beyond the curl: its old course, drawn in
    out = np.vstack([pts[:ia], loop, rest])
    if len(out) != n:
        return None
    hit = _self_cross(loop)
    if hit is None:
        return None
    i, j, p = hit
    a, b = ia + i, ia + j + 1
    if free == "E_l":
        out = out[::-1]
        a, b = n - 1 - b, n - 1 - a
    return out.copy(), (a, b), p


def _interleave(*gens: Iterator[Manipulation]) -> Iterator[Manipulation]:
    """Take from each family in turn, so one family's many misses do not hide another."""
    live = [_guarded(g) for g in gens]
    while live:
        for g in list(live):
            try:
                yield next(g)
            except StopIteration:
                live.remove(g)


def _guarded(gen: Iterator[Manipulation]) -> Iterator[Manipulation]:
    """A family's candidates until it meets rope it cannot measure (a link folded to a point:
    ``ValueError`` from a tangent): that family ends there, the search goes on."""
    try:
        yield from gen
    except ValueError:
        return


def _co2_candidates(fr: _Frame, move: Move, step) -> Iterator[Manipulation]:
    a, b = move.raw.segments
    if a == b:  # across its own segment: its end carried across and back, else a bight of it laid
        # across a part that bends round (a straight part's bight legs cannot cross it)
        yield from _double_candidates(fr, move, step)
        yield from _bight_candidates(fr, move, step)
    else:
        yield from _interleave(_double_candidates(fr, move, step), _bight_candidates(fr, move, step))


def _co1_candidates(fr: _Frame, move: Move, step) -> Iterator[Manipulation]:
    yield from _interleave(_loop_candidates(fr, move, step), _swing_candidates(fr, move, step))
    # last: a twist draws the free end in, which leaves the least rope for the moves to come
    yield from _twist_candidates(fr, move, step)


def _strand_candidates(fr: _Frame, move: Move, step) -> Iterator[Manipulation]:
    """CO_IV with the end passing under a strand, done from the front: lay a bight of that
    strand over the end's tip instead (Wakamatsu allows grasping next to the target point).

    The gripper takes the strand, carries it past the tip and puts it down; the bight's
    legs hang from the gripper (:func:`.rope_model.leave_point`), so a destination is
    kept only when the end's terminal segment crosses exactly one leg, once, and the legs
    cross nothing else.
    """
    from .rope_model import leave_point

    raw = move.raw
    if raw.over:
        return  # the end goes over: carrying the end is the front action
    c, end = raw.end
    g_x = raw.segments[0]
    dg = fr.lay.state.diagram
    xc, x0, x1 = fr.interval(g_x)
    g_t = dg.end_segment(c, end)
    tc, t0, t1 = fr.interval(g_t)
    if not move.source.movable[xc] or (xc == c and g_x == g_t):
        return
    L = fr.shape.lengths[c]
    tip = fr.shape.point(c, L if end == "E_r" else 0.0)
    t = fr.shape.tangent(c, L - 0.01 if end == "E_r" else 0.01) * (1 if end == "E_r" else -1)
    nrm = _perp(t)
    h = fr.h(xc)
    X = fr.shape.xy[xc]
    for depth, fa in ((d_, f_) for d_ in (1, 2) for f_ in _nearest(fr, (0.5, 0.35, 0.65, 0.2, 0.8, 0.1, 0.9),
                                                                    xc, x0, x1, tip)):
        sg = x0 + fa * (x1 - x0)
        k = fr.shape.vertex(xc, sg)
        # depth 2: the strand slides through the nearest crossing on either side (longer legs)
        anchors = fr.anchors(xc, k, depth)
        if k in anchors or (depth == 2 and anchors == fr.anchors(xc, k, 1)):
            continue
        lo = max((p for p in anchors if p < k), default=None)
        hi = min((p for p in anchors if p > k), default=None)
        if lo is None or hi is None:
            continue  # both legs must be tied down for the bight to stay open
        gpt = X[k]
        for ahead, side in ((a_, s_) for a_ in (0.03, 0.05, 0.08, 0.018) for s_ in (0.0, 0.025, -0.025, 0.05, -0.05)):
            dest = tip + ahead * t + side * nrm
            if fr.lay.clearance(dest[None])[0] < 0.008:
                continue
            try:
                s_lo, q_lo = leave_point(X[k:lo - 1 if lo > 0 else None:-1], h, dest)
                s_hi, q_hi = leave_point(X[k:hi + 1], h, dest)
            except RopeTaut:
                continue
            skip = (xc, k * h - s_lo - 1e-6, k * h + s_hi + 1e-6)
            term = []
            ok = True
            for q in (q_lo, q_hi):
                hs = fr.lay.chord_hits(q, dest[None], skip, near=1e-6)[0]
                on_term = [x for x in hs if x[0] == c and t0 <= x[1] <= t1]
                if len(hs) != len(on_term):
                    ok = False
                    break
                term.append(len(on_term))
            if not ok or sorted(term) != [0, 1]:  # (two legs from one point cannot cross each other)
                continue
            start = unit(dest - gpt) if float(np.hypot(*(dest - gpt))) > 1e-6 else t
            path = kpo_path(gpt, start, dest, unit(dest - gpt) if float(np.hypot(*(dest - gpt))) > 1e-6 else t,
                            dest + 0.005 * t)
            yield Manipulation("bight", xc, k, (), tuple(anchors), None, "over", path, dest, t, dest + 0.005 * t,
                               (c, L if end == "E_r" else 0.0),
                               {"strand": True, "grasp": fa, "ahead": ahead, "side": side, "depth": depth},
                               passes=-1)


def _strand_end_candidates(fr: _Frame, move: Move, step) -> Iterator[Manipulation]:
    """CO_IV with the end passing under a strand that ends free, done from the front: carry the
    strand's own end over the first end's terminal segment instead. The crossing made is the
    same (the strand over the end's terminal segment), so is the state; the gripper only ever
    passes rope over rope. The recipe's `at`/`angle`/`length` describe the other end's carry
    and are not applied to this one."""
    raw = move.raw
    if raw.over or raw.end is None:
        return
    c, end = raw.end
    g_t = move.source.diagram.end_segment(c, end)
    for twin in move.source.moves(uncrossing=False, crossing=True):
        tr = twin.raw
        if (twin.op != "CO_IV" or not tr.over or tr.end is None or tr.end == raw.end or tr.end in fr.fixed
                or list(tr.segments) != [g_t] or twin.result != move.result):
            continue
        for m in _end_candidates(fr, twin, None):
            yield replace(m, params={**m.params, "crosses": g_t, "end": tr.end[1]})


def _co4_candidates(fr: _Frame, move: Move, step) -> Iterator[Manipulation]:
    yield from _interleave(_strand_candidates(fr, move, step), _end_candidates(fr, move, step),
                           _taut_candidates(fr, move, step))


FAMILIES = {"CO_IV": _co4_candidates, "CO_II": _co2_candidates, "CO_I": _co1_candidates}


# --------------------------------------------------------------------------
# the search
# --------------------------------------------------------------------------

class WrongCount(Exception):
    """The carried rope crosses the rest a wrong number of times (no need to look closer)."""


def simulate(lay: Layout, m: Manipulation, crossings_wanted: int | None = None) -> Layout:
    """Carry the rope along the manipulation's path; the resulting layout. Raises
    :class:`RopeTaut`, and :class:`WrongCount` when ``crossings_wanted`` is given and
    the table projection has another number of crossings."""
    h = lay.shape.spacing(m.component)
    pts, tans, _ = m.path.sample(h / 3.0)
    start = m.base if m.base is not None else lay.shape
    if m.result is not None:
        new = m.result
    else:
        new = drag(start, m.component, m.grasp, pts, tans, m.pins, m.tail, m.hang)
    xy = list(lay.shape.xy)
    xy[m.component] = new
    found = crossings(xy)
    if crossings_wanted is not None and len(found) != crossings_wanted:
        raise WrongCount(len(found))
    shape = restack(lay.shape, m.component, new, m.level, m.grasp, lay.found, found)
    return Layout(shape, found)


def _path_ok(fr: "_Frame", m: Manipulation, target: tuple[int, float, float]) -> bool:
    """Cheap tests before dragging. The gripper's table path meets the rest of the
    rope only where it crosses the target segment ``(component, s0, s1)``; it never
    gets farther from a pin than the rope between them; and the *fan* of chords
    from each pin to the path stays in the right faces: before the crossing they
    meet no rope, after it they cross the target segment once and nothing else.
    A chain tied to a pin lies between its old course, the gripper's trail and
    those chords however much slack it has, so the fan decides its crossings."""
    lay = fr.lay
    pts, _, _ = m.path.sample(0.01)
    c = m.component
    h = lay.shape.spacing(c)
    n = len(lay.shape.xy[c])
    lo = max((a for a in m.pins if a < m.grasp), default=-1)
    hi = min((a for a in m.pins if a > m.grasp), default=n)
    skip = (c, (lo + 1) * h - 1e-9, (hi - 1) * h + 1e-9) if m.moving is None else (c, *m.moving)
    src = m.base if m.base is not None else lay.shape
    tc, t0, t1 = target

    def on_target(hc: int, hs: float) -> bool:
        return hc == tc and t0 <= hs <= t1

    hits = lay.hits(pts, skip)
    if not all(on_target(hc, hs) for _, hc, hs in hits):
        return False
    if (len(hits) != m.passes) if m.passes >= 0 else (len(hits) > 1):
        return False
    # where along the samples the path crosses the target; a sample on the target itself (the
    # cross point is one: a knot of the path, on the segment by construction) is neither before nor
    # past it -- the chord to it ends on the target, which rounding counts as a hit or not
    at = hits[0][0] if hits else float(len(pts))
    sides = []
    if m.tail != "E_l" and lo >= 0:
        sides.append(lo)
    if m.tail != "E_r" and hi < n:
        sides.append(hi)
    for pin in sides:
        origin = src.xy[c][pin]
        reach = abs(m.grasp - pin) * h
        # (not the first sample: the grasp point, which the rope reaches by definition -- on a
        # straight rope exactly, so rounding would decide)
        if float(np.hypot(*(pts[1:] - origin).T).max(initial=0.0)) > reach:
            return False
        if m.family != "end" or m.passes != 1 or m.own or m.taut:  # slack decides: the drag will tell
            continue
        chords = lay.chord_hits(origin, pts, skip, near=1e-6)
        for i, hs in enumerate(chords):
            if abs(i - at) < ON_TARGET:
                continue
            if i < at:
                if hs:
                    return False
            elif len(hs) != 1 or not on_target(*hs[0]):
                return False
    return True


#: a path sample this close to the crossing (in samples, 1 cm apart) counts as on the target
ON_TARGET = 1e-6


@dataclass
class Tally:
    """What happened to the candidates of one move (for the diagnostic when none fits)."""

    tried: int = 0
    seen: int = 0  # candidates generated (most fail the cheap tests)
    taut: int = 0
    wrong: int = 0
    crowded: int = 0
    rear: int = 0  # candidates left out because they pass the carried part under (front only)
    misplaced: int = 0  # loops or strands laid across away from the step's `at` or of another `size`/`length`
    places: list = field(default_factory=list)  # what those made: (at, size) each, as misfit measures them
    ask: tuple = (None, None)  # what the step asked of them: (at, size)
    end_under: bool = False  # carrying the end was not tried: it would pass under (front only)
    tip_gap: tuple[float, float] | None = None  # (end's tip to the crossed strand, that strand's rope), m
    rigid: str | None = None  # the name of the rigid object the end would pass under, if one
    short_end: tuple[float, float] | None = None  # no carry generated: (rope past the end's last
    # crossing or clamp, distance from there to the segment to cross), m, when the first is the shorter
    short_bight: tuple[float, float, float] | None = None  # CO_II, no bight generated: (rope of the
    # strand to carry between its anchors, how far the strand to cross lies from the farther anchor,
    # the least leg that reaches across), m
    dropped: dict[str, int] | None = None  # CO_IV, no carry of the end generated: why (_Frame.dropped)

    def reason(self) -> str:
        rear = (f"; {self.rear} more would pass the carried rope under the rope it crosses, which a "
                "gripper above the table cannot do") if self.rear else ""
        if self.end_under and self.rigid is not None:
            rear += (f"; carrying the end would pass it under `{self.rigid}`, a rigid object: a gripper above "
                     "the table cannot do that, and the object never moves to be laid over the end")
        elif self.end_under:
            rear += ("; carrying the end would pass the carried rope under the rope it crosses, which a "
                     "gripper above the table cannot do, and no bight of that strand reaches over the "
                     "end's tip")
            if self.tip_gap is not None:
                rear += (f" (the tip lies {self.tip_gap[0]:.2f} m from the strand, which has "
                         f"{self.tip_gap[1]:.2f} m of rope between its crossings or clamp)")
        why = [f"{n} {what}" for n, what in ((self.taut, "would pull the rope tight against its anchors"),
                                              (self.wrong, "give another crossing state"),
                                              (self.crowded, "lay strands too close or cross them too flat"),
                                              (self.misplaced, "lie elsewhere or hold another length of "
                                                               "rope than the step's `at`/`size`/`length`"))
               if n]
        short = ""
        if self.short_end is not None:
            short = (f"; the end has {self.short_end[0]:.2f} m of rope past its last crossing, and the segment "
                     f"it must cross lies {self.short_end[1]:.2f} m from there")
        if self.short_bight is not None:
            rope, far, need = self.short_bight
            short += (f"; a bight of the strand to carry has {rope:.2f} m of rope between its crossings or "
                      f"clamp, and the strand it must cross lies {far:.2f} m from the farther of them: each "
                      f"leg would need more than {need:.2f} m to lay the bight across it")
        if self.dropped and self.short_end is None:
            short += "; no carry of the end was made: " + ", ".join(
                f"{n} {_DROPPED[k]}" for k, n in sorted(self.dropped.items(), key=lambda t: (-t[1], t[0])))
        made = _places(self.places, self.ask)
        if made:
            why[-1] += f" (they lie {made})"
        counts = [", ".join(why)] if why else []
        if self.seen > self.tried:  # (the cheap tests of _path_ok, before any drag)
            counts.append(f"{self.seen - self.tried} more left out before dragging: the gripper's path would "
                          "meet other rope, reach farther from a held point than the rope between them, or "
                          "lay the rope across strands the move must not cross")
        return (f"no path realizes it: {self.tried} candidate path{'s' if self.tried != 1 else ''} tried"
                + (f" ({'; '.join(counts)})" if counts else "") + rear + short)


def _places(places: list, ask: tuple) -> str:
    """Where the misplaced candidates lie and how much rope they hold, pair by pair, nearest
    what the step asks first ("at 0.32 of the segment with 0.10 of the rope, at 0.24 with
    0.08"), at most :data:`PLACES_SAID`."""
    def off(p: tuple) -> float:
        return sum(abs(g - w) for g, w in zip(p, ask) if g is not None and w is not None)

    pairs = sorted({(None if a is None else round(a, 2), None if z is None else round(z, 2)) for a, z in places},
                   key=lambda p: (off(p), p[0] is None, p[0] or 0.0, p[1] is None, p[1] or 0.0))
    said = []
    for k, (a, z) in enumerate(pairs[:PLACES_SAID]):
        where = f"at {a:.2f}" + (" of the segment" if k == 0 else "") if a is not None else ""
        rope = f"with {z:.2f}" + (" of the rope" if k == 0 else "") if z is not None else ""
        said.append(" ".join(x for x in (where, rope) if x))
    more = f", and {len(pairs) - PLACES_SAID} more" if len(pairs) > PLACES_SAID else ""
    return ", ".join(x for x in said if x) + more


#: how many of the misplaced candidates' places a refusal lists
PLACES_SAID = 4


#: what :attr:`Tally.dropped` counts, as the diagnostic says it
_DROPPED = {
    "no_cross_point": "grasps found no point of the segment to cross with 12 mm of room, on the end's side",
    "far": "cross points lie farther from the end's anchor (its last crossing or clamp) than the rope between",
    "hidden": "cross points are hidden from the end's anchor by other rope (the rope pulled taut would cut "
              "across it)",
    "landing_face": "ways across find the face beyond the strand too small to put the end down in (it "
                    "comes down past it, in another face)",
    "landing_room": "ways across find no room beyond the strand to lay the end down 1 cm clear of rope",
    "landing_reach": "ways across would put the end down farther from its anchor than the rope between",
    "landing_chord": "ways across would pull the rope from its anchor taut across strands besides the one "
                     "to cross",
}

#: a loop's middle may lie this far (fraction of its segment) from the step's ``at``
AT_TOLERANCE = 0.1
#: a kink this close to its `at` is where it was asked: the roomier loop is then kept first
AT_CLOSE = 0.03
#: a loop's rope may differ from the step's ``size`` by this fraction of it (or 0.03 of the rope)
SIZE_TOLERANCE = 0.25


def loop_place(before: Layout, after: Layout, move: Move) -> tuple[float, float] | None:
    """A kink's (CO_I) ``at`` and ``size`` as the language defines them: the middle of the
    rope between the crossing's two visits, as a fraction of the segment the kink was made
    in, and that rope's length as a fraction of the component's (``None`` if not a kink)."""
    if move.op != "CO_I":
        return None
    visits = after.crossing_s(move.raw.crossings[0])
    if len(visits) != 2:
        return None
    span = before.span(move.raw.segments[0])
    lo, hi = sorted(v[1] for v in visits)
    at = (0.5 * (lo + hi) - span.start) / span.length if span.length > 0 else 0.5
    return min(1.0, max(0.0, at)), (hi - lo) / after.shape.lengths[span.component]


def crossing_on(before: Layout, after: Layout, number: int, segment: int, leave: Sequence = ()
                ) -> tuple[list[tuple[int, float, bool]], float | None]:
    """Crossing ``number`` of ``after`` on global segment ``segment`` of ``before`` (the rope it
    crosses keeps its arc lengths, moved or not): its visits that lie on that segment's rope
    (those in ``leave`` left out, unless that leaves none: a CO_IV's end may lie on the segment
    it crosses), and where the first lies along it, as a fraction of the segment (``None`` when
    none does)."""
    span = before.span(segment)
    on = [v for v in after.crossing_s(number)
          if v[0] == span.component and span.start - 1e-6 <= v[1] <= span.end + 1e-6]
    on = [v for v in on if v not in leave] or on
    at = min(1.0, max(0.0, (on[0][1] - span.start) / span.length)) if on and span.length > 0 else None
    return on, at


def bight_place(r: Realized, move: Move) -> tuple[float | None, float | None]:
    """A strand laid across a segment (CO_II): where its first new crossing lies along the
    crossed segment (a fraction of it, before the move) and the moved rope between its two new
    crossings (a fraction of the moved component's length), as the IR's object level reports
    them; ``None`` for either where it cannot be measured."""
    before, after, m = r.before, r.after, r.manipulation
    new = [move.result.number(lab) for lab in move.crossings]
    _, at = crossing_on(before, after, new[0], move.raw.segments[1])
    length = None
    if len(new) == 2:
        h = before.shape.spacing(m.component)
        last = len(before.shape.xy[m.component]) - 1

        def moved(s: float) -> bool:
            i = min(int(round(s / h)), last)
            return bool(np.any(before.shape.xy[m.component][i] != after.shape.xy[m.component][i]))

        a = [s for c, s, _ in after.crossing_s(new[0]) + after.crossing_s(new[1]) if c == m.component and moved(s)]
        if len(a) == 2:
            length = abs(a[1] - a[0]) / before.shape.lengths[m.component]
    return at, length


def asked_place(r: Realized, move: Move) -> tuple[float | None, float | None] | None:
    """A loop's or a strand laid across's place and rope as the step's ``at`` and ``size`` /
    ``length`` ask for them (:func:`loop_place`, :func:`bight_place`)."""
    if move.op == "CO_I":
        return loop_place(r.before, r.after, move)
    return bight_place(r, move) if move.op == "CO_II" else None


def asked(r: Realized, move: Move, step) -> tuple[float | None, float | None]:
    """What the step asks of a loop or a strand laid across: ``at``, and ``size`` / ``length``
    as a fraction of the moved component's length (``None`` where it asks nothing)."""
    if step is None or move.op not in ("CO_I", "CO_II"):
        return None, None
    if move.op == "CO_I":
        return step.at, step.size
    L = r.before.shape.lengths[r.manipulation.component]
    wanted = _wanted_length(step, L)
    return step.at, None if wanted is None else wanted / L


def misfit(place: tuple[float | None, float | None] | None,
           ask: tuple[float | None, float | None]) -> float | None:
    """How far a loop (CO_I) or a strand laid across a segment (CO_II) lies, ``place``
    (:func:`asked_place`), from what its step asks, ``ask`` (:func:`asked`), each in its
    tolerance (0 when the step asks nothing; ``None`` when one is beyond its tolerance,
    :data:`AT_TOLERANCE` or :data:`SIZE_TOLERANCE`, and so not what the step asks for): what is
    asked for by place or size is kept nearest first, before the roomiest. A CO_II's carries are
    not all steered by ``at`` and ``length`` (the end carried across and back is not), so they
    are measured on the result."""
    want_at, size = ask
    if want_at is None and size is None:
        return 0.0
    if place is None:
        return None
    at, got_size = place
    off = 0.0
    if want_at is not None:
        if at is None or abs(at - want_at) > AT_TOLERANCE:
            return None
        off += max(0.0, abs(at - want_at) - AT_CLOSE) / AT_TOLERANCE
    if size is not None:
        room = max(SIZE_TOLERANCE * size, 0.03)
        if got_size is None or abs(got_size - size) > room:
            return None
        off += abs(got_size - size) / room
    return off


def _check(lay: Layout, move: Move, fixed: frozenset[tuple[int, str]]):
    if lay.state != move.source:
        raise ValueError("the layout is not in the move's source state")
    family = FAMILIES.get(move.op)
    if family is None:
        raise NotRealizable(f"{move.op} has no geometric realization yet")
    if move.raw.end is not None and move.raw.end in fixed:
        comp, end = move.raw.end
        raise NotRealizable(f"the step moves {lay.shape.names[comp]}.{end}, which the recipe fixes "
                            "(a clamped end never moves)")
    return family


def realizations(lay: Layout, move: Move, step=None, fixed: frozenset[tuple[int, str]] = frozenset(),
                 budget: int = BUDGET, tally: Tally | None = None,
                 pool: list[int] | None = None, front: bool = False,
                 search: Search = SEARCHES[0]) -> Iterator[Realized]:
    """Every candidate manipulation whose dragged rope projects to ``move.result`` and
    whose layout is acceptable, in batches of :data:`CHOICES`, best first in a batch.

    ``lay.state`` must equal ``move.source``. ``step``: the recipe step (its
    ``at``/``angle``/``length`` narrow the candidates). ``fixed``: clamped ends
    ``(component, "E_l"|"E_r")``. ``tally`` counts what was tried; ``pool``, a
    one-item list, is a budget of drags shared with other searches (decremented).
    ``front``: only manipulations whose carried part passes *over* what it crosses
    (a gripper above the table: Wakamatsu's front approach). ``search``: one of
    :data:`SEARCHES`.
    """
    family = _check(lay, move, fixed)
    tally = tally if tally is not None else Tally()
    if front and move.op == "CO_IV" and not move.raw.over:
        # every carried end would pass under: only the strand, by a bight or by its own end, is front
        def family(fr_, mv_, st_):
            return _interleave(_strand_candidates(fr_, mv_, st_), _strand_end_candidates(fr_, mv_, st_))
        tally.end_under = True
        crossed = lay.span(move.raw.segments[0]).component
        if lay.shape.kinds[crossed] != "rope":
            tally.rigid = lay.shape.names[crossed]
        else:
            tally.tip_gap = _tip_gap(lay, move)
    fr = _Frame(lay, fixed, search)
    diameter = max((d for d, k in zip(lay.shape.diameters, lay.shape.kinds) if k == "rope"), default=0.006)
    batch: list[tuple[tuple[bool, float, float], int, Manipulation, Layout]] = []
    for m in _guarded(family(fr, move, step)):
        if (tally.tried >= budget or (pool is not None and pool[0] <= 0) or tally.seen >= GENERATED
                or tally.rear >= GENERATED):
            break
        if front and m.level != "over":  # not counted as generated: the families are finite
            tally.rear += 1
            continue
        tally.seen += 1
        if not _path_ok(fr, m, fr.target_span(move, m)):
            continue
        tally.tried += 1
        if pool is not None:
            pool[0] -= 1
        try:
            after = simulate(lay, m, move.result.n_crossings)
        except RopeTaut:
            tally.taut += 1
            continue
        except (WrongCount, ValueError):  # ValueError: the rope folds straight back on itself
            tally.wrong += 1
            continue
        if after.state != move.result:
            tally.wrong += 1
            continue
        done = Realized(m, lay, after, tally.tried)
        ask = asked(done, move, step)
        place = asked_place(done, move) if ask != (None, None) else None
        off = misfit(place, ask)
        if off is None:
            tally.misplaced += 1
            tally.places.append(place or (None, None))
            tally.ask = ask
            continue
        q = quality(after, fixed)
        if not q.acceptable(diameter):
            tally.crowded += 1
            continue
        # a carry that leaves rope piled comes after those that lay it all out; a loop asked for by
        # size is kept nearest it first
        batch.append(((m.params.get("piled", 0.0) > PILED, off, -q.score()),
                      tally.tried, m, after))
        if len(batch) >= CHOICES:
            for _, n, mm, aa in sorted(batch, key=lambda t: (t[0], t[1])):
                yield Realized(mm, lay, aa, n)
            batch = []
    for _, n, mm, aa in sorted(batch, key=lambda t: (t[0], t[1])):
        yield Realized(mm, lay, aa, n)
    if tally.seen == 0 and move.op == "CO_IV" and move.raw.end is not None and not tally.end_under:
        tally.short_end = _end_out_of_rope(lay, move)
        tally.dropped = dict(fr.dropped) or None
    if tally.seen == 0 and move.op == "CO_II":
        tally.short_bight = _bight_out_of_rope(lay, move, fixed, front)


def _bight_out_of_rope(lay: Layout, move: Move, fixed: frozenset[tuple[int, str]],
                       front: bool) -> tuple[float, float, float] | None:
    """For a CO_II with no candidate at all: when the strand to carry is tied down at both
    ends of its segment (crossings, or a fixed end) and half its rope -- one leg of a bight
    grasped in the middle -- is shorter than the way from the farther anchor to the nearest
    place a bight is put down (across the strand to cross, :data:`BIGHT_DEPTHS` beyond it at
    45 degrees or more), ``(its rope, that anchor's distance, the leg needed)``; else ``None``
    (the want of room is elsewhere). ``front``: only the strand laid on top can be carried."""
    a, b = move.raw.segments
    if a == b:
        return None
    dg = lay.state.diagram
    beyond = min(BIGHT_DEPTHS) * math.sin(math.radians(45.0))
    worst = None
    for moved, crossed in ([(a, b)] if front else [(a, b), (b, a)]):
        sp = lay.span(moved)
        c = sp.component
        ref = dg.segment(moved)
        free = (ref.index == 0 and (c, "E_l") not in fixed) or \
            (ref.index == len(lay.visit_s[c]) and (c, "E_r") not in fixed)
        if free or not move.source.movable[c]:
            return None  # a free end carries that strand: another family, not a bight's reach
        far = 0.0
        for s_ in (sp.start, sp.end):
            got = _gap_to(lay, crossed, lay.shape.point(c, s_), inset=0.02)
            if got is None:
                return None
            far = max(far, got[0])
        rope, need = sp.end - sp.start, far + beyond
        if rope / 2 >= need:
            return None
        if worst is None or need - rope / 2 < worst[2] - worst[0] / 2:
            worst = (rope, far, need)
    return worst


def _end_out_of_rope(lay: Layout, move: Move) -> tuple[float, float] | None:
    """For a CO_IV with no candidate at all: the rope the end has past its last crossing (or its
    clamp) and how far the segment to cross lies from that point, when the rope is too short to
    carry the end across it with some to spare (else ``None``: the want of room is elsewhere)."""
    c, end = move.raw.end
    dg = lay.state.diagram
    g_t = dg.end_segment(c, end)
    if move.raw.segments[0] == g_t:
        return None  # the end laid across its own terminal segment
    term = lay.span(g_t)
    # the segment's rope next to its crossings has no room for another one (_crossing_sides)
    got = _gap_to(lay, move.raw.segments[0], lay.shape.point(c, term.start if end == "E_r" else term.end),
                  inset=0.02)
    if got is None:
        return None
    return (term.length, got[0]) if term.length < got[0] + SHORT_MARGIN else None


def _gap_to(lay: Layout, segment: int, point: np.ndarray, inset: float = 0.0) -> tuple[float, float] | None:
    """How far ``point`` lies from the rope of global segment ``segment`` (leaving out ``inset`` m at
    either end of it), and that segment's rope (m); ``None`` when no vertex is left."""
    sp = lay.span(segment)
    xy = lay.shape.xy[sp.component]
    h = lay.shape.spacing(sp.component)
    lo, hi = int(math.ceil((sp.start + inset) / h)), int(math.floor((sp.end - inset) / h))
    if hi < lo:
        return None
    return float(np.hypot(*(xy[lo:hi + 1] - point).T).min()), sp.end - sp.start


#: rope an end needs past the segment it crosses (a grasp and a short tail beyond), m
SHORT_MARGIN = 0.06


def _tip_gap(lay: Layout, move: Move) -> tuple[float, float] | None:
    """For a CO_IV passing an end under a strand: how far the end's tip lies from that
    strand, and the strand's rope (what a bight laid over the tip has to work with)."""
    c, end = move.raw.end
    return _gap_to(lay, move.raw.segments[0], lay.shape.point(c, lay.shape.lengths[c] if end == "E_r" else 0.0))


def realize(lay: Layout, move: Move, step=None, fixed: frozenset[tuple[int, str]] = frozenset(),
            budget: int = BUDGET, front: bool = False) -> Realized:
    """The best of the first :data:`CHOICES` realizations; raises :class:`NotRealizable`."""
    tally = Tally()
    for r in realizations(lay, move, step, fixed, budget, tally, front=front):
        return r
    raise NotRealizable(tally.reason(), tally.tried)


#: two layouts of one state whose crossings all lie this close along the rope (m) leave the moves
#: to come the same rope between crossings: alternatives for backtracking must differ by more
ALIKE = 0.01


def alike(a: Layout, b: Layout) -> bool:
    """Do two layouts of one state put every crossing within :data:`ALIKE` of each other along the rope?"""
    return all(len(p) == len(q) and all(abs(x - y) <= ALIKE for x, y in zip(p, q))
               for p, q in zip(a.visit_s, b.visit_s))


def _kept(moves: Sequence[Move], i: int, done: Sequence[Layout]) -> tuple[tuple[int, float], ...]:
    """For move ``i``, which carries an end: (step number, rope the end kept past its new crossing)
    for each move before it that carried the same end, measured on the layouts ``done`` left."""
    end = moves[i].raw.end
    if end is None:
        return ()
    return tuple((j + 1, round(lay.end_span(*end).length, 3))
                 for j, lay in enumerate(done[:i]) if moves[j].raw.end == end)


class PlanNotRealizable(Exception):
    """Step ``index`` (0-based) of a plan has no realization after backtracking."""

    def __init__(self, index: int, reason: str, rear: bool = False, short: bool = False,
                 asked: bool = False, kept: tuple[tuple[int, float], ...] = ()):
        super().__init__(f"step {index + 1}: {reason}")
        self.index, self.reason = index, reason
        #: with ``short``: (step number, rope the end kept past its new crossing) for each step
        #: before that carried the same end, on the way the search got furthest
        self.kept = kept
        self.rear = rear  # some way to do it was left out for passing rope under rope (front only)
        self.short = short  # the end has too little rope left to reach the segment it must cross
        self.asked = asked  # some way to do it was left out for missing the step's `at`/`size`/`length`


def realize_plan(lay: Layout, moves: Sequence[Move], steps: Sequence | None = None,
                 fixed: frozenset[tuple[int, str]] = frozenset(), alternatives: int = 3,
                 budget: int = BUDGET, nodes: int = 24, total: int = TOTAL,
                 finish: Callable[[Layout], str | None] | None = None,
                 front: Sequence[bool] | None = None, pool: list[int] | None = None,
                 progress: Callable[[str], None] | None = None,
                 search: Search = SEARCHES[0]) -> list[Realized]:
    """Realize every move in turn, each from the layout the previous one left.

    A step that cannot be realized sends the search back to try another layout of
    an earlier step (up to ``alternatives`` more per step, ``nodes`` layouts and
    ``total`` drags in all): a greedy choice can leave a face too small for what
    comes next. ``finish`` judges the last layout (a reason it will not do, or
    ``None``): a rejected one sends the search back the same way. ``front[i]``:
    step ``i`` must be done from the front (see :func:`realizations`). ``pool``: a one-item
    list of drags left, shared with other searches (``total`` when not given); ``progress``
    hears which step is being tried; ``search``: one of :data:`SEARCHES`. Raises
    :class:`PlanNotRealizable` naming the furthest step that failed and why.
    """
    steps = list(steps) if steps is not None else [None] * len(moves)
    front = list(front) if front is not None else [False] * len(moves)
    worst: list = [-1, "no path realizes it", False, False, False, ()]
    left = [nodes]
    pool = pool if pool is not None else [total]  # drags left, shared with the caller's other searches
    done: list[Layout] = []  # the layouts the steps on the way being tried left, in order

    def note(i: int, reason: str, rear: bool = False, short: bool = False, asked: bool = False) -> None:
        if i > worst[0]:
            worst[:] = [i, reason, rear, short, asked, _kept(moves, i, done) if short else ()]

    def go(i: int, here: Layout) -> list[Realized] | None:
        if progress is not None and i < len(moves):
            progress(f"step {i + 1}/{len(moves)} ({moves[i].op}), {pool[0]} drags left")
        if i == len(moves):
            why = finish(here) if finish is not None and moves else None
            if why is not None:
                note(i - 1, why)
                return None
            return []
        tally = Tally()
        found = False
        tried: list[Layout] = []  # the layouts this step's alternatives left, none alike
        try:
            for r in realizations(here, moves[i], steps[i], fixed, budget, tally, pool, front[i], search):
                found = True
                if any(alike(r.after, t) for t in tried):
                    continue  # the same rope between crossings as one explored: nothing new below it
                tried.append(r.after)
                left[0] -= 1
                done.append(r.after)
                rest = go(i + 1, r.after)
                done.pop()
                if rest is not None:
                    return [r, *rest]
                if len(tried) > alternatives or left[0] <= 0 or pool[0] <= 0:
                    break
        except NotRealizable as e:
            note(i, e.reason)
            return None
        if not found:
            note(i, tally.reason(), tally.rear > 0 or tally.end_under, tally.short_end is not None,
                 tally.misplaced > 0)
        return None

    out = go(0, lay)
    if out is None:
        raise PlanNotRealizable(max(worst[0], 0), *worst[1:])
    return out
