"""Searches: A* and the iterative algorithm give the true minimal N_t (checked
against breadth-first distances in the full graph), A* lists every minimal plan,
and the bounds are admissible."""

from __future__ import annotations

from collections import deque

from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang import State
from knotlang.plan.graph import Limits, build_graph
from knotlang.plan.search import astar, distance_bound, iterative, lower_bound, sign_bound
from knotlang.topology import project
from knotlang.topology.diagram import flatten
from knotlang.topology.moves import OP_INDEX, successor_moves
from strategies import knotted_curves, random_walks, several_polylines

SETTINGS = settings(max_examples=50, deadline=None)
SLIPKNOT = "E_l - C1l- - C2u- - C3u+ - C4l+ - C5u+ - C3l+ - C2l- - C1u- - C4u+ - C5l+ - E_r"


def _project(polylines):
    try:
        return project(polylines)
    except ValueError:
        return None


def ropes(max_points: int = 11, crossings: int = 9, components: int = 1):
    shapes = [random_walks(min_points=5, max_points=max_points).map(lambda p: [p]),
              knotted_curves(min_points=30, max_points=60).map(lambda p: [p])]
    if components > 1:
        shapes.append(several_polylines(2, components, 8))
    return st.one_of(*shapes).map(_project).filter(
        lambda s: s is not None and 1 <= s.n_crossings <= crossings)


def distances_to_unknot(g) -> dict[int, int]:
    """Exact moves to the unknot from every state of a complete graph."""
    pred: dict[int, list[int]] = {}
    for s in range(g.n_expanded):
        for _, t, _ in g.out_edges(s):
            pred.setdefault(t, []).append(s)
    goal = g.unknot
    dist = {goal: 0}
    queue = deque([goal])
    while queue:
        v = queue.popleft()
        for u in pred.get(v, ()):
            if u not in dist:
                dist[u] = dist[v] + 1
                queue.append(u)
    return dist


def shortest_paths(g, dist, movable=None, late_arrange: bool = False) -> set[tuple[int, ...]]:
    """Every minimal plan of the start, as move-index tuples (brute force);
    ``late_arrange``: only those in which every AO_III is followed by a move on one
    of its crossings (an AO_III keeps its crossings' numbers as a set)."""
    out = set()
    ao3 = OP_INDEX["AO_III"]

    def walk(s, ks, last):
        if s == g.unknot:
            out.add(tuple(ks))
            return
        xs = [m[2] for m in successor_moves(g.flats[s], movable, g.arrange)] if late_arrange else None
        for k, t, op in g.out_edges(s):
            if dist.get(t) != dist[s] - 1:
                continue
            if late_arrange and last is not None and last.isdisjoint(xs[k]):
                continue
            walk(t, ks + [k], frozenset(xs[k]) if late_arrange and op == ao3 else None)
    walk(0, [], None)
    return out


def _check_minimal_plans(state, arrange):
    g = build_graph(state, arrange=arrange, jobs=1)
    dist = distances_to_unknot(g)
    res = astar(state, arrange=arrange, max_plans=1_000_000, tie_budget=None)
    assert res.n_t == dist[0]
    assert res.exhaustive
    movable = None if all(state.movable) else state.movable
    found = {p.steps for p in res.paths}
    if arrange:  # every minimal plan whose AO_IIIs come just before a move on their crossings
        # (a state it reaches both ways is expanded in full once: other orders may come too)
        assert shortest_paths(g, dist, movable, late_arrange=True) <= found <= shortest_paths(g, dist)
    else:
        assert found == shortest_paths(g, dist)
    assert [p.steps for p in res.paths] == sorted(p.steps for p in res.paths)  # move order
    return res


@SETTINGS
@given(ropes(components=2), st.booleans())
def test_astar_finds_exactly_the_minimal_plans(state, arrange):
    _check_minimal_plans(state, arrange)


# A projected random walk whose minimal untying plan needs an AO_III: 8 moves without, 7 with.
NEEDS_AO3 = ("E_l - C1u+ - C2u- - C3u- - C4u+ - C5u- - C6u+ - C7u- - C8u+ - C9l+ - C3l- - C10l- - C11l+ - "
             "C12l- - C1l+ - C8l+ - C7l- - C6l+ - C9u+ - C2l- - C12u- - C11u+ - C10u- - C4l+ - C5l- - E_r")


def test_astar_with_arrange_keeps_the_plans_that_need_ao3():
    """Following only plans whose AO_IIIs come just before a move on their crossings
    loses no plan length: here the only 7-move plans use an AO_III."""
    s = State.parse(NEEDS_AO3)
    assert astar(s).n_t == 8
    res = _check_minimal_plans(s, True)
    assert res.n_t == 7
    assert all(OP_INDEX["AO_III"] in _ops(s, p) for p in res.paths)
    # and all minimal plans, in any order, are 7 moves (the brute force without the rule)
    g = build_graph(s, arrange=True, jobs=1)
    assert len(shortest_paths(g, distances_to_unknot(g))) >= len(res.paths)


def _ops(state, path):
    from knotlang.plan.plans import follow
    return [OP_INDEX[m.op] for m in follow(state, path, arrange=True)]


@SETTINGS
@given(ropes())
def test_bounds_are_admissible_everywhere(state):
    for arrange in (False, True):
        g = build_graph(state, arrange=arrange, jobs=1)
        dist = distances_to_unknot(g)
        h = distance_bound(g.flats[g.unknot])
        for s, d in dist.items():
            assert sign_bound(g.flats[s]) <= lower_bound(g.flats[s]) <= d
            assert h(g.flats[s]) == lower_bound(g.flats[s])
        # consistent: no transition lowers the bound by more than one
        for s in range(g.n_expanded):
            for _, t, _ in g.out_edges(s):
                assert lower_bound(g.flats[s]) <= 1 + lower_bound(g.flats[t])


@SETTINGS
@given(ropes(crossings=6), ropes(crossings=6))
def test_distance_bound_is_consistent_over_every_move(a, b):
    """Between two states with every operation (crossing moves too) the bound
    changes by at most one per move and is 0 at the target: so it is admissible."""
    from knotlang.topology.word import canonical_word
    h = distance_bound(flatten(b.word))
    assert h(flatten(b.word)) == 0
    here = h(flatten(a.word))
    for m in a.moves(uncrossing=True, arrange=True, crossing=True):
        assert abs(here - h(flatten(canonical_word(m.result.word)))) <= 1, m.op


def test_bound_is_stronger_than_the_sign_count():
    from knotlang.plan.search import kind_counts
    s = State.parse(NEEDS_AO3)
    un, up, on, op = kind_counts(flatten(s.word))
    assert un + up + on + op == s.n_crossings
    assert lower_bound(flatten(s.word)) >= max(up + op, un + on)


@SETTINGS
@given(ropes())
def test_iterative_algorithm_is_minimal_among_uncrossing_plans(state):
    g = build_graph(state, jobs=1)
    res = iterative(state)
    assert res.n_t == distances_to_unknot(g)[0]
    # its plan is a real path of the graph, with as many UO_II as a minimal plan can have
    (path,) = res.paths
    s = 0
    n_uo2 = 0
    for k in path.steps:
        _, s, op = list(g.out_edges(s))[k]
        n_uo2 += op == OP_INDEX["UO_II"]
    assert s == g.unknot
    assert 2 * n_uo2 + (res.n_t - n_uo2) == state.n_crossings


def test_slipknot_plans():
    s = State.parse(SLIPKNOT)
    a = astar(s)
    assert a.n_t == 3 and len(a.paths) == 5 and a.exhaustive
    it = iterative(s)
    assert it.n_t == 3  # two UO_II and one UO_I / UO_IV


def test_tie_budget_and_bounds_are_reported():
    s = State.parse(SLIPKNOT)
    first = astar(s, tie_budget=0)
    assert first.n_t == 3 and not first.exhaustive and first.paths
    stopped = astar(s, limits=Limits(max_states=2))
    assert not stopped.complete and stopped.stopped == "max-states" and not stopped.paths


def test_progress_reports_without_changing_the_result(monkeypatch):
    """A long search reports its status through ``Limits.progress`` (the CLI shows it on a
    terminal) at most twice a second, and finds the same plans."""
    import knotlang.plan.search as S

    s = State.parse(NEEDS_AO3)
    quiet = astar(s, arrange=True)
    ticks = iter(range(10**9))
    monkeypatch.setattr(S.time, "perf_counter", lambda: next(ticks) * 0.3)  # 0.3 s per call
    seen: list[str] = []
    loud = astar(s, arrange=True, limits=Limits(progress=seen.append))
    assert [p.steps for p in loud.paths] == [p.steps for p in quiet.paths]
    assert seen and all(m.startswith("astar: ") and " states, " in m for m in seen)
