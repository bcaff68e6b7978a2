"""The fast move core the planner runs on, checked against the definitions.

:mod:`knotlang.topology.moves` finds UO_II / AO_III faces by walking the face
step from upper-upper segments, skips hopeless crossing-move candidates and
canonicalises results with byte tables. Each shortcut must give *exactly* what
the plain definitions of semantics §4 give: the reference functions below build
the whole map with :class:`Diagram` (its own rotation and face tracing) and try
every candidate with the realizability check. Inputs are projected rope shapes,
plus mutations the fast paths must also get right: sign flips (non-realizable
words), arbitrary crossing ids (also > 63, the tuple path), several components
and immovable ones.
"""

from __future__ import annotations

from itertools import product

from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang.topology import State, moves
from knotlang.topology.diagram import Diagram, flatten, is_realizable, unflatten
from knotlang.topology.word import Word, canonical, canonical_word, remove_crossings, visit
from strategies import projected_states

FAST = settings(max_examples=150, deadline=None)
SLOW = settings(max_examples=40, deadline=None)


# ---------------------------------------------------------------------------
# reference definitions (slow, straight from semantics §4)
# ---------------------------------------------------------------------------

def ref_uncrossing(word: Word, movable, arrange: bool) -> list[tuple]:
    movable = movable or (True,) * len(word)
    dg = Diagram(word)
    base = dg.seg_base
    out = []
    for c, comp in enumerate(word):
        if movable[c]:
            for p in range(len(comp) - 1):
                if comp[p] >> 2 == comp[p + 1] >> 2:
                    x = comp[p] >> 2
                    out.append(("UO_I", (x,), (base[c] + p + 1,), remove_crossings(word, {x}), None,
                                bool(comp[p] & 2)))
    seen = set()
    for face in dg.faces:
        if len(face) != 2 or face[0] >> 1 == face[1] >> 1:
            continue
        ends = [dg.endpoints(d >> 1) for d in face]
        if any(e is None for pair in ends for e in pair):
            continue
        (a0, a1), (b0, b1) = ends
        if a0 >> 2 == a1 >> 2 or {a0 >> 2, a1 >> 2} != {b0 >> 2, b1 >> 2}:
            continue
        kinds = ["uu" if s & e & 2 else "ll" if not (s | e) & 2 else "mixed" for s, e in ends]
        if sorted(kinds) != ["ll", "uu"]:
            continue
        up, low = (face[0] >> 1, face[1] >> 1) if kinds[0] == "uu" else (face[1] >> 1, face[0] >> 1)
        if not (movable[dg.segment(up).component] or movable[dg.segment(low).component]):
            continue
        key = tuple(sorted({a0 >> 2, a1 >> 2}))
        if key not in seen:
            seen.add(key)
            out.append(("UO_II", key, (up, low), remove_crossings(word, set(key)), None, None))
    for c, comp in enumerate(word):
        if movable[c] and comp:
            for end, code, g in (("E_l", comp[0], base[c]), ("E_r", comp[-1], base[c] + len(comp))):
                out.append(("UO_IV", (code >> 2,), (g,), remove_crossings(word, {code >> 2}), (c, end),
                            bool(code & 2)))
    if arrange:
        for face in dg.faces:
            segs = [d >> 1 for d in face]
            if len(face) != 3 or len(set(segs)) != 3:
                continue
            ends = [dg.endpoints(g) for g in segs]
            if any(s is None or e is None or s >> 2 == e >> 2 for s, e in ends):
                continue
            pairs = {frozenset((s >> 2, e >> 2)) for s, e in ends}
            kinds = {("upper" if s & e & 2 else "lower" if not (s | e) & 2 else "mixed"): g
                     for (s, e), g in zip(ends, segs)}
            if len(pairs) != 3 or len(kinds) != 3:
                continue
            if not any(movable[dg.segment(g).component] for g in segs):
                continue
            comps = [list(k) for k in word]
            for g in segs:
                ref = dg.segment(g)
                lst = comps[ref.component]
                lst[ref.index - 1], lst[ref.index] = lst[ref.index], lst[ref.index - 1]
            out.append(("AO_III", tuple(sorted({x for p in pairs for x in p})),
                        (kinds["upper"], kinds["lower"], kinds["mixed"]),
                        tuple(tuple(k) for k in comps), None, None))
    return out


def _insert(word: Word, inserts) -> Word:
    comps = [list(k) for k in word]
    for c, idx, codes in sorted(inserts, reverse=True):
        comps[c][idx:idx] = codes
    return tuple(tuple(k) for k in comps)


def ref_crossing(word: Word, movable) -> list[tuple]:
    """Every insertion of new visits, kept when realizable (and a bigon for CO_II)."""
    movable = movable or (True,) * len(word)
    x = max((code >> 2 for comp in word for code in comp), default=0) + 1
    y = x + 1
    dg = Diagram(word)
    base = dg.seg_base
    total = dg.n_segments
    where = [(dg.segment(g).component, dg.segment(g).index) for g in range(total)]
    out = []
    for c, comp in enumerate(word):
        if movable[c]:
            for s in range(len(comp) + 1):
                for fu, sg in product((True, False), (1, -1)):
                    res = _insert(word, [(c, s, (visit(x, fu, sg), visit(x, not fu, sg)))])
                    if is_realizable(res):
                        out.append(("CO_I", (x,), (base[c] + s,), res, None, fu))

    def bigon(res):
        return any(m[0] == "UO_II" and set(m[1]) == {x, y} for m in ref_uncrossing(res, None, False))

    # every pair of segments: the bigon test below is the whole rule (semantics §4: a crossing
    # move's results are the realizable states its uncrossing move leads back from); a separate
    # part may lie in any face of another, so there no shared face is needed either
    share = [(a, b) for a in range(total) for b in range(total)]
    for a, b in share:
        (ca, ia), (cb, ib) = where[a], where[b]
        if not (movable[ca] or movable[cb]):
            continue
        for sg in (1, -1):
            if a == b:
                for lvl, same in product((True, False), (True, False)):
                    first = (visit(x, lvl, sg), visit(y, lvl, -sg))
                    second = ((visit(x, not lvl, sg), visit(y, not lvl, -sg)) if same
                              else (visit(y, not lvl, -sg), visit(x, not lvl, sg)))
                    res = _insert(word, [(ca, ia, first + second)])
                    if is_realizable(res) and bigon(res):
                        out.append(("CO_II", (x, y), (a, a), res, None, lvl))
                continue
            for same in (True, False):
                up = (visit(x, True, sg), visit(y, True, -sg))
                low = ((visit(x, False, sg), visit(y, False, -sg)) if same
                       else (visit(y, False, -sg), visit(x, False, sg)))
                res = _insert(word, [(ca, ia, up), (cb, ib, low)])
                if is_realizable(res) and bigon(res):
                    out.append(("CO_II", (x, y), (a, b), res, None, True))
    for c in range(len(word)):
        if not movable[c]:
            continue
        for end in ("E_l", "E_r"):
            for g in range(total):
                oc, s = where[g]
                for over, sg in product((True, False), (1, -1)):
                    comps = [list(k) for k in word]
                    comps[oc][s:s] = [visit(x, not over, sg)]
                    if end == "E_l":
                        comps[c].insert(0, visit(x, over, sg))
                    else:
                        comps[c].append(visit(x, over, sg))
                    res = tuple(tuple(k) for k in comps)
                    if is_realizable(res):
                        out.append(("CO_IV", (x,), (g,), res, (c, end), over))
    return out


def as_tuples(raw) -> list[tuple]:
    return [(m.op, m.crossings, m.segments, m.result, m.end, m.over) for m in raw]


# ---------------------------------------------------------------------------
# inputs: projected ropes and their mutations
# ---------------------------------------------------------------------------

@st.composite
def words(draw, max_points: int = 14, max_components: int = 3):
    """Raw words of real ropes, sometimes mutated out of the canonical, realizable case."""
    state = draw(projected_states(max_points=max_points, max_components=2))
    word = state.word
    codes = [c for comp in word for c in comp]
    if codes and draw(st.booleans()):  # one sign flipped: usually not realizable
        x = draw(st.sampled_from(codes)) >> 2
        word = tuple(tuple(c ^ 1 if c >> 2 == x else c for c in comp) for comp in word)
    if len(word) == 1 and codes and draw(st.integers(0, 3)) == 0:  # cut into components
        k = draw(st.integers(2, max_components))
        cuts = sorted(draw(st.lists(st.integers(0, len(codes)), min_size=k - 1, max_size=k - 1)))
        bounds = [0, *cuts, len(codes)]
        word = tuple(tuple(codes[a:b]) for a, b in zip(bounds, bounds[1:]))
    if draw(st.booleans()):  # arbitrary ids, sometimes too big for a byte
        ids = sorted({c >> 2 for comp in word for c in comp})
        perm = draw(st.permutations(ids))
        offset = draw(st.sampled_from([0, 5, 80]))
        m = {a: b + offset for a, b in zip(ids, perm)}
        word = tuple(tuple((m[c >> 2] << 2) | (c & 3) for c in comp) for comp in word)
    movable = None
    if len(word) > 1 and draw(st.booleans()):
        movable = tuple(draw(st.lists(st.booleans(), min_size=len(word), max_size=len(word))))
    return word, movable


# ---------------------------------------------------------------------------
# the fast core equals the definitions
# ---------------------------------------------------------------------------

@FAST
@given(words(), st.booleans())
def test_uncrossing_and_arranging_moves_match_the_face_definitions(wm, arrange):
    word, movable = wm
    assert as_tuples(moves.all_moves(word, movable, arrange=arrange)) == \
        ref_uncrossing(word, movable, arrange)


@SLOW
@given(words(max_points=9))
def test_crossing_moves_match_brute_force(wm):
    word, movable = wm
    assert as_tuples(moves.crossing_moves(word, movable)) == ref_crossing(word, movable)


@FAST
@given(words(), st.booleans())
def test_successors_are_the_canonical_results_in_move_order(wm, arrange):
    word, movable = wm
    cw = canonical_word(word)
    expected = [flatten(canonical_word(m.result)) for m in moves.all_moves(cw, movable, arrange=arrange)]
    flat = flatten(cw)
    results, ops = moves.successors(flat, movable, arrange)
    assert results == expected
    assert [moves.OPERATIONS[o] for o in ops] == [m.op for m in moves.all_moves(cw, movable, arrange=arrange)]
    # the tuple path (words over 63 crossings) gives the same, in normal (bytes) form
    assert moves.successors(tuple(flat), movable, arrange)[0] == results
    assert moves.expand([flat, flat], movable, arrange) == [(results, ops)] * 2


@FAST
@given(words())
def test_flat_form_round_trips(wm):
    word, _ = wm
    assert unflatten(flatten(word)) == word
    assert moves.canonical_flat(flatten(word)) == flatten(canonical_word(word))


@FAST
@given(projected_states(max_points=14, max_components=2), st.booleans())
def test_inverse_is_the_crossing_move_that_leads_back(state, arrange):
    word = state.word
    for m in moves.all_moves(word, arrange=arrange):
        inv = moves.inverse(word, m)
        assert inv.op == moves.INVERSE[m.op]
        assert inv.result == word
        # it is exactly one of the moves the core lists on the result
        listed = moves.ao3(m.result) if m.op == "AO_III" else moves.crossing_moves(m.result)
        _, inv_ids = canonical(inv.result)
        matches = []
        for c in listed:
            cw, ids = canonical(c.result)
            if (c.op, c.segments, c.end, c.over) == (inv.op, inv.segments, inv.end, inv.over) \
                    and cw == canonical_word(word) \
                    and [ids[x] for x in c.crossings] == [inv_ids[x] for x in inv.crossings]:
                matches.append(c)
        assert matches, (state.text, m)


def test_inverse_of_the_uo2_that_frees_a_second_rope():
    """Found by hypothesis in CI: UO_II removed the last crossings between two ropes, and the
    CO_II leading back was missing, because a separate rope was taken to lie beside the other
    part only. The word does not say which face it lies in: any face will do."""
    state = State.parse("r1: E_l - C1l- - C2l+ - C1u- - C2u+ - C3u- - C4u+ - E_r; r2: E_l - C3l- - C4l+ - E_r")
    test_inverse_is_the_crossing_move_that_leads_back.hypothesis.inner_test(state, False)
