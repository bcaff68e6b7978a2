"""A simple kinematic rope that follows the gripper, and the heights that make its crossings.

The rope is a chain of material points at a fixed spacing ``h``: vertex ``i``
is the rope point at arc length ``i * h`` from ``E_l``, whatever happens to it.
The rope does not stretch (a leg pulled straight may give 0.2 %).

Carrying (:func:`drag`). The gripper lifts the grasped point and carries it
along its path (KPO carries it 10 cm above the table); what the rope does
depends only on the path, so paths can be planned:

* a **carried end** (follow-the-leader): the tail between the grasp point and
  the end sticks out of the gripper (KPO grasps a few centimetres from the end)
  and turns with it; the rope behind is laid down along the gripper's trail.
  It has only its own length: rope for the trail is paid out from its old
  course next to the grasp, pulled straight from the last point still lying
  where it was; when even that is too little, the rope lies straight from its
  anchor to the latest part of the trail;
* a **carried bight** (the grasp point inside the rope): a leg tied to an
  anchor hangs from the gripper and lies down straight to where it leaves its
  old course; a leg that ends at a free end trails like a carried end's rope
  (it slides after the gripper, its end retracting along its old course).

The moved part ends at *anchors* that never move: crossings (the strand on top
pins the one below), points the robot holds, clamped ends. A gripper that ends
farther from an anchor than the rope between them reaches would drag the
anchor: :class:`RopeTaut`, and the caller must choose another path.

Heights (:func:`heights`). The rope lies on the table, its centre one radius
up. Where two strands cross, the upper one rises smoothly over the lower one
(centre at the lower strand's top plus its own radius) within a short window.
Who is on top is decided when a crossing is made (:func:`restack`): the carried
part lies on top of every strand it now crosses when it was carried over (front
approach) and beneath them when it was passed under; crossings between parts
that did not move keep their order; where the carried part crosses itself, the
part nearer the gripper, laid down last, is on top when carried over (beneath
when passed under).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

Edge = tuple[int, int]  # (component, edge index)
EdgePair = tuple[Edge, Edge]  # sorted

#: default spacing of the material points (m). Follow-the-leader cuts a curved
#: path's corners by about ``spacing * length / (2 * radius)``: 5 mm keeps that small
#: for hand-sized loops and a few hundred points per rope fast to drag
SPACING = 0.005
#: stretch tolerated when a leg is pulled straight (a rope gives a little)
STRETCH = 0.002
#: how far along a strand that stayed put (in its vertex spacings) its crossing with a moved
#: strand may slide and still be the same crossing, keeping who is on top (:func:`restack`)
SLIDE = 1.0
#: a material point that :func:`drag` moves by less than this (m) did not move: it lay on the
#: rope's old course, and the interpolation that put it there rounds
STILL = 1e-9


class RopeTaut(Exception):
    """The gripper would pull the moved part tight against an anchor."""

    def __init__(self, component: int, vertex: int, s: float):
        super().__init__(f"the rope is pulled tight against its anchor at {s:.3f} m from E_l")
        self.component, self.vertex, self.s = component, vertex, s


@dataclass(frozen=True)
class Crossing2D:
    """A crossing of the table projection: edge ``a`` at parameter ``ta`` meets edge ``b`` at ``tb``."""

    a: Edge
    ta: float
    b: Edge
    tb: float
    point: tuple[float, float]

    @property
    def key(self) -> EdgePair:
        return (self.a, self.b) if self.a <= self.b else (self.b, self.a)


@dataclass(frozen=True)
class RopeShape:
    """Every component on the table, with which strand is on top at each crossing.

    ``xy[c]`` is ``(N_c, 2)``; vertex ``i`` of component ``c`` is at arc length
    ``i * spacing(c)``. ``upper`` maps each crossing (its pair of edges) to the
    edge on top. ``base_z[c]``: centre height of component ``c`` where nothing
    lies beneath it.
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    lengths: tuple[float, ...]
    diameters: tuple[float, ...]
    base_z: tuple[float, ...]
    xy: tuple[np.ndarray, ...]
    upper: dict[EdgePair, Edge] = field(default_factory=dict)

    def spacing(self, c: int) -> float:
        return self.lengths[c] / (len(self.xy[c]) - 1)

    def movable(self, c: int) -> bool:
        return self.kinds[c] == "rope"

    def vertex(self, c: int, s: float) -> int:
        """The material vertex nearest to arc length ``s``."""
        return int(min(len(self.xy[c]) - 1, max(0, round(s / self.spacing(c)))))

    def point(self, c: int, s: float) -> np.ndarray:
        """The table point at arc length ``s`` (linear between material vertices)."""
        h = self.spacing(c)
        x = min(max(s / h, 0.0), len(self.xy[c]) - 1.0)
        i = min(int(x), len(self.xy[c]) - 2)
        t = x - i
        return (1 - t) * self.xy[c][i] + t * self.xy[c][i + 1]

    def tangent(self, c: int, s: float) -> np.ndarray:
        """Unit direction of the rope (towards ``E_r``) at arc length ``s``."""
        h = self.spacing(c)
        n = len(self.xy[c])
        i = min(max(int(s / h), 0), n - 2)
        for j in (i, i - 1, i + 1):  # a slack link may be very short: look at its neighbours
            if 0 <= j < n - 1:
                d = self.xy[c][j + 1] - self.xy[c][j]
                ln = float(np.hypot(*d))
                if ln > 1e-9:
                    return d / ln
        raise ValueError("degenerate rope")

    def heading(self, c: int, s: float) -> np.ndarray:
        """Unit direction of the rope (towards ``E_r``) across arc length ``s``: the chord from one
        spacing before to one after. Unlike :meth:`tangent` (one link's direction) it is not
        thrown by a corner of the polyline at ``s``, where a carried end's rigid tail meets the
        rope laid along the trail."""
        h, L = self.spacing(c), self.lengths[c]
        d = self.point(c, min(L, s + h)) - self.point(c, max(0.0, s - h))
        ln = float(np.hypot(*d))
        return d / ln if ln > 1e-9 else self.tangent(c, s)

    def with_xy(self, c: int, xy: np.ndarray, upper: dict[EdgePair, Edge]) -> "RopeShape":
        new = list(self.xy)
        new[c] = xy
        return replace(self, xy=tuple(new), upper=upper)


def straight(names: Sequence[str], kinds: Sequence[str], lengths: Sequence[float],
             diameters: Sequence[float], spacing: float = SPACING,
             objects: Sequence[tuple[tuple[float, float], float] | None] | None = None,
             mirror: bool = False) -> "RopeShape":
    """The initial layout: ropes straight along x, centred, side by side 0.1 m apart in y.

    ``objects[c]``: ``((x, y), angle)`` of a rigid object's centre and direction.
    By default an object lies parallel to the ropes, 0.12 m below them and towards
    their ``E_r`` ends (where the working ends are). ``mirror``: the same layout
    reflected in the x axis (ropes in the other order across the table, default
    objects above them; objects the recipe places stay put): which side a rope
    lies on decides the sign a crossing made from the front gets. An object stands clear of the
    table: its axis is a rope's width and a half above the table's surface plus its
    own radius, so a rope passes under it.
    """
    xy, base = [], []
    ropes = [c for c, k in enumerate(kinds) if k == "rope"]
    longest = max((lengths[c] for c in ropes), default=1.0)
    rope_d = max((diameters[c] for c in ropes), default=0.006)
    low = -0.1 * 0.5 * (len(ropes) - 1)
    placed = 0
    for c, (kind, length, dia) in enumerate(zip(kinds, lengths, diameters)):
        n = max(2, int(math.ceil(length / spacing)) + 1)
        t = np.linspace(-0.5 * length, 0.5 * length, n)
        if kind == "rope":
            y = 0.1 * (ropes.index(c) - 0.5 * (len(ropes) - 1)) * (-1.0 if mirror else 1.0)
            xy.append(np.column_stack([t, np.full(n, y)]))
            base.append(0.5 * dia)
        else:
            spec = objects[c] if objects and objects[c] else None
            if spec is None:
                placed += 1
                spec = ((0.25 * longest, (low - 0.12 * placed) * (-1.0 if mirror else 1.0)), 0.0)
            (ox, oy), ang = spec
            xy.append(np.column_stack([ox + t * math.cos(ang), oy + t * math.sin(ang)]))
            base.append(0.5 * dia + 1.5 * rope_d)
    return RopeShape(tuple(names), tuple(kinds), tuple(float(x) for x in lengths),
                     tuple(float(d) for d in diameters), tuple(base), tuple(xy), {})


# --------------------------------------------------------------------------
# dragging
# --------------------------------------------------------------------------

def _arc(pts: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])


def _at(pts: np.ndarray, arc: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Points at arc lengths ``s`` along a polyline (clamped to its ends)."""
    s = np.clip(s, 0.0, arc[-1])
    return np.column_stack([np.interp(s, arc, pts[:, 0]), np.interp(s, arc, pts[:, 1])])


def _bisect(f, lo: float, hi: float, iterations: int = 60) -> float:
    """Root of a nondecreasing ``f`` with ``f(lo) <= 0 <= f(hi)``."""
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if f(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _old_course(chain: np.ndarray, h: float):
    """The chain's old positions as a function of material distance from the grasp."""
    idx = np.arange(len(chain), dtype=float) * h

    def at(sig: np.ndarray | float) -> np.ndarray:
        sig = np.atleast_1d(np.asarray(sig, dtype=float))
        return np.column_stack([np.interp(sig, idx, chain[:, 0]), np.interp(sig, idx, chain[:, 1])])

    return at


def _trail(chain: np.ndarray, h: float, path: np.ndarray, pinned: bool) -> np.ndarray:
    """Follow-the-leader: the rope behind the gripper lies along its trail.

    ``chain[0]`` is the grasped point (at the path's start), ``chain[-1]`` the
    anchor (``pinned``) or a free end. A free chain slides after the gripper
    along its trail and then along its old course. A pinned one has only its
    own rope: it is paid out from the old course next to the grasp, which is
    pulled straight from the last point still lying where it was to the start of
    the laid rope; when the trail is longer than that allows, the rope lies
    straight from the anchor to the latest part of the trail.
    """
    m = len(chain) - 1
    ell = m * h
    arc = _arc(path)
    total = float(arc[-1])
    u = np.arange(m + 1, dtype=float) * h  # material distance from the grasp
    old = _old_course(chain, h)
    if not pinned:
        out = np.empty((m + 1, 2))
        on = u <= total
        out[on] = _at(path, arc, total - u[on])
        out[~on] = old(u[~on] - total)
        return out
    anchor = chain[-1]
    g0 = path[0]
    slack = ell - float(np.hypot(*(g0 - anchor)))
    if total <= slack:  # the old course gives enough rope: cut it where the chord closes
        sig = _bisect(lambda q: q - float(np.hypot(*(old(q)[0] - g0))) - total, 0.0, ell)
        course = np.vstack([path[::-1], old(np.linspace(sig, ell, max(2, int((ell - sig) / h) + 2)))])
    else:
        def g(U: float) -> float:
            p = _at(path, arc, np.array([total - U]))[0]
            return U + float(np.hypot(*(p - anchor))) - ell

        if g(0.0) > 1e-9:
            raise RopeTaut(-1, -1, ell)
        U = _bisect(g, 0.0, total)
        keep = path[arc >= total - U][::-1]
        start = _at(path, arc, np.array([total - U]))
        course = np.vstack([keep, start, anchor[None]])
    carc = _arc(course)
    out = _at(course, carc, np.minimum(u, carc[-1]))
    out[-1] = anchor
    return out


def leave_point(chain: np.ndarray, h: float, grip: np.ndarray) -> tuple[float, np.ndarray]:
    """Where a hanging leg (``chain[0]`` at the grasp, ``chain[-1]`` its anchor) leaves its
    old course when the gripper is at ``grip``: ``(arc length from the grasp, point)``.
    The leg is straight from the gripper to there. Raises :class:`RopeTaut` out of reach."""
    ell = (len(chain) - 1) * h
    old = _old_course(chain, h)
    if float(np.hypot(*(grip - chain[-1]))) > ell * (1 + STRETCH):
        raise RopeTaut(-1, -1, ell)
    return _leave(chain, h, grip, ell, old)


def _leave(chain: np.ndarray, h: float, grip: np.ndarray, ell: float, old) -> tuple[float, np.ndarray]:
    """The root of the nondecreasing f(q) = q - |old(q) - grip| on [0, ell]: found on the
    chain's vertices at once, then solved exactly on its link (a quadratic in the fraction
    along the link, the old course being straight there)."""
    q = np.arange(len(chain), dtype=float) * h
    f = q - np.hypot(chain[:, 0] - grip[0], chain[:, 1] - grip[1])
    if f[0] >= 0.0:
        return 0.0, chain[0].copy()
    up = np.nonzero(f >= 0.0)[0]
    if not len(up):
        return ell, old(ell)[0]
    i = int(up[0]) - 1
    A, D = chain[i], chain[i + 1] - chain[i]
    E = A - grip
    a2 = float(D @ D) - h * h
    b2 = float(E @ D) - q[i] * h
    c2 = float(E @ E) - q[i] * q[i]
    if abs(a2) < 1e-15:
        tau = -c2 / (2.0 * b2) if abs(b2) > 1e-18 else 0.0
    else:
        disc = max(b2 * b2 - a2 * c2, 0.0)
        roots = [(-b2 - math.sqrt(disc)) / a2, (-b2 + math.sqrt(disc)) / a2]
        inside = [r for r in roots if -1e-9 <= r <= 1.0 + 1e-9]
        tau = min(inside) if inside else min(roots, key=lambda r: abs(r - 0.5))
    tau = min(max(tau, 0.0), 1.0)
    return q[i] + tau * h, A + tau * D


def _hang(chain: np.ndarray, h: float, grip: np.ndarray) -> np.ndarray:
    """The bight model: a leg tied to an anchor hangs straight from the gripper to the
    point where it leaves its old course (the rest of it lies where it was)."""
    m = len(chain) - 1
    ell = m * h
    old = _old_course(chain, h)
    anchor = chain[-1]
    sig, _ = leave_point(chain, h, grip)
    course = np.vstack([grip[None], old(np.linspace(sig, ell, max(2, int((ell - sig) / h) + 2)))])
    carc = _arc(course)
    u = np.arange(m + 1, dtype=float) * h
    out = _at(course, carc, np.minimum(u, carc[-1]))
    out[-1] = anchor
    return out


def drag(shape: RopeShape, c: int, k: int, points: np.ndarray, tangents: np.ndarray,
         pins: Sequence[int], tail: str | None, hang: str | None = None) -> np.ndarray:
    """Carry vertex ``k`` of component ``c`` along ``points`` (the gripper's table path,
    densely sampled, starting at the vertex); return the new ``(N, 2)`` positions.

    ``pins``: vertices that never move (anchors). ``tail``: ``"E_r"`` / ``"E_l"``
    when the rope between ``k`` and that end is carried rigidly by the gripper
    (it ends up pointing along the path's last direction): a carried end, whose rope behind follows
    the gripper's trail (:func:`_trail`). ``tail=None``: a bight; a side ending
    at a free end trails, a side tied to an anchor hangs straight from the
    gripper (:func:`_hang`). ``hang``: ``"E_l"`` / ``"E_r"``: the side towards
    that end hangs even without an anchor (friction keeps the rest of it where
    it lies: the gripper only lifts the rope next to it). Raises
    :class:`RopeTaut` when the gripper ends farther from an anchor than the rope
    between them reaches.
    """
    X = shape.xy[c]
    n = len(X)
    h = shape.spacing(c)
    pinned = set(int(p) for p in pins)
    if k in pinned:
        raise ValueError("the grasped vertex cannot be an anchor")
    lo = max((p for p in pinned if p < k), default=None)
    hi = min((p for p in pinned if p > k), default=None)
    if tail == "E_r" and hi is not None or tail == "E_l" and lo is not None:
        raise ValueError("a carried tail cannot hold an anchor")
    path = np.asarray(points, dtype=float)
    out = X.copy()
    grip = path[-1]
    for side, pin in ((-1, lo), (1, hi)):
        if (side == 1 and tail == "E_r") or (side == -1 and tail == "E_l"):
            continue
        stop = pin if pin is not None else (0 if side == -1 else n - 1)
        idx = np.arange(k, stop + side, side)
        chain = X[idx]
        try:
            hangs = hang == ("E_r" if side == 1 else "E_l")
            if tail is not None:
                new = _trail(chain, h, path, pin is not None)
            elif pin is None and not hangs:
                new = _trail(chain, h, path, False)
            elif pin is None:  # a free leg hangs while it reaches, else it is dragged along
                try:
                    new = _hang(chain, h, grip)
                except RopeTaut:
                    new = _trail(chain, h, path, False)
            else:
                new = _hang(chain, h, grip)
        except RopeTaut:
            raise RopeTaut(c, stop, stop * h) from None
        out[idx] = new
    out[k] = grip
    if tail:
        # the gripper closes along the tail and turns with the path: the tail ends up
        # pointing along the path's last direction
        rigid = np.arange(k + 1, n) if tail == "E_r" else np.arange(0, k)
        t0 = X[rigid[-1] if tail == "E_r" else rigid[0]] - X[k]
        t1 = tangents[-1]
        a = math.atan2(float(t1[1]), float(t1[0])) - math.atan2(float(t0[1]), float(t0[0]))
        ca, sa = math.cos(a), math.sin(a)
        off = X[rigid] - X[k]
        out[rigid] = grip + np.column_stack([ca * off[:, 0] - sa * off[:, 1], sa * off[:, 0] + ca * off[:, 1]])
    for p in pinned:
        out[p] = X[p]
    # rope that lies where it was is recomputed along its old course: put it back exactly, so
    # that what moved (restack) is not decided by rounding
    still = np.all(np.abs(out - X) <= STILL, axis=1)
    out[still] = X[still]
    return out


# --------------------------------------------------------------------------
# crossings and heights
# --------------------------------------------------------------------------

def crossings(xy: Sequence[np.ndarray]) -> list[Crossing2D]:
    """Every crossing of the table projection, found by the topology core's exact
    projection (heights made strictly increasing along the components, so no two
    strands can meet)."""
    from ..topology.projection import project_shape

    polys, z0 = [], 0.0
    for p in xy:
        z = z0 + np.arange(len(p), dtype=float)
        polys.append(np.column_stack([p, z]))
        z0 += len(p)
    proj = project_shape(polys)
    found: dict[int, list[tuple[int, int, float]]] = {}
    for c, vs in enumerate(proj.visits):
        for v in vs:
            found.setdefault(v.crossing, []).append((c, v.edge, v.t))
    out = []
    for num in sorted(found):
        (ca, ea, ta), (cb, eb, tb) = found[num]
        pc = proj.crossings[num - 1]
        out.append(Crossing2D((ca, ea), ta, (cb, eb), tb, (pc.x, pc.y)))
    return out


def restack(shape: RopeShape, c: int, new_xy: np.ndarray, level: str, grasp: int,
            found: Sequence[Crossing2D] | None = None,
            found_new: Sequence[Crossing2D] | None = None) -> RopeShape:
    """The shape after component ``c`` moved to ``new_xy``, carried ``level``
    (``"over"`` / ``"under"``) by a gripper at vertex ``grasp``: who is on top
    at every crossing, by the rules in the module docstring.

    A crossing of a moved strand with a strand that stayed put is the same
    crossing as before, slid along the moved strand, when the unmoved strand
    crossed the moved component near there before (at most :data:`SLIDE`
    vertex spacings along it): it keeps its order. Matching is by arc length
    along the unmoved component, nearest first, not per edge: a crossing that
    slides past one of the unmoved strand's vertices (or one that lies on a
    vertex, which either edge may report) is still the same crossing.
    ``found`` / ``found_new``: the crossings before / after, when already known.
    """
    old = shape.xy[c]
    moved_v = np.any(new_xy != old, axis=1)
    moved_e = moved_v[:-1] | moved_v[1:]
    xy = list(shape.xy)
    xy[c] = new_xy
    # before the move: crossings of each unmoved component with component c, by arc length along
    # the unmoved one (and whether c was on top)
    before: dict[int, list[tuple[float, bool]]] = {}
    for x in crossings(shape.xy) if found is None else found:
        for st, ts, mv in ((x.a, x.ta, x.b), (x.b, x.tb, x.a)):
            if mv[0] != c or (st[0] == c and moved_e[st[1]]):
                continue
            before.setdefault(st[0], []).append(((st[1] + ts) * shape.spacing(st[0]), shape.upper[x.key] == mv))
    new_found = crossings(xy) if found_new is None else found_new
    after: dict[int, list[tuple[float, int]]] = {}
    for i, x in enumerate(new_found):
        ma = x.a[0] == c and bool(moved_e[x.a[1]])
        mb = x.b[0] == c and bool(moved_e[x.b[1]])
        if ma != mb:
            st, ts = (x.b, x.tb) if ma else (x.a, x.ta)
            after.setdefault(st[0], []).append(((st[1] + ts) * shape.spacing(st[0]), i))
    kept: dict[int, bool] = {}  # new crossing index -> moved strand on top
    for comp, news in sorted(after.items()):
        olds = list(before.get(comp, []))
        pairs = sorted((abs(tn - to), i, j) for i, (tn, _) in enumerate(news) for j, (to, _) in enumerate(olds)
                       if abs(tn - to) <= SLIDE * shape.spacing(comp))
        used_n, used_o = set(), set()
        for _, i, j in pairs:
            if i in used_n or j in used_o:
                continue
            used_n.add(i)
            used_o.add(j)
            kept[news[i][1]] = olds[j][1]
    upper: dict[EdgePair, Edge] = {}
    for i, x in enumerate(new_found):
        ma = x.a[0] == c and bool(moved_e[x.a[1]])
        mb = x.b[0] == c and bool(moved_e[x.b[1]])
        if not ma and not mb:
            if x.key not in shape.upper:
                raise AssertionError(f"a crossing of unmoved rope appeared at {x.point}")
            top = shape.upper[x.key]
        elif ma != mb:
            mine, other = (x.a, x.b) if ma else (x.b, x.a)
            on_top = kept.get(i, level == "over")
            top = mine if on_top else other
        else:  # the carried part crosses itself: the part nearer the gripper lies down last
            da = abs(x.a[1] + x.ta - grasp)
            db = abs(x.b[1] + x.tb - grasp)
            near, far = (x.a, x.b) if (da, x.a) < (db, x.b) else (x.b, x.a)
            top = near if level == "over" else far
        upper[x.key] = top
    return replace(shape, xy=tuple(xy), upper=upper)


def _bump(x: np.ndarray) -> np.ndarray:
    return np.where(np.abs(x) < 1.0, 0.5 * (1.0 + np.cos(np.pi * np.clip(x, -1.0, 1.0))), 0.0)


def heights(shape: RopeShape, found: Sequence[Crossing2D] | None = None
            ) -> list[tuple[np.ndarray, np.ndarray]]:
    """3D polylines ``(points (M, 3), arc lengths (M,))`` per component: the material
    vertices plus a vertex at every crossing, raised where the component is on top.

    A raise covers at most 0.45 of the distance to the next crossing along the
    rope, so it never lifts the strand where it is the lower one elsewhere.
    """
    found = crossings(shape.xy) if found is None else found
    at: list[list[float]] = [[] for _ in shape.xy]  # crossing positions per component
    tops: list[list[tuple[float, float, float]]] = [[] for _ in shape.xy]  # (s, rise, width)
    for x in found:
        top = shape.upper.get(x.key)
        if top is None:
            raise AssertionError(f"no stacking order known for the crossing at {x.point}")
        (ct, et, tt), (cl, el, tl) = ((x.a[0], x.a[1], x.ta), (x.b[0], x.b[1], x.tb)) if top == x.a \
            else ((x.b[0], x.b[1], x.tb), (x.a[0], x.a[1], x.ta))
        st = (et + tt) * shape.spacing(ct)
        sl = (el + tl) * shape.spacing(cl)
        at[ct].append(st)
        at[cl].append(sl)
        z_top = shape.base_z[cl] + 0.5 * (shape.diameters[cl] + shape.diameters[ct])
        tops[ct].append((st, max(0.0, z_top - shape.base_z[ct]), 3.0 * shape.diameters[ct]))
    out = []
    for c, pts in enumerate(shape.xy):
        h = shape.spacing(c)
        s_v = np.arange(len(pts), dtype=float) * h
        s_x = np.array(sorted(set(at[c])), dtype=float)
        s_all = np.union1d(s_v, s_x)
        xs = np.interp(s_all, s_v, pts[:, 0])
        ys = np.interp(s_all, s_v, pts[:, 1])
        z = np.full(len(s_all), shape.base_z[c])
        if shape.kinds[c] == "rope":
            srt = np.sort(np.array(at[c], dtype=float))
            for s, rise, width in tops[c]:
                others = srt[np.abs(srt - s) > 1e-12]
                gap = float(np.abs(others - s).min()) if len(others) else math.inf
                w = min(width, 0.45 * gap)
                z = np.maximum(z, shape.base_z[c] + rise * _bump((s_all - s) / w))
        out.append((np.column_stack([xs, ys, z]), s_all))
    return out
