"""Force-directed relaxation that never changes the planar map.

Forces: springs with a rest length below the bend spacing keep the rope under
gentle tension (loose loops contract), nodes and non-incident edges push each
other apart (the rope's thickness, so strands stay evenly spaced), a bending
force straightens each rope through its bends and (harder) through every
crossing so strands cross cleanly, an angular force opens each crossing towards
a right angle, and a weak pull keeps the parts together.

Planarity is kept by a directional form of the PrEd rule (Bertault 2000): for
each node and each nearby edge it is not on, a line separates them, and neither
may cross more than half way to that line (sliding along it, or moving away, is
free); so no node can pass through an edge and the drawing stays isotopic: same
rotations, same faces, same outer face. The limits apply to each node's total
movement since the last neighbour search (see :meth:`Relaxation.refresh`).

Every few steps the subdivision adapts: long edges are split at their midpoint
(the drawing does not change), and a bend whose two edges are short is removed
when the triangle it spans is empty (so no rope can be in the way); rope tails
longer than a few edges give up bends more readily, so the tension pulls them in
and the ends stick out a little instead of wandering around the knot.
"""

from __future__ import annotations

import numpy as np

from .geometry import close_points, near_pairs
from .planar_map import CROSSING, END, PlanarMap

SPRING = 1.0
REST = 0.6  # spring rest length; bends sit about 0.7 apart
TENSION = 0.0  # a constant pull along the rope: it shortens slack curves
REPEL = 0.6
REPEL_RANGE = 1.6  # the rope's "thickness": strands settle about this far apart
EDGE_REPEL = 0.8
EDGE_RANGE = 0.9
BENDING = 0.6
CROSS_BENDING = 2.0
OBJECT_BENDING = 30.0
CROSS_ANGLE = 2.0
GRAVITY = 0.03
SPLIT_AT = 1.5
MERGE_AT = 1.3  # drop a bend when its two edges together are shorter
TAIL_EDGES = 3
OBJECT_TAIL_EDGES = 6
OBJECT_REST = 0.9  # objects are rigid: no tension shortens them
OBJECT_LINE = 3.0
LOOP_EDGES = 6
MIN_EDGES = 4
MOMENTUM = 0.85
MARGIN = 0.8
CLEARANCE_FLOOR = 1e-3  # closest a node may come to an edge it is not on
REFRESH_EVERY = 10
ADAPT_EVERY = 15
START_TEMPERATURE = 0.3  # largest step at first, shrinking 0.5% a step
ARM_GAP = np.radians(5.0)  # a merge leaves the arms of a crossing at least this far apart


class Relaxation:
    """Relax the drawing of the segments ``segments`` of ``pm`` in place.

    ``pos`` maps node -> position; it is updated and grows or shrinks as the
    subdivision adapts. Components in ``rigid`` (objects) bend much less.
    """

    def __init__(self, pm: PlanarMap, segments: list[int], pos: dict[int, np.ndarray],
                 rigid: frozenset[int] = frozenset()):
        self.pm = pm
        self.segments = sorted(segments)
        self.pos = pos
        self.rigid = rigid
        self.components = sorted({pm.seg_component[g] for g in self.segments})
        self.steps = 0
        self._index()

    # -- structure --------------------------------------------------------
    def _index(self) -> None:
        pm = self.pm
        nodes = sorted({v for g in self.segments for v in pm.seg_nodes[g]})
        self.nodes = nodes
        loc = {v: i for i, v in enumerate(nodes)}
        edges, triples, weights = [], [], []
        for g in self.segments:
            p = [loc[v] for v in pm.seg_nodes[g]]
            edges.extend((p[i], p[i + 1]) for i in range(len(p) - 1))
        for c in self.components:
            path = pm.path(c)
            w = OBJECT_BENDING if c in self.rigid else BENDING
            for i in range(1, len(path) - 1):
                triples.append((loc[path[i - 1]], loc[path[i]], loc[path[i + 1]]))
                weights.append(max(w, CROSS_BENDING) if pm.kinds[path[i]] == CROSSING else w)
        quads = [[loc[v], *(loc[w] for w in rot)]
                 for v, rot in sorted(pm.ccw(set(self.segments)).items()) if pm.kinds[v] == CROSSING]
        self.E = np.array(edges, dtype=int).reshape(-1, 2)
        rigid_seg = [pm.seg_component[g] in self.rigid for g in self.segments for _ in range(len(pm.seg_nodes[g]) - 1)]
        self.rest = np.where(np.array(rigid_seg, dtype=bool), OBJECT_REST, REST)
        self.tension = np.where(np.array(rigid_seg, dtype=bool), 0.0, TENSION)
        self.lines = [np.array(sorted({loc[v] for v in pm.path(c)})) for c in self.components if c in self.rigid]
        self.T = np.array(triples, dtype=int).reshape(-1, 3)
        self.Tw = np.array(weights, dtype=float)[:, None]
        self.Q = np.array(quads, dtype=int).reshape(-1, 5)
        n = len(nodes)
        self.incident = np.zeros((n, len(self.E)), dtype=bool)
        r = np.arange(len(self.E))
        self.incident[self.E[:, 0], r] = True
        self.incident[self.E[:, 1], r] = True
        adj = np.zeros((n, n), dtype=bool)
        adj[self.E[:, 0], self.E[:, 1]] = adj[self.E[:, 1], self.E[:, 0]] = True
        np.fill_diagonal(adj, True)
        # Along one strand, the next edge does not push a node and nodes two
        # steps apart do not repel (a loose strand then contracts under the
        # springs until other rope pushes back). Across a crossing they do: that
        # keeps the four arms apart.
        self.edge_exempt = self.incident.copy()
        two = adj.copy()
        if len(self.T):
            eid = {(int(a), int(b)): k for k, (a, b) in enumerate(self.E)}
            eid.update({(b, a): k for (a, b), k in list(eid.items())})
            T = self.T
            e_bc = np.array([eid[(int(b), int(c))] for _, b, c in T])
            e_ab = np.array([eid[(int(a), int(b))] for a, b, _ in T])
            self.edge_exempt[T[:, 0], e_bc] = True
            self.edge_exempt[T[:, 2], e_ab] = True
            two[T[:, 0], T[:, 2]] = two[T[:, 2], T[:, 0]] = True
        self.adjacent = two
        # Jacobi step sizes: the stiffness each node feels from springs and bending
        h = np.bincount(self.E.ravel(), minlength=n) * SPRING + 1.0
        if len(self.T):
            tw = self.Tw[:, 0]
            h += np.bincount(self.T[:, 1], 4 * tw, n) + np.bincount(self.T[:, 0], tw, n) + np.bincount(self.T[:, 2], tw, n)
        for line in self.lines:
            h[line] += OBJECT_LINE
        self.rate = 1.0 / h
        self.X = np.array([self.pos[v] for v in nodes], dtype=float)
        self.V = np.zeros_like(self.X)
        self.refresh()

    def _store(self) -> None:
        for v, x in zip(self.nodes, self.X):
            self.pos[v] = x

    # -- adapting the subdivision -----------------------------------------
    def adapt(self) -> bool:
        """Split long edges, drop bends on short ones, retract long tails.

        Returns whether the subdivision changed.
        """
        self._store()
        changed = False
        for g in self.segments:
            changed |= self._split(g)
        ids = np.array(sorted({v for g in self.segments for v in self.pm.seg_nodes[g]}))
        table = (ids, np.array([self.pos[v] for v in ids], dtype=float))
        for g in self.segments:
            changed |= self._merge(g, table)
        if changed:
            self._index()
        return changed

    def _wanted(self, p: list[int]) -> int:
        return LOOP_EDGES if p[0] == p[-1] else MIN_EDGES

    def _split(self, g: int) -> bool:
        pm, pos = self.pm, self.pos
        p = pm.seg_nodes[g]
        changed, i = False, 0
        while i < len(p) - 1:
            a, b = pos[p[i]], pos[p[i + 1]]
            if np.hypot(*(b - a)) > SPLIT_AT:
                pos[pm.split_edge(g, i)] = (a + b) / 2
                changed = True
            else:
                i += 1
        while len(p) - 1 < self._wanted(p):
            i = max(range(len(p) - 1), key=lambda k: float(np.hypot(*(pos[p[k + 1]] - pos[p[k]]))))
            pos[pm.split_edge(g, i)] = (pos[p[i]] + pos[p[i + 1]]) / 2
            changed = True
        return changed

    def _merge(self, g: int, table: tuple[np.ndarray, np.ndarray]) -> bool:
        pm, pos = self.pm, self.pos
        p = pm.seg_nodes[g]
        want = self._wanted(p)
        changed = False
        limit = MERGE_AT
        if pm.kinds[p[0]] == END or pm.kinds[p[-1]] == END:
            tail = OBJECT_TAIL_EDGES if pm.seg_component[g] in self.rigid else TAIL_EDGES
            if len(p) - 1 > tail:
                limit = SPLIT_AT  # a long tail gives up bends more easily and so retracts
        i = 1
        while i < len(p) - 1 and len(p) - 1 > want:
            a, b, c = pos[p[i - 1]], pos[p[i]], pos[p[i + 1]]
            if (np.hypot(*(b - a)) + np.hypot(*(c - b)) < limit
                    and _triangle_empty(a, b, c, table, p[i - 1:i + 2])
                    and self._keeps_arms(p[i - 1], p[i], p[i + 1]) and self._keeps_arms(p[i + 1], p[i], p[i - 1])):
                _forget(table, p[i])
                del pos[p[i]], p[i]
                changed = True
            else:
                i += 1
        return changed

    def _keeps_arms(self, x: int, old: int, new: int) -> bool:
        """Does crossing node ``x`` keep the cyclic order of its four arms, each at least
        :data:`ARM_GAP` from the next, when its arm to ``old`` is pointed at ``new``
        instead? An empty triangle is not enough next to a crossing: the new arm can
        swing past (or onto) another arm that lies just outside it, which turns the
        crossing (found by hypothesis: a 10-crossing state drawn non-planar)."""
        pm, pos = self.pm, self.pos
        if pm.kinds[x] != CROSSING:
            return True
        arms = []
        for g in self.segments:
            q = pm.seg_nodes[g]
            if q[0] == x:
                arms.append(q[1])
            if q[-1] == x:
                arms.append(q[-2])

        def order(nbs: list[int], to: dict[int, np.ndarray]) -> tuple[list[int], float]:
            ang = {v: float(np.arctan2(*(to[v] - pos[x])[::-1])) for v in nbs}
            seq = sorted(nbs, key=lambda v: ang[v])
            gaps = [(ang[seq[(k + 1) % len(seq)]] - ang[seq[k]]) % (2 * np.pi) for k in range(len(seq))]
            return seq, min(gaps, default=np.pi)

        before, _ = order(arms, pos)
        swapped = {**pos, old: pos[new]}
        after, gap = order(arms, swapped)
        if gap < ARM_GAP:
            return False
        k = before.index(after[0])
        return before[k:] + before[:k] == after

    # -- neighbourhoods and clearance ------------------------------------
    def refresh(self) -> None:
        """Dense pass: candidate pairs for the repulsions and the clearance constraints.

        For every node ``v`` and edge ``e`` it is not on, closer than ``MARGIN``,
        the line through the point ``q`` of ``e`` nearest to ``v``, normal to
        ``v - q``, separates them (``q`` is a projection onto a convex set). The
        pair cannot touch while ``v`` has moved less than ``d/2`` towards that
        line and both ends of ``e`` less than ``d/2`` towards ``v`` (PrEd with
        directions: sliding along an edge or moving away is free). The limits
        apply to each node's total movement since this pass, which also stays
        below ``MARGIN / 2`` so that no farther pair can close in unseen.

        No pair may close in below ``CLEARANCE_FLOOR``: the separating direction
        of a nearly touching pair is only known to rounding error over the
        distance, and a node sliding along a hair's breadth from an edge could
        otherwise slip through it in floating point.
        """
        X, E = self.X, self.E
        A, B = X[E[:, 0]], X[E[:, 1]]
        w, e = near_pairs(X, A, B, EDGE_RANGE + MARGIN)
        ab = B[e] - A[e]
        t = np.clip(np.einsum("ij,ij->i", X[w] - A[e], ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300),
                    0.0, 1.0)
        off = X[w] - (A[e] + t[:, None] * ab)
        d = np.sqrt(np.einsum("ij,ij->i", off, off))
        con = (d < MARGIN) & ~self.incident[w, e]
        cw, ce, cd = w[con], e[con], d[con]
        nrm = off[con] / np.maximum(cd, 1e-300)[:, None]
        c = 0.49 * np.maximum(cd - CLEARANCE_FLOOR, 0.0)
        self.con_node = np.concatenate([cw, E[ce, 0], E[ce, 1]])
        self.con_dir = np.concatenate([-nrm, nrm, nrm])
        self.con_lim = np.concatenate([c, c, c])
        self.moved = np.zeros_like(X)
        self.max_moved = 0.0
        keep = (d < EDGE_RANGE + MARGIN) & ~self.edge_exempt[w, e]
        self.ne_pairs = (w[keep], e[keep])
        i, j = close_points(X, REPEL_RANGE + MARGIN)
        keep = ~self.adjacent[i, j]
        self.nn_pairs = (i[keep], j[keep])
        self.since_refresh = 0

    def _allowed(self, move: np.ndarray) -> np.ndarray:
        """The largest fraction in [0, 1] of each node's move the constraints allow."""
        n = len(move)
        frac = np.ones(n)
        k = self.con_node
        if len(k):
            toward = np.einsum("ij,ij->i", move[k], self.con_dir)
            room = self.con_lim - np.einsum("ij,ij->i", self.moved[k], self.con_dir)
            r = np.where(toward > 1e-300, np.maximum(room, 0.0) / np.maximum(toward, 1e-300), np.inf)
            np.minimum.at(frac, k, r)
        # total movement since the dense pass stays inside half the margin
        a = np.einsum("ij,ij->i", move, move)
        b = np.einsum("ij,ij->i", move, self.moved)
        cc = np.einsum("ij,ij->i", self.moved, self.moved) - (MARGIN / 2) ** 2
        disc = np.maximum(b * b - a * cc, 0.0)
        lim = np.where(a > 0, (-b + np.sqrt(disc)) / np.maximum(a, 1e-300), np.inf)
        return np.clip(np.minimum(frac, lim), 0.0, 1.0)

    # -- forces -----------------------------------------------------------
    def forces(self) -> np.ndarray:
        X, E = self.X, self.E
        idx: list[np.ndarray] = []
        val: list[np.ndarray] = []

        def add(i: np.ndarray, f: np.ndarray) -> None:
            idx.append(i)
            val.append(f)

        # springs (rest length below the bend spacing: the rope is under tension)
        d = X[E[:, 1]] - X[E[:, 0]]
        ln = np.maximum(np.sqrt(np.einsum("ij,ij->i", d, d)), 1e-12)
        f = ((SPRING * (ln - self.rest) + self.tension) / ln)[:, None] * d
        add(E[:, 0], f)
        add(E[:, 1], -f)
        # node-node repulsion, smooth cut-off at REPEL_RANGE
        i, j = self.nn_pairs
        if len(i):
            dv = X[i] - X[j]
            r2 = np.maximum(np.einsum("ij,ij->i", dv, dv), 1e-18)
            mag = np.where(r2 < REPEL_RANGE**2, REPEL * (1.0 / r2 - 1.0 / REPEL_RANGE**2) / np.sqrt(r2), 0.0)
            f = mag[:, None] * dv
            add(i, f)
            add(j, -f)
        # node-edge repulsion (the node is pushed off, the edge's ends pushed back)
        w, e = self.ne_pairs
        if len(w):
            a, b = X[E[e, 0]], X[E[e, 1]]
            ab = b - a
            den = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-18)
            te = np.clip(np.einsum("ij,ij->i", X[w] - a, ab) / den, 0.0, 1.0)[:, None]
            dv = X[w] - (a + te * ab)
            dd = np.maximum(np.sqrt(np.einsum("ij,ij->i", dv, dv)), 1e-9)[:, None]
            push = np.where(dd < EDGE_RANGE, EDGE_REPEL * (1.0 / dd - 1.0 / EDGE_RANGE) / dd, 0.0) * dv
            add(w, push)
            add(E[e, 0], -push * (1 - te))
            add(E[e, 1], -push * te)
        # bending: gradient of sum w/2 |a - 2b + c|^2 along each rope
        if len(self.T):
            T = self.T
            v = (X[T[:, 0]] - 2 * X[T[:, 1]] + X[T[:, 2]]) * self.Tw
            add(T[:, 1], 2 * v)
            add(T[:, 0], -v)
            add(T[:, 2], -v)
        # crossings: turn the four arms towards right angles (the gradient of
        # CROSS_ANGLE/2 * sum (gap - 90deg)^2, so no net force or torque)
        if len(self.Q):
            arms = X[self.Q[:, 1:]] - X[self.Q[:, 0]][:, None, :]  # (k,4,2), counter-clockwise
            ang = np.arctan2(arms[..., 1], arms[..., 0])
            err = (ang[:, [1, 2, 3, 0]] - ang) % (2 * np.pi) - np.pi / 2  # gap arm i -> i+1
            ln2 = np.maximum(np.einsum("ijk,ijk->ij", arms, arms), 1e-24)
            perp = np.stack([-arms[..., 1], arms[..., 0]], axis=2) / ln2[..., None]  # d(angle)/d(arm)
            f = (CROSS_ANGLE * (err - err[:, [3, 0, 1, 2]]))[..., None] * perp
            add(self.Q[:, 1:].ravel(), f.reshape(-1, 2))
            add(self.Q[:, 0], -f.sum(axis=1))
        # objects: every node is drawn towards the object's best-fit straight line
        for line in self.lines:
            P = X[line]
            mid = P.mean(axis=0)
            _, _, vt = np.linalg.svd(P - mid, full_matrices=False)
            axis = vt[0]
            on = mid + np.outer((P - mid) @ axis, axis)
            add(line, OBJECT_LINE * (on - P))
        add(np.arange(len(X)), -GRAVITY * (X - X.mean(axis=0)))
        ii = np.concatenate(idx)
        vv = np.concatenate(val)
        n = len(X)
        return np.stack([np.bincount(ii, vv[:, 0], n), np.bincount(ii, vv[:, 1], n)], axis=1)

    def step(self, temperature: float, rate: float = 0.5) -> float:
        """One damped-momentum step within the clearance constraints; the largest move."""
        if self.since_refresh >= REFRESH_EVERY or self.max_moved > 0.4 * MARGIN:
            self.refresh()
        F = self.forces()
        push = (rate * self.rate)[:, None] * F
        move = MOMENTUM * self.V + push
        if np.einsum("ij,ij->", move, F) < 0:  # overshot: restart from rest
            move = push
        ln = np.sqrt(np.einsum("ij,ij->i", move, move))
        move *= np.where(ln > temperature, temperature / np.maximum(ln, 1e-300), 1.0)[:, None]
        move *= self._allowed(move)[:, None]
        self.moved += move
        self.max_moved = float(np.abs(self.moved).max()) if len(move) else 0.0
        self.V = move
        self.X = self.X + move
        self.since_refresh += 1
        self.steps += 1
        return float(np.sqrt(np.einsum("ij,ij->i", move, move)).max()) if len(move) else 0.0

    def run(self, max_steps: int = 2000, min_steps: int = 200, window: int = 40,
            tol: float = 0.03) -> int:
        """Relax until no node moves more than ``tol`` (net) over ``window`` steps,
        or ``max_steps``; returns the steps taken.

        The subdivision adapts during the first half only: split and merge can
        trade a bend back and forth forever, and the second half settles.
        """
        adapt_until = max_steps // 2
        mark, marked_at = self.X.copy(), 0
        for k in range(max_steps):
            if k % ADAPT_EVERY == 0 and k < adapt_until and self.adapt():
                mark, marked_at = self.X.copy(), k
            self.step(START_TEMPERATURE * 0.995 ** k + 0.01)
            if k - marked_at >= window:
                if k >= min_steps and np.abs(self.X - mark).max() < tol:
                    if k < adapt_until and not self.adapt():
                        break  # settled and nothing left to adapt
                    if k >= adapt_until:
                        break
                mark, marked_at = self.X.copy(), k
        self._store()
        return self.steps


def _forget(table: tuple[np.ndarray, np.ndarray], node: int) -> None:
    """Take a removed node out of the emptiness test."""
    ids, pts = table
    pts[ids == node] = np.nan


def _triangle_empty(a, b, c, table: tuple[np.ndarray, np.ndarray], own: list[int]) -> bool:
    """No other node lies in the closed triangle ``abc``."""
    ids, pts = table

    def side(p, q):
        return (q[0] - p[0]) * (pts[:, 1] - p[1]) - (q[1] - p[1]) * (pts[:, 0] - p[0])

    s1, s2, s3 = side(a, b), side(b, c), side(c, a)
    inside = ((s1 >= 0) & (s2 >= 0) & (s3 >= 0)) | ((s1 <= 0) & (s2 <= 0) & (s3 <= 0))
    inside &= ~np.isin(ids, own)
    return not bool(inside.any())
