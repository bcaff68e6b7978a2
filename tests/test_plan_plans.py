"""Plans as moves: every step is a move of its state, tying plans are reversed
untying plans (Theorem 1) made of the core's own crossing moves, labels follow
the user's words, and plans between knotted states are minimal."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang import State
from knotlang.plan import plan, plan_between, reverse_plan, tying_plans, untying_plans
from knotlang.plan.plans import step_json
from knotlang.topology import project
from knotlang.topology.moves import INVERSE
from strategies import knotted_curves, random_walks, rope_and_rod

SETTINGS = settings(max_examples=40, deadline=None)
SLIPKNOT = "E_l - C1l- - C2u- - C3u+ - C4l+ - C5u+ - C3l+ - C2l- - C1u- - C4u+ - C5l+ - E_r"
OVERHAND = "E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r"
FIGURE8 = "E_l - C1u- - C2l- - C3u+ - C4l+ - C2u- - C1l- - C4u+ - C3l+ - E_r"


def _project(polylines, kinds=None):
    try:
        return project(polylines, kinds)
    except ValueError:
        return None


def ropes(crossings: int = 8):
    shapes = st.one_of(random_walks(min_points=5, max_points=11).map(lambda p: [p]),
                       knotted_curves(min_points=30, max_points=60).map(lambda p: [p]))
    return shapes.map(_project).filter(lambda s: s is not None and 1 <= s.n_crossings <= crossings)


def assert_chain(moves, source: State, target: State, crossing: bool) -> None:
    """Each move is one the core lists for its state, and they chain up."""
    assert moves[0].source == source and moves[-1].result == target
    for a, b in zip(moves, moves[1:]):
        assert a.result == b.source and a.result.labels == b.source.labels
    for m in moves:
        listed = m.source.moves(arrange=True, crossing=crossing)
        assert any((x.op, x.segments, x.end, x.over, x.result) == (m.op, m.segments, m.end, m.over,
                                                                   m.result) for x in listed), m


@settings(max_examples=25, deadline=None)
@given(ropes(crossings=6), st.booleans())
def test_tying_plans_are_reversed_untying_plans(state, arrange):
    untie = untying_plans(state, arrange=arrange, max_plans=3)
    tie = tying_plans(state, arrange=arrange, max_plans=3)
    assert untie.minimal and tie.minimal and tie.n_t == untie.n_t
    for u, t in zip(untie.plans, tie.plans):
        assert_chain(u.moves, state, State.unknot(), crossing=False)
        for a, b in zip(u.moves, reversed(t.moves)):
            assert b.op == INVERSE[a.op]
            assert (b.source, b.result) == (a.result, a.source)
            assert sorted(b.crossings) == sorted(a.crossings)  # the labels the untying removes
            assert b.result.labels == a.source.labels
        assert t.moves[-1].result.labels == state.labels
        assert [m.op for m in reverse_plan(t.moves)] == [m.op for m in u.moves]
    # the crossing moves are exactly moves the core lists (checked on the first plan)
    assert_chain(tie.plans[0].moves, State.unknot(), state, crossing=True)


def test_tying_labels_follow_the_target_word():
    s = State.parse("E_l - C7u- - C2l- - C9u- - C7l- - C2u- - C9l- - E_r")  # overhand, own names
    (p, *_) = tying_plans(s).plans
    made = [lab for m in p.moves for lab in m.crossings]
    assert sorted(made) == ["C2", "C7", "C9"]
    assert p.moves[-1].result.labels == s.labels


def test_rope_and_object_plans_never_move_the_object():
    s = State.parse("r: E_l - C1l+ - C2l+ - C3u+ - C1u+ - E_r; object rod: E_l - C3l+ - C2u+ - E_r")
    res = untying_plans(s)
    assert res.plans
    for m in res.plans[0].moves:
        if m.end:
            assert m.end[0] == "r"
    assert res.plans[0].moves[-1].result.n_crossings == 0


@settings(max_examples=15, deadline=None)
@given(rope_and_rod(max_points=14))
def test_plans_with_a_rigid_object(shape):
    polylines, kinds = shape
    s = _project(polylines, kinds)
    if s is None or not 1 <= s.n_crossings <= 8:
        return
    tie = tying_plans(s, max_plans=2)
    assert tie.plans
    assert_chain(tie.plans[0].moves, State.unknot(list(s.components)), s, crossing=True)


def test_slipknot_to_overhand_with_crossing_moves():
    slip, over = State.parse(SLIPKNOT), State.parse(OVERHAND)
    res = plan(slip, over)
    assert res.minimal and res.n_t == 5  # proved: nothing of length 3 or 4 exists
    for p in res.plans:
        assert p.kind == "general"
        assert_chain(p.moves, slip, over, crossing=True)
    back = plan(over, slip)
    assert back.n_t == 5 and back.minimal


def test_figure_eight_to_overhand_and_the_proof_budget():
    from knotlang.plan.graph import Limits

    f8, over = State.parse(FIGURE8), State.parse(OVERHAND)
    res = plan(f8, over, limits=Limits(max_states=200))
    assert res.n_t == 5 and not res.minimal and "not ruled out" in res.note
    for p in res.plans:
        assert_chain(p.moves, f8, over, crossing=True)


def test_step_json_has_both_states():
    (p, *_) = tying_plans(State.parse(OVERHAND)).plans
    d = step_json(p.moves[0])
    assert d["before"] == "E_l - E_r" and d["after"] == p.moves[0].result.text
    assert d["op"].startswith("CO_") and d["labels"] == list(p.moves[0].crossings)
    assert p.to_json()["transitions"] == 3


def test_plan_between_for_the_recipe_checker():
    over = State.parse(OVERHAND)
    moves = plan_between(State.unknot(), over)
    assert len(moves) == 3 and moves[-1].result == over
    assert plan_between(over, over) == ()


@settings(max_examples=40, deadline=None)
@given(knotted_curves(max_points=60), st.sampled_from(["E_l", "E_r"]))
def test_plans_that_keep_an_end_still_never_carry_it(pts, end):
    """A clamped end: the shortest tying plans that never carry it (never pull it out when
    untying), at least as long as the unconstrained minimum, ending in the same state."""
    from knotlang.plan import Limits

    state = project(pts)
    if state.n_crossings == 0 or state.n_crossings > 9:
        return
    limits = Limits(max_states=50_000, timeout=20.0)
    free = tying_plans(state, limits=limits, max_plans=4)
    kept = tying_plans(state, limits=limits, max_plans=4, still=frozenset({(0, end)}))
    for p in kept.plans:
        assert p.moves[-1].result == state
        assert all(not (m.op == "CO_IV" and m.raw.end == (0, end)) for m in p.moves)
        if free.plans and free.minimal:
            assert len(p.moves) >= len(free.plans[0].moves)


def test_figure_eight_with_a_clamped_end_gets_a_longer_plan():
    eight = State.parse("E_l - C1u+ - C2l+ - C3u- - C4l- - C2u+ - C1l+ - C4u- - C3l- - E_r")
    free = tying_plans(eight, max_plans=8)
    kept = tying_plans(eight, max_plans=8, still=frozenset({(0, "E_l")}))
    assert kept.plans and all(m.raw.end != (0, "E_l") for p in kept.plans for m in p.moves)
    assert any(m.raw.end == (0, "E_l") for p in free.plans for m in p.moves)
    assert len(kept.plans[0].moves) >= len(free.plans[0].moves)
