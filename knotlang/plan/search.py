"""Shortest move sequences without building whole graphs (Wakamatsu §4, issue 4).

* :func:`astar` -- best-first search to the unknotted state with an admissible,
  consistent bound (:func:`lower_bound`: a UO_II removes one positive and one
  negative crossing of the same *kind*, first visited over or first visited
  under; UO_I / UO_IV remove one crossing and AO_III none). It keeps expanding
  every state with ``f <= N_t*`` so that *all* minimal plans are found (the plan
  selector chooses among them by regrasps). With AO_III it only follows plans in
  which every AO_III comes just before a move on one of its crossings: every
  plan can be reordered into one (:func:`astar`).
* :func:`iterative` -- the seed's iterative algorithm: try to untie with as many
  UO_II as possible, i.e. the fewest UO_I / UO_IV (a 0-1 breadth-first search on
  that count); uncrossing moves only, as in the paper.
* between any two states with every move, crossing moves too: :func:`valley`
  finds the shortest "untie down to a common state, then tie up" plans from the
  two uncrossing graphs (cheap), and :func:`between` -- A* over every operation
  with the bound of :func:`distance_bound` -- either proves that nothing shorter
  exists or finds the shorter plans.

A plan comes out as a :class:`Path`: the start word and, per step, the index
of the move in ``State.moves(...)`` of the state it leaves (the same order as
:func:`knotlang.topology.moves.all_moves`), so :mod:`.plans` rebuilds the exact
moves with their labels. Ties are broken by move order: the output is
deterministic.
"""

from __future__ import annotations

import heapq
import time
from array import array
from collections import deque
from dataclasses import dataclass, field, replace
from typing import Callable

from ..topology import moves as _moves
from ..topology.diagram import flatten, unflatten
from ..topology.moves import OP_INDEX
from ..topology.state import State
from ..topology.word import canonical_word
from .graph import Limits

_UO_II = OP_INDEX["UO_II"]


@dataclass(frozen=True)
class Path:
    """A plan as data: start state (flat word) and the move index of each step."""

    start: object
    steps: tuple[int, ...]


@dataclass
class Search:
    """What a search found and what it cost."""

    method: str
    paths: list[Path] = field(default_factory=list)  # minimal plans, in move order
    n_t: int | None = None  # their length; None when no plan was found
    states: int = 0  # states generated (seen)
    transitions: int = 0  # transitions generated
    expanded: int = 0
    complete: bool = True  # False when a bound stopped it (then paths may be empty)
    exhaustive: bool = True  # every minimal plan is in ``paths`` (not cut at max_plans)
    stopped: str | None = None
    seconds: float = 0.0

    def figures(self) -> dict:
        return {"method": self.method, "states": self.states, "transitions": self.transitions,
                "expanded": self.expanded, "seconds": round(self.seconds, 6)}


_SIGN = bytes(code & 1 for code in range(256))  # translate table: 1 for a positive visit


def sign_bound(flat) -> int:
    """``max(positive, negative)`` crossings: :func:`lower_bound` without the kinds
    (weaker, and cheaper: one pass in C)."""
    if isinstance(flat, bytes):
        pos = flat.translate(_SIGN).count(1) // 2
    else:
        pos = sum(c & 1 for c in flat) // 2
    return max(pos, (len(flat) - flat.count(0)) // 2 - pos)


def kind_counts(flat) -> tuple[int, int, int, int]:
    """Crossings of a flat word by kind and sign: ``(under-first negative,
    under-first positive, over-first negative, over-first positive)``; a
    crossing is *over-first* when the rope (components in order) reaches its
    upper visit first."""
    counts = [0, 0, 0, 0]
    for k in crossing_kinds(flat).values():
        counts[k] += 1
    return counts[0], counts[1], counts[2], counts[3]


def crossing_kinds(flat) -> dict[int, int]:
    """Crossing number -> its kind and sign as an index of :func:`kind_counts`
    (the low two bits of its first visit's code: over, positive)."""
    kinds: dict[int, int] = {}
    for code in flat:
        if code and code >> 2 not in kinds:
            kinds[code >> 2] = code & 3
    return kinds


def lower_bound(flat) -> int:
    """Moves still needed to untie, at least: ``max(u-, u+) + max(o-, o+)`` over
    the :func:`kind_counts`.

    Why: no move changes a crossing's kind -- removals delete visits and AO_III
    swaps visits of *different* crossings, so a crossing's own two visits keep
    their order. A UO_II removes a bigon: its two upper visits are adjacent and so
    are its two lower ones, so both crossings are first reached on the same strand
    (same kind), and they have opposite signs. UO_I / UO_IV remove one crossing,
    AO_III none. So a move lowers ``max(-, +)`` of one kind by at most one and
    leaves the other kind alone: the bound is admissible and consistent, and never
    below the plain ``max(positive, negative)``."""
    un, up, on, op = kind_counts(flat)
    return max(un, up) + max(on, op)


def unknot_flat(n_components: int):
    return flatten(((),) * n_components)


class _Clock:
    def __init__(self, limits: Limits):
        self.t0 = time.perf_counter()
        self.deadline = None if limits.timeout is None else self.t0 + limits.timeout
        self.progress = limits.progress
        self.shown = self.t0

    def over(self, status: Callable[[], str] | None = None) -> bool:
        """Past the timeout? Also passes ``status()`` to the limits' progress
        callback, at most twice a second."""
        now = time.perf_counter()
        if self.progress is not None and status is not None and now - self.shown >= 0.5:
            self.shown = now
            self.progress(status())
        return self.deadline is not None and now > self.deadline

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0


def _enumerate(start: int, goal: int, edges, on_path, limit: int) -> tuple[list[list[int]], bool]:
    """Every start -> goal path along ``edges(s)`` (``(move index, target)``) whose
    steps satisfy ``on_path(u, v)``, in move-index order, at most ``limit``; a
    state that cannot reach the goal that way is pruned (memoised). Returns
    (paths, exhaustive)."""
    reach: dict[int, bool] = {goal: True}

    def reaches(v: int) -> bool:
        r = reach.get(v)
        if r is None:
            r = reach[v] = any(on_path(v, t) and reaches(t) for _, t in edges(v))
        return r

    out: list[list[int]] = []
    stack: list[tuple[int, list[int]]] = [(start, [])] if reaches(start) else []
    while stack:
        s, ks = stack.pop()
        if s == goal:
            out.append(ks)
            if len(out) >= limit:
                return out, not stack
            continue
        nxt = [(k, t) for k, t in edges(s) if on_path(s, t) and reaches(t)]
        for k, t in reversed(nxt):  # pushed reversed: popped in move order
            stack.append((t, ks + [k]))
    return out, True


# --------------------------------------------------------------------------
# A*
# --------------------------------------------------------------------------

def _astar(start, goal, expand, h, limits: Limits, max_plans: int, method: str,
           below: int | None = None, tie_budget: int | None = None,
           plain: Callable | None = None) -> Search:
    """Best-first search with the consistent bound ``h``. Once the first plan is
    found (its length N_t* is then proved minimal), the states with ``f = N_t*``
    are expanded too, so that every minimal plan is enumerated -- at most
    ``tie_budget`` more expansions (None: all); ``exhaustive`` says whether they
    all were. ``below``: only look for plans shorter than this.

    Memory: a heap entry is one int (f, then deepest first, then id), g is an
    array of shorts, and each expanded state keeps an int array of its
    successors' ids (-1 where one was pruned)."""
    clock = _Clock(limits)
    ids = {start: 0}
    flats = [start]
    g = array("H", [0])
    closed = bytearray(1)
    succ: dict[int, array] = {}
    heap = [_key(h(start), 0, 0)]
    res = Search(method)
    best: int | None = None
    transitions = 0
    ties_left = None
    ties_cut = False
    cap = limits.max_states
    while heap:
        key = heapq.heappop(heap)
        s = key & 0xFFFFFFFF
        if closed[s]:
            continue
        f = key >> 48
        if (best is not None and f > best) or (best is None and below is not None and f >= below):
            break
        if ties_left is not None:
            if ties_left <= 0:
                ties_cut = True
                break
            ties_left -= 1
        closed[s] = 1
        if flats[s] == goal:
            if best is None:
                best = g[s]
                ties_left = tie_budget
            continue
        if len(succ) & 63 == 0 and clock.over(
                lambda: f"{method}: {len(flats):,} states, {len(succ):,} expanded, "
                        + (f"{best}-move plan found, listing the others" if best is not None
                           else f"no plan shorter than {f} moves")):
            res.complete, res.stopped = False, "timeout"
            break
        results = expand(flats[s])
        transitions += len(results)
        edges = array("i", bytes(4 * len(results)))
        gs = g[s] + 1
        for k, r in enumerate(results):
            if r is None:  # a move the caller rules out (an end that must stay still)
                edges[k] = -1
                continue
            t = ids.get(r)
            if t is None and plain is not None:
                # a node that expands a subset of the moves of a known plain node no
                # closer to the start is that node (its plans are among the plain one's)
                p_ = plain(r)
                if p_ is not None:
                    t_ = ids.get(p_)
                    if t_ is not None and g[t_] <= gs:
                        t = t_
            if t is None:
                hr = h(r)
                if below is not None and best is None and gs + hr >= below:
                    edges[k] = -1
                    continue  # cannot lie on a plan shorter than the known one
                if cap is not None and len(flats) >= cap:
                    res.complete, res.stopped = False, "max-states"
                    edges = edges[:k]
                    break
                t = ids[r] = len(flats)
                flats.append(r)
                g.append(gs)
                closed.append(0)
                heapq.heappush(heap, _key(gs + hr, gs, t))
            elif gs < g[t]:  # never for a closed state (consistent bound)
                g[t] = gs
                heapq.heappush(heap, _key(gs + h(r), gs, t))
            edges[k] = t
        succ[s] = edges
        if res.stopped:
            break
    res.states, res.transitions, res.expanded = len(flats), transitions, len(succ)
    goal_id = ids.get(goal)
    if best is not None and goal_id is not None:
        res.n_t = best

        def out(v):
            return ((k, t) for k, t in enumerate(succ.get(v, ())) if t >= 0)

        paths, res.exhaustive = _enumerate(0, goal_id, out,
                                           lambda u, v: g[v] == g[u] + 1 and g[v] <= best,
                                           max_plans)
        res.paths = [Path(start, tuple(p)) for p in paths]
        if res.stopped or ties_cut:  # the optimum is proved, but not every tie was seen
            res.exhaustive = False
    res.seconds = clock.elapsed()
    return res


def _key(f: int, g: int, s: int) -> int:
    """Heap order: smallest f, then largest g (deepest first), then smallest id."""
    return (f << 48) | ((0xFFFF - g) << 32) | s


TIE_BUDGET = 20_000  # expansions spent looking for more minimal plans once one is found


def astar(state: State, *, arrange: bool = False, limits: Limits | None = None,
          max_plans: int = 64, tie_budget: int | None = TIE_BUDGET,
          still: frozenset = frozenset()) -> Search:
    """Minimal untying plans of ``state`` (up to ``max_plans``), best-first with
    the bound :func:`lower_bound` (:func:`sign_bound` without AO_III, where the
    kinds rarely prune: docs/planning.md); see :func:`_astar` for ``tie_budget``.
    ``still``: ends ``(component, "E_l"|"E_r")`` never pulled out (UO_IV): read
    backwards, the tying plans never carry them (a clamped end).

    With ``arrange`` the search follows only plans in which every AO_III is
    followed at once by a move on one of its three crossings (the plans found
    are the minimal plans of that form). Nothing is lost: an AO_III followed by a
    move on other crossings commutes with it -- a bigon, triangle, kink or end
    move on crossings outside the triangle does not touch the triangle's faces
    (a face bounded by other crossings cannot contain the triangle's rope, which
    would have to cross its sides) -- so any plan can be rewritten, AO_IIIs
    moved later, into one of that form with the same moves; and a plan cannot
    end with an AO_III. A state reached by an AO_III is a node of its own,
    ``(flat, frozenset(crossings))``, that expands only those moves -- unless the
    state is known as a plain node no further from the start, which stands in for
    it (so other orders of the same moves may be listed too). It halves the
    states A* generates on rosette-9-laid (docs/planning.md)."""
    movable = None if all(state.movable) else state.movable
    still = frozenset(still)
    if not arrange:  # the kinds prune < 2 % more here (docs/planning.md) and cost 15 %
        return _astar(flatten(state.word), unknot_flat(len(state.components)),
                      lambda flat: _moves.successors(flat, movable, False, still)[0], sign_bound,
                      limits or Limits(), max_plans, "astar", tie_budget=tie_budget)
    known: dict = {}  # bounds of the last expanded state's successors, from its own counts

    def expand(node):
        tag = _tag(node)
        flat = node if tag is None else node[0]
        kinds = crossing_kinds(flat)
        counts = [0, 0, 0, 0]
        for k in kinds.values():
            counts[k] += 1
        known.clear()
        out = []
        for r, op, xs in _moves.successor_moves(flat, movable, True, still, tag):
            if r is None:
                out.append(None)
                continue
            if op == "AO_III":
                r = (r, frozenset(xs))
                known[r] = max(counts[0], counts[1]) + max(counts[2], counts[3])
            else:
                c = counts.copy()
                for x in xs:
                    c[kinds[x]] -= 1
                known[r] = max(c[0], c[1]) + max(c[2], c[3])
            out.append(r)
        return out

    def h(node):
        v = known.get(node)
        return v if v is not None else lower_bound(node if _tag(node) is None else node[0])

    return _astar(flatten(state.word), unknot_flat(len(state.components)), expand, h,
                  limits or Limits(), max_plans, "astar", tie_budget=tie_budget,
                  plain=lambda node: node[0] if _tag(node) is not None else None)


def _tag(node) -> frozenset | None:
    """The AO_III crossings of a search node ``(flat, crossings)``, None for a plain
    flat word (bytes, or a tuple of ints beyond 63 crossings)."""
    return node[-1] if type(node) is tuple and node and type(node[-1]) is frozenset else None


# --------------------------------------------------------------------------
# the seed's iterative algorithm
# --------------------------------------------------------------------------

def iterative(state: State, *, limits: Limits | None = None) -> Search:
    """Wakamatsu §4: untie with alpha UO_II and beta UO_I/UO_IV (2 alpha + beta = n),
    alpha as large as possible. A 0-1 breadth-first search on beta: the states it
    has explored when it reaches the unknot are the seed's last, successful
    round (its figures are comparable with the paper's 1,512 / 5,113)."""
    limits = limits or Limits()
    clock = _Clock(limits)
    movable = None if all(state.movable) else state.movable
    goal_flat = unknot_flat(len(state.components))
    start = flatten(state.word)
    ids = {start: 0}
    flats = [start]
    cost = [0]
    parent: list[tuple[int, int]] = [(-1, -1)]
    done = bytearray(1)
    queue = deque([0])
    res = Search("iterative")
    found = None
    succ_count: dict[int, int] = {}
    while queue:
        s = queue.popleft()
        if done[s]:
            continue
        if found is not None and cost[s] > cost[found]:
            break
        done[s] = 1
        if flats[s] == goal_flat:
            found = s if found is None else found
            continue
        if len(succ_count) & 255 == 0 and clock.over(
                lambda: f"iterative: {len(flats):,} states, {len(succ_count):,} expanded, "
                        f"{cost[s]} UO_I / UO_IV so far"):
            res.complete, res.stopped = False, "timeout"
            break
        results, ops = _moves.successors(flats[s], movable, False)
        succ_count[s] = len(results)
        for k, (r, op) in enumerate(zip(results, ops)):
            c = cost[s] + (op != _UO_II)
            t = ids.get(r)
            if t is None:
                if limits.max_states is not None and len(flats) >= limits.max_states:
                    res.complete, res.stopped = False, "max-states"
                    break
                t = ids[r] = len(flats)
                flats.append(r)
                cost.append(c)
                parent.append((s, k))
                done.append(0)
            elif c < cost[t] and not done[t]:
                cost[t] = c
                parent[t] = (s, k)
            else:
                continue
            if op == _UO_II:
                queue.appendleft(t)
            else:
                queue.append(t)
        if res.stopped:
            break
    res.states, res.expanded = len(flats), len(succ_count)
    res.transitions = sum(succ_count.values())
    if found is not None:
        steps = []
        s = found
        while parent[s][0] >= 0:
            s, k = parent[s]
            steps.append(k)
        res.paths = [Path(start, tuple(reversed(steps)))]
        res.n_t = len(steps)
        res.exhaustive = False  # one plan per round, as in the seed
    res.seconds = clock.elapsed()
    return res


# --------------------------------------------------------------------------
# between any two states, crossing moves too
# --------------------------------------------------------------------------

def _neighbours(flat, components, arrange: bool) -> list:
    """Canonical results of every move (uncrossing, arranging, crossing), in move order."""
    movable = tuple(c.movable for c in components)
    word = unflatten(flat)
    return [flatten(canonical_word(m.result))
            for m in _moves.all_moves(word, movable, arrange=arrange, crossing=True)]


def distance_bound(target) -> Callable[[object], int]:
    """Moves from a state to ``target``, at least: every operation changes the
    crossings of one kind only (:func:`lower_bound`; a CO_II adds a pair of one
    kind, CO_I / CO_IV one crossing), the positive and the negative ones by at
    most one each."""
    t = kind_counts(target)

    def h(flat) -> int:
        c = kind_counts(flat)
        return max(abs(c[0] - t[0]), abs(c[1] - t[1])) + max(abs(c[2] - t[2]), abs(c[3] - t[3]))
    return h


def valley(source: State, target: State, *, arrange: bool = False,
           limits: Limits | None = None, max_plans: int = 64) -> tuple[Search, list[tuple[Path, Path]]]:
    """Minimal plans among those that only uncross (and arrange) from ``source``
    down to some state M, then only cross up to ``target`` -- untie, then tie:
    min over M of d(source, M) + d(target, M) in the two uncrossing graphs. Each
    plan is ``(path source -> M, untying path target -> M)``; the second half is
    reversed (Theorem 1) by the caller."""
    from .graph import build_graph

    limits = limits or Limits()
    clock = _Clock(limits)
    res = Search("valley")
    graphs = []
    for st in (source, target):
        budget = None if limits.timeout is None else max(0.0, limits.timeout - clock.elapsed())
        graphs.append(build_graph(st, arrange=arrange, jobs=1,
                                  limits=replace(limits, timeout=budget)))
    gs_, gt = graphs
    res.states = gs_.n_states + gt.n_states
    res.transitions = gs_.n_transitions + gt.n_transitions
    res.expanded = gs_.n_expanded + gt.n_expanded
    res.complete = gs_.complete and gt.complete
    res.stopped = gs_.stopped or gt.stopped
    ds, dt = _bfs(gs_), _bfs(gt)
    common = [(ds[i] + dt[j], f) for f, i in gs_.index.items() if (j := gt.index.get(f)) is not None
              and i in ds and j in dt]
    pairs: list[tuple[Path, Path]] = []
    if common:
        u = min(c for c, _ in common)
        res.n_t = u
        meet = sorted((f for c, f in common if c == u), key=tuple)
        for f in meet:
            mi, mj = gs_.index[f], gt.index[f]
            fwd, ex1 = _graph_paths(gs_, ds, mi, max_plans)
            back, ex2 = _graph_paths(gt, dt, mj, max_plans)
            res.exhaustive = res.exhaustive and ex1 and ex2
            for a_ in fwd:
                for b_ in back:
                    if len(pairs) >= max_plans:
                        res.exhaustive = False
                        break
                    pairs.append((Path(gs_.flats[0], tuple(a_)), Path(gt.flats[0], tuple(b_))))
    res.seconds = clock.elapsed()
    return res, pairs


def _bfs(graph) -> dict[int, int]:
    """Moves from the start to every state of a built graph."""
    dist = {0: 0}
    queue = deque([0])
    while queue:
        s = queue.popleft()
        if s >= graph.n_expanded:
            continue
        for _, t, _ in graph.out_edges(s):
            if t not in dist:
                dist[t] = dist[s] + 1
                queue.append(t)
    return dist


def _graph_paths(graph, dist: dict[int, int], target: int, limit: int) -> tuple[list[list[int]], bool]:
    """Shortest start -> target paths of a built graph, as move indices."""
    d = dist[target]

    def out(s):
        return ((k, t) for k, t, _ in graph.out_edges(s)) if s < graph.n_expanded else ()

    return _enumerate(0, target, out,
                      lambda u, v: dist.get(v) == dist[u] + 1 and dist[v] <= d, limit)


def between(source: State, target: State, *, arrange: bool = False,
            limits: Limits | None = None, max_plans: int = 64, below: int | None = None) -> Search:
    """Shortest plans from ``source`` to ``target`` with every operation, by A*
    with :func:`distance_bound`; ``below``: only plans shorter than this."""
    comps = source.components
    return _astar(flatten(source.word), flatten(target.word),
                  lambda f: _neighbours(f, comps, arrange), distance_bound(flatten(target.word)),
                  limits or Limits(), max_plans, "astar-all-moves", below=below,
                  tie_budget=TIE_BUDGET)
