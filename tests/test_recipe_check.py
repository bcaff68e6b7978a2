"""The recipe checker: steps replayed as basic operations on crossing states, claims verified.

Every error code K010-K051, and every state-word code S001-S009 met inside a recipe's
`start`/`goal`/`expect` (its column mapped into the file), has a fixture that triggers it at the
line:col in :data:`CHECK_CODES` and one that does not.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knotlang import Component, State
from knotlang.recipe import check_bytes, check_text
from knotlang.recipe.emit import step_text, steps_block

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = Path(__file__).resolve().parent / "fixtures" / "diagnostics"
RECIPES = sorted((ROOT / "recipes").glob("*.knot"))

CHECK_CODES = {
    "K010": (5, 10), "K011": (4, 15), "K012": (5, 15), "K013": (5, 10), "K014": (4, 10),
    "K020": (5, 5), "K021": (4, 5), "K022": (4, 36), "K023": (4, 36),
    "K030": (5, 12), "K031": (6, 8), "K032": (8, 8), "K033": (5, 8), "K034": (1, 1),
    "K040": (8, 3), "K041": (6, 3), "K050": (3, 7), "K051": (5, 10), "K052": (5, 10),
    # state words: in goal (S001, S004, S007, S008), start (S002, S005), expect (S003, S006, S009)
    "S001": (5, 14), "S002": (3, 25), "S003": (4, 20), "S004": (5, 28), "S005": (2, 23),
    "S006": (4, 25), "S007": (7, 8), "S008": (7, 8), "S009": (4, 18),
}


def need(module: str, attr: str):
    """Skip unless the layer ``module`` is installed and offers ``attr`` (what the checker calls)."""
    mod = pytest.importorskip(module)
    if not hasattr(mod, attr):
        pytest.skip(f"{module}.{attr} is not available yet")
    return mod


# the layer each code needs before its fixtures can be judged
NEEDS = {"K040": ("knotlang.identify", "identify"), "K041": ("knotlang.tighten", "tighten")}
GOOD_NEEDS = {**NEEDS, "K033": ("knotlang.plan", "plan_between")}


def documented_codes(pattern: str) -> set[str]:
    text = (ROOT / "docs" / "diagnostics.md").read_text(encoding="utf-8")
    return set(re.findall(rf"^\| ({pattern}) \|", text, flags=re.M))


def report(path: Path, *, lint: bool = False):
    return check_bytes(path.read_bytes(), str(path), lint=lint)


def codes(rep) -> list[tuple[str, int, int]]:
    return [(d.code, d.line, d.column) for d in rep.diagnostics]


def test_table_covers_every_documented_check_code():
    assert set(CHECK_CODES) == documented_codes(r"K0[1-5]\d") | documented_codes(r"S\d+")
    for code in CHECK_CODES:
        assert (FIXTURES / f"{code}_bad.knot").is_file()
        assert (FIXTURES / f"{code}_good.knot").is_file()


@pytest.mark.parametrize("code", sorted(CHECK_CODES))
def test_bad_fixture_reports_code_at_its_place(code):
    if code in NEEDS:
        need(*NEEDS[code])
    path = FIXTURES / f"{code}_bad.knot"
    rep = report(path)
    assert not rep.ok
    assert (code, *CHECK_CODES[code]) in codes(rep), codes(rep)
    d = next(d for d in rep.diagnostics if (d.code, d.line, d.column) == (code, *CHECK_CODES[code]))
    assert d.severity == "error"
    # the caret sits under the reported column of the reported line
    rendered = d.render(str(path), rep.text).splitlines()
    assert rendered[0].startswith(f"{path}:{d.line}:{d.column}: error[{code}]: ")
    assert rendered[2].index("^") - 2 == d.column - 1


@pytest.mark.parametrize("code", sorted(CHECK_CODES))
def test_good_fixture_does_not_report_code(code):
    if code in GOOD_NEEDS:
        need(*GOOD_NEEDS[code])
    rep = report(FIXTURES / f"{code}_good.knot", lint=True)
    assert code not in {d.code for d in rep.diagnostics}
    assert rep.ok, codes(rep)


def test_state_codes_in_recipes_are_the_state_parsers_codes_moved_into_the_file():
    """Column mapping: the recipe reports what State.check reports, shifted to the word's place."""
    for code in sorted(c for c in CHECK_CODES if c.startswith("S")):
        text = (FIXTURES / f"{code}_bad.knot").read_text(encoding="utf-8")
        line_no, col = CHECK_CODES[code]
        line = text.splitlines()[line_no - 1]
        word_col = re.match(r"\s*(?:goal|start|expect)\s+", line).end() + 1
        word = line[word_col - 1:].split("#")[0].rstrip()
        _, diags = State.check(word)
        assert (code, col) in [(d.code, word_col + d.column - 1) for d in diags], code


def test_unreachable_goal_without_a_planner_says_so(monkeypatch):
    monkeypatch.setitem(sys.modules, "knotlang.plan", None)
    rep = report(FIXTURES / "K033_good.knot")
    (d,) = rep.diagnostics
    assert (d.code, d.line, d.column) == ("K033", 5, 8) and "planner" in d.message


def test_unreachable_goal_with_the_planner():
    need("knotlang.plan", "plan_between")
    rep = report(FIXTURES / "K033_bad.knot")
    assert [c for c in codes(rep) if c[0] == "K033"] == [("K033", 5, 8)]
    assert "no planner" not in rep.diagnostics[0].message


def test_declarative_recipe_is_planned():
    need("knotlang.plan", "plan_between")
    rep = report(FIXTURES / "K033_good.knot")
    (c,) = rep.recipes
    assert c.planned and c.final == c.goal and len(c.steps) == 1


@pytest.mark.parametrize("end", ["E_l", "E_r"])
def test_declarative_plan_never_carries_a_fixed_end(end):
    """The compiler refuses to carry a fixed end (I101): the planned steps must not either,
    whichever end is clamped (the planner's strand-moving actions made E_r plans pass)."""
    need("knotlang.plan", "plan_between")
    text = (f"knot k {{\n  rope r length 0.8 m diameter 6 mm\n  fix r.{end} clamp\n  hands 1\n"
            "  goal E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r\n}\n")
    rep = check_text(text)
    assert rep.ok, codes(rep)
    (c,) = rep.recipes
    assert c.planned and c.final == c.goal
    for plan in [c.steps, *c.alternatives]:
        assert all(s.move.raw.end != (0, end) for s in plan)


# -- the shipped recipes -----------------------------------------------------------

# final states worked out by hand for the first recipes (the others are held to their own `goal`)
FINALS = {
    "overhand": "E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r",
    "figure_eight": "E_l - C1u+ - C2l+ - C3u- - C4l- - C2u+ - C1l+ - C4u- - C3l- - E_r",
    "slipknot": "E_l - C1l- - C2u- - C3u+ - C4l+ - C5u+ - C3l+ - C2l- - C1u- - C4u+ - C5l+ - E_r",
}


def test_the_hand_checked_recipes_are_shipped():
    names = {c.recipe.name for p in RECIPES for c in report(p).recipes}
    assert set(FINALS) <= names


@pytest.mark.parametrize("path", RECIPES, ids=lambda p: p.name)
def test_shipped_recipe_checks_and_ends_in_its_goal(path):
    rep = report(path)
    assert rep.ok, codes(rep)
    for c in rep.recipes:
        assert c.final is not None and c.goal is not None and c.final == c.goal
        assert c.final.text == FINALS.get(c.recipe.name, c.goal.text)
        assert c.final.realizable
        assert len(c.steps) == len(c.recipe.steps)
        # every checked step is a legal move of the state it starts from
        for s in c.steps:
            assert s.after in {m.result for m in s.before.moves(crossing=True, arrange=True)}


@pytest.mark.parametrize("path", RECIPES, ids=lambda p: p.name)
def test_shipped_recipe_is_lint_clean_with_every_layer(path):
    need("knotlang.identify", "identify")
    need("knotlang.tighten", "tighten")
    rep = report(path, lint=True)
    assert rep.diagnostics == [], codes(rep)


# -- what steps mean ----------------------------------------------------------------

def test_start_state_crossings_are_named_by_their_numbers():
    rep = check_text("knot untie {\n  start E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r\n  steps {\n"
                     "    pull r.E_r out\n    pull r.E_r out\n    pull kink C1\n  }\n  goal E_l - E_r\n}\n")
    assert rep.ok, codes(rep)
    c = rep.recipes[0]
    assert [s.move.op for s in c.steps] == ["UO_IV", "UO_IV", "UO_I"]
    assert [s.move.crossings for s in c.steps] == [("C3",), ("C2",), ("C1",)]


def test_unnamed_crossings_get_step_labels():
    rep = check_text("knot k {\n  steps {\n    move r under r sign +\n    expect E_l - C1l+ - C2l- - C1u+ - C2u- - E_r\n"
                     "    loop r.E_l -> s1a sign - first over\n    pull kink s2\n    pull s1a, s1b apart\n  }\n}\n")
    assert rep.ok, codes(rep)
    c = rep.recipes[0]
    assert c.created == {"s1a": 0, "s1b": 0, "s2": 1}
    assert c.final == State.unknot()


def test_expect_picks_one_of_several_matching_moves():
    amb = "knot k {\n  steps {\n    loop r sign -\n  }\n}\n"
    (d,) = check_text(amb).diagnostics
    assert d.code == "K021" and "E_l - C1u- - C1l- - E_r" in d.hint and "E_l - C1l- - C1u- - E_r" in d.hint
    for word in ("E_l - C1u- - C1l- - E_r", "E_l - C1l- - C1u- - E_r"):
        rep = check_text(amb.replace("sign -\n", f"sign -\n    expect {word}\n"))
        assert rep.ok and rep.recipes[0].final == State.parse(word)


def test_replay_stops_at_the_first_illegal_step_and_shows_the_state():
    rep = check_text("knot k {\n  start E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r\n  steps {\n"
                     "    pull r.E_r out\n    pull C1, C2 apart\n    pull kink C9\n  }\n}\n")
    assert codes(rep) == [("K020", 5, 5)]
    assert rep.diagnostics[0].hint == "the rope is now `E_l - C1u- - C2l- - C1l- - C2u- - E_r`"


@pytest.mark.parametrize("step, code, col", [
    ("CO_II r.E_r over A.over -> A", "K020", 11),
    ("CO_IV A.over -> A over r.E_l -> A", "K020", 11),
    ("pull kink r", "K011", 15),
    ("move A.top -> A over r.E_l -> A", "K010", 10),
    ("arrange A, A, A", "K020", 5),
    ("pull A, A apart", "K020", 5),
    ("pull kink A as B", "K022", 20),
])
def test_more_located_step_errors(step, code, col):
    rep = check_text(f"knot k {{\n  steps {{\n    loop r sign - first over as A\n    {step}\n  }}\n}}\n")
    assert codes(rep) == [(code, 4, col)], [(d.code, d.line, d.column, d.message) for d in rep.diagnostics]


def test_two_segments_between_the_same_crossings_need_a_level():
    src = ("knot k {\n  steps {\n    loop r sign - first over as A\n    move r.E_r over A.over -> A as B\n"
           "    move r.E_r under %s\n  }\n}\n")
    rep = check_text(src % "A -> B")
    assert codes(rep) == [("K014", 5, 22)]
    assert "2 segments run from `A` to `B`" in rep.diagnostics[0].message
    assert check_text(src % "A.over -> B").ok


def test_objects_never_move():
    base = "knot k {\n  rope r\n  rod p\n  rod q\n  steps {\n    %s\n  }\n}\n"
    assert codes(check_text(base % "move p over q")) == [("K051", 6, 5)]
    assert codes(check_text(base % "move p.E_l over r as A")) == [("K051", 6, 10)]
    assert codes(check_text(base % "pull p.E_r out")) == [("K051", 6, 10)]
    rep = check_text(base % "move r.E_l over p sign + as A")
    assert rep.ok and str(rep.recipes[0].final) == "r: E_l - C1u+ - E_r; object p: E_l - C1l+ - E_r; object q: E_l - E_r"


def test_fixing_an_object_is_only_a_warning():
    src = "knot k {\n  rope r\n  rod p\n  fix p.E_l clamp\n  steps {\n    loop r sign - first over\n  }\n}\n"
    assert check_text(src).ok and check_text(src).diagnostics == []
    lint = check_text(src, lint=True)
    assert lint.ok and [(d.code, d.severity, d.line, d.column) for d in lint.diagnostics
                        if d.code == "K050"] == [("K050", "warning", 4, 7)]


def test_state_components_may_come_in_any_order():
    src = ("knot k {\n  rope r\n  rod p\n  steps {\n    move r.E_l over p sign + as A\n"
           "    expect object p: E_l - C1l+ - E_r; r: E_l - C1u+ - E_r\n  }\n}\n")
    assert check_text(src).ok


# -- emitted steps re-check to the moves they were written from ------------------------

ROPE = [Component("r")]
ROPE_AND_ROD = [Component("r"), Component("p", "object")]


def random_walk(comps, choices, max_crossings=6):
    """Apply moves chosen by ``choices`` from the unknot; fresh labels L1, L2, ... for new crossings."""
    state = State.unknot(comps)
    moves = []
    fresh = 0
    for k in choices:
        options = state.moves(crossing=state.n_crossings < max_crossings, arrange=True)
        if not options:
            break
        m = options[k % len(options)]
        if m.op.startswith("CO"):
            labels = [f"L{fresh + i + 1}" for i in range(len(m.crossings))]
            fresh += len(labels)
            m = state.apply(m.raw, labels)
        moves.append(m)
        state = m.result
    return moves, state


def recipe_for(comps, moves, *, expect) -> str:
    head = "".join(f"  {'rope' if c.movable else 'rod'} {c.name}\n" for c in comps)
    lines = []
    for m in moves:
        lines.append("    " + step_text(m))
        if expect(m):
            lines.append(f"    expect {m.result}")
    return "knot walk {\n" + head + "  steps {\n" + "\n".join(lines) + "\n  }\n}\n"


walks = st.tuples(st.sampled_from([ROPE, ROPE, ROPE_AND_ROD]),
                  st.lists(st.integers(0, 10**6), min_size=1, max_size=7))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(walks)
def test_emitted_steps_with_expect_replay_to_the_same_moves(walk):
    comps, choices = walk
    moves, final = random_walk(comps, choices)
    src = recipe_for(comps, moves, expect=lambda m: True)
    rep = check_text(src, claims=False)
    assert rep.ok, (src, codes(rep))
    (c,) = rep.recipes
    assert c.final == final
    assert [s.move.op for s in c.steps] == [m.op for m in moves]
    assert [s.after for s in c.steps] == [m.result for m in moves]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(walks)
def test_emitted_steps_need_expect_only_after_CO_II(walk):
    """sign/first/over-under fix every move except a bight's orientation (CO_II)."""
    comps, choices = walk
    moves, final = random_walk(comps, choices)
    src = recipe_for(comps, moves, expect=lambda m: m.op == "CO_II")
    rep = check_text(src, claims=False)
    assert rep.ok, (src, codes(rep))
    assert rep.recipes[0].final == final


def test_step_text_of_every_move_from_the_unknot_rechecks_alone():
    s = State.unknot()
    bad = []
    for m in s.moves(crossing=True):
        m = s.apply(m.raw, [f"N{i}" for i in range(len(m.crossings))])
        rep = check_text("knot k {\n  steps {\n    " + step_text(m) + "\n  }\n}\n", claims=False)
        if not rep.ok or rep.recipes[0].final != m.result:
            bad.append((step_text(m), codes(rep)))
    assert bad == []


def test_steps_block_of_a_plan_with_a_reused_label_checks():
    s = State.unknot()
    m1 = next(m for m in s.moves(crossing=True) if m.op == "CO_I")
    m2 = next(m for m in m1.result.moves() if m.op == "UO_I")
    m3 = next(m for m in m2.result.moves(crossing=True) if m.op == "CO_I")
    src = "knot k {\n  steps {\n" + "\n".join(steps_block([m1, m2, m3])) + "\n  }\n}\n"
    rep = check_text(src)
    assert rep.ok, codes(rep)


# -- bugs found while writing these tests ---------------------------------------------

def test_a_bad_goal_is_not_also_a_missing_goal():
    rep = check_text("knot k {\n  rope r\n  rod p\n  goal E_l - C1u- - C1l- - E_r\n}\n")
    assert codes(rep) == [("K032", 4, 8)]


def test_huge_segment_number_is_K013():
    rep = check_text("knot k {\n  steps {\n    loop r.S" + "9" * 5000 + " sign - first over\n  }\n}\n")
    assert codes(rep) == [("K013", 3, 10)]


def test_huge_crossing_number_in_a_goal_is_a_diagnostic():
    big = "9" * 5000
    rep = check_text(f"knot k {{\n  steps {{ loop r sign - first over }}\n  goal E_l - C{big}u- - C{big}l- - E_r\n}}\n")
    assert not rep.ok and all(d.line == 3 for d in rep.diagnostics)
