"""The shipped recipe library (recipes/*.knot): clean, canonical, true, and the seeds' facts.

Every recipe must check and lint clean, be in canonical layout, end in a realizable
state whose closure and tightening claims hold, and end in exactly the word its 3D
rope model (tools/recipe_models.py) projects to. The seeds' statements about the
knots they treat are asserted on the recipes themselves.
"""

from __future__ import annotations

import importlib.util
import math
import subprocess
import sys
from dataclasses import replace
from functools import lru_cache
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang.identify import identify
from knotlang.recipe import check_text
from knotlang.recipe.claims import _name_with_mirror
from knotlang.recipe.fmt import format_file
from knotlang.recipe.parser import parse
from knotlang.recipe.resolve import Resolver
from knotlang.tighten import tighten
from knotlang.topology import State, moves as M
from knotlang.topology.word import remove_crossings, sign as code_sign

ROOT = Path(__file__).resolve().parent.parent
RECIPES = sorted((ROOT / "recipes").glob("*.knot"))
STEMS = [p.stem for p in RECIPES]

# The knots issue 8 asks for (file stems), and the extra two-rope square knot.
REQUIRED = {"overhand", "figure-eight", "double-overhand", "stevedore", "slipknot", "bowknot",
            "square", "granny", "thief", "sheet-bend", "bowline", "figure-eight-loop", "half-hitch",
            "two-half-hitches", "clove-hitch", "cow-hitch"}

# Ashley numbers given only where we are sure of them (docs/recipes.md says which are left out).
ABOK = {"overhand": [514], "figure-eight": [520], "double-overhand": [516], "slipknot": [529],
        "bowknot": [1214], "square": [1204], "square-two-ropes": [1204], "granny": [1206],
        "thief": [1207], "sheet-bend": [1431], "bowline": [1010], "figure-eight-loop": [1047],
        "clove-hitch": [1245], "stevedore": [], "half-hitch": [], "two-half-hitches": [],
        "cow-hitch": []}

# Over-closures (KnotInfo names, `*` = KnotInfo's mirror image) of the one-rope recipes.
CLOSURES = {"overhand": "3_1*", "figure-eight": "4_1", "double-overhand": "5_1*", "stevedore": "6_1",
            "slipknot": "0_1", "bowknot": "3_1*", "square": "3_1#3_1*", "granny": "3_1*#3_1*",
            "bowline": "8_20*", "figure-eight-loop": "0_1"}


@lru_cache(maxsize=None)
def report(stem: str):
    path = ROOT / "recipes" / f"{stem}.knot"
    return check_text(path.read_text(encoding="utf-8"), str(path), lint=True)


def recipe(stem: str):
    rep = report(stem)
    assert len(rep.recipes) == 1, f"{stem}: one recipe per file"
    return rep.recipes[0]


@lru_cache(maxsize=None)
def models():
    spec = importlib.util.spec_from_file_location("recipe_models", ROOT / "tools" / "recipe_models.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("recipe_models", mod)
    spec.loader.exec_module(mod)
    return mod


@lru_cache(maxsize=None)
def model_state(stem: str) -> State:
    return models().build(models().MODELS[stem]).state


def closure_names(state: State) -> tuple[str, str]:
    ident = identify(state)
    return _name_with_mirror(ident.over), _name_with_mirror(ident.under)


def seg(state: State, name: str) -> str:
    """Canonical segment name (``S4``) of a recipe reference (``bow3.over -> bow4``)."""
    f, diags = parse(f"knot k {{ tighten pull {name} }}")
    assert f is not None, diags
    return state.segment_name(Resolver(state).segment(f.recipes[0].tighten.pull[0]))


def pull_end(state: State, end: str = "E_r", comp: int = 0) -> State | None:
    """The state after pulling ``end`` out by one crossing (UO_IV), or None."""
    for raw in M.uo4(state.word, state.movable):
        if raw.end == (comp, end):
            return State(raw.result, state.components)
    return None


# --------------------------------------------------------------------------
# the library as a whole
# --------------------------------------------------------------------------

def test_the_library_has_every_knot_of_issue_8():
    assert REQUIRED <= set(STEMS)
    assert len(STEMS) >= 16


@pytest.mark.parametrize("stem", STEMS)
def test_recipe_metadata(stem):
    r = recipe(stem).recipe
    assert r.title and r.aliases, "title and aliases"
    assert r.abok == ABOK[stem]
    assert r.components, "components are declared"
    assert r.steps, "a procedural recipe"
    assert r.tighten is not None
    one_rope = len(r.components) == 1
    assert (r.closure is not None) == one_rope  # several components close to a link: no claim
    if len(r.steps) >= 3:
        assert any(s.expect is not None for s in r.steps), "expect lines at key points"


@pytest.mark.parametrize("stem", STEMS)
def test_checks_and_lints_clean(stem):
    rep = report(stem)
    assert rep.errors == 0 and rep.warnings == 0, [f"{d.code} {d.message}" for d in rep.diagnostics]
    assert recipe(stem).final is not None and recipe(stem).goal == recipe(stem).final


def test_knotc_lint_deny_warnings_accepts_the_library():
    out = subprocess.run([sys.executable, "-m", "knotlang", "lint", "--deny", "warnings",
                          *map(str, RECIPES)], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout + out.stderr
    assert f"{len(RECIPES)} files: 0 errors, 0 warnings" in out.stdout + out.stderr


@pytest.mark.parametrize("stem", STEMS)
def test_recipes_are_in_canonical_layout(stem):
    text = (ROOT / "recipes" / f"{stem}.knot").read_text(encoding="utf-8")
    f, diags = parse(text)
    assert f is not None, diags
    once = format_file(f)
    assert once == text
    again, _ = parse(once)
    assert format_file(again) == once


@pytest.mark.parametrize("stem", STEMS)
def test_final_state_is_realizable(stem):
    final = recipe(stem).final
    assert final.realizable
    reparsed, diags = State.check(final.text)
    assert not diags and reparsed == final


@pytest.mark.parametrize("stem", STEMS)
def test_closure_and_tightening_claims_hold(stem):
    c = recipe(stem)
    r, final = c.recipe, c.final
    t = tighten(final)
    assert t.kind in ("complete", "partial")
    pulled = sorted(seg(final, ref.text()) for ref in r.tighten.pull)
    held = sorted(seg(final, ref.text()) for ref in r.tighten.hold)
    assert pulled in (sorted(t.pull), sorted(t.grasp)) and (not held or held == sorted(t.hold))
    if r.closure is None:
        return
    over, under = closure_names(final)
    assert over == under == CLOSURES[stem]  # both ends on the table round the knot
    claim = sorted(r.closure.over.split("#"))
    if "*" in r.closure.over:  # a claim with mirror marks names the chirality too
        assert claim == sorted(over.split("#"))
    else:
        assert claim == sorted(f.rstrip("*") for f in over.split("#"))


def test_semantics_closures_and_where_we_differ():
    """semantics.md §5: overhand 3_1, figure-eight 4_1, slipknot 0_1, granny 3_1#3_1,
    square 3_1#3_1 with one factor mirrored - and the bow, tied on a table, is the
    trefoil of its first throw, not the unknot."""
    assert CLOSURES["overhand"].rstrip("*") == "3_1" and CLOSURES["figure-eight"] == "4_1"
    assert closure_names(recipe("slipknot").final)[0] == "0_1"
    granny = closure_names(recipe("granny").final)[0].split("#")
    square = closure_names(recipe("square").final)[0].split("#")
    assert len(set(granny)) == 1 and len(granny) == 2  # one hand twice
    assert sorted(square) == ["3_1", "3_1*"]  # one of each hand
    assert closure_names(recipe("bowknot").final)[0] == closure_names(recipe("overhand").final)[0]
    assert closure_names(recipe("double-overhand").final)[0] == "5_1*"  # the (2,5) torus knot
    assert closure_names(recipe("stevedore").final)[0] == "6_1"


# --------------------------------------------------------------------------
# the words come from 3D rope models
# --------------------------------------------------------------------------

@pytest.mark.parametrize("stem", STEMS)
def test_final_state_is_the_model_word(stem):
    RM = models()
    built = RM.build(RM.MODELS[stem])
    assert built.problems == []
    final = recipe(stem).final
    assert built.state == final
    assert [c.name for c in built.state.components] == [c.name for c in final.components]
    diam = {c.name: c.diameter for c in recipe(stem).recipe.components}
    for part in RM.MODELS[stem].parts:  # the model's tubes are the declared ropes and rods
        d = diam[part.name]
        assert math.isclose(d.value * {"mm": 1e-3, "cm": 1e-2, "m": 1.0}[d.unit], part.diameter)


@settings(max_examples=60, deadline=None)
@given(stem=st.sampled_from(STEMS), turn=st.floats(0, 2 * math.pi),
       dx=st.lists(st.floats(-0.05, 0.05), min_size=200, max_size=200))
def test_model_words_survive_small_changes_of_the_drawing(stem, turn, dx):
    """Jitter every control point and turn the whole drawing on the table: the word is a
    property of the rope's shape, not of the coordinates chosen for it."""
    RM = models()
    model = RM.MODELS[stem]
    k = iter(dx * 8)
    c, s = math.cos(turn), math.sin(turn)

    def move(p):
        x, y = p[0] + next(k), p[1] + next(k)
        return (c * x - s * y, s * x + c * y, p[2])

    parts = []
    for part in model.parts:
        pts = []
        for p in part.points:
            if isinstance(p, RM.Bight):
                pts.append(replace(p, skeleton=tuple(move(q) for q in p.skeleton)))
            else:
                pts.append(move(p))
        parts.append(replace(part, points=tuple(pts)))
    moved = RM.project_shape(RM.polylines(replace(model, parts=tuple(parts))), model.kinds, model.names)
    assert moved.state == model_state(stem)


@pytest.mark.parametrize("stem", STEMS)
def test_no_step_moves_a_fixed_end(stem):
    c = recipe(stem)
    fixed = {(f.point.name, f.point.attr) for f in c.recipe.fixes}
    assert not [st.step.span.line for st in c.steps if st.move.end in fixed]


@pytest.mark.parametrize("stem", STEMS)
def test_steps_are_a_shortest_tying(stem):
    """Wakamatsu's N_t: no tying of this knot from the ends the recipe keeps still has
    fewer steps."""
    pytest.importorskip("knotlang.plan.graph")
    c = recipe(stem)
    moved = {st.move.end for st in c.steps}
    fixed = [(f.point.name, f.point.attr) for f in c.recipe.fixes
             if (f.point.name, f.point.attr) not in moved]
    shortest = models().untyings(c.final, fixed, limit=1)
    assert shortest and len(shortest[0]) - 1 == len(c.recipe.steps)


# --------------------------------------------------------------------------
# what the seeds say about these knots
# --------------------------------------------------------------------------

def test_wakamatsu_slipknot_is_partially_tightenable_by_ends_and_bow():
    """§5: "we can tie the slipknot by pulling three segments": both terminal segments and
    the bow; the tail (E_l here) is only held against the pull."""
    final = recipe("slipknot").final
    t = tighten(final)
    assert t.kind == "partial"
    bow = seg(final, "D.over -> E")
    assert sorted(t.grasp) == sorted(["S0", bow, f"S{len(final.word[0])}"])
    assert bow in t.pull and t.hold == ("S0",)


def test_wakamatsu_bowknot_has_11_crossings_and_four_pulling_segments():
    """§4: the bowknot "has 11 crossings"; §5: it is "partially tightenable with four
    pulling segments - both bow parts and both terminal segments"."""
    final = recipe("bowknot").final
    assert final.n_crossings == 11
    t = tighten(final)
    assert t.kind == "partial" and len(t.grasp) == 4
    ends = {"S0", f"S{len(final.word[0])}"}
    assert set(t.hold) == ends and ends < set(t.grasp)
    assert sorted(t.pull) == sorted({seg(final, "bow3.over -> bow4"), seg(final, "bow4.under -> bow2")})


@pytest.mark.parametrize("stem", ["overhand", "figure-eight", "double-overhand"])
def test_wakamatsu_completely_tightenable_knots(stem):
    """§5 and Fig. 21(a): the overhand, figure-of-eight and double overhand knots are
    completely tightenable: pulling the two terminal segments is enough."""
    final = recipe(stem).final
    t = tighten(final)
    assert t.kind == "complete" and set(t.pull) == {"S0", f"S{len(final.word[0])}"}


def test_yamakawa_overhand_word_and_skill_synthesis():
    """§3.3.1: the overhand is E_l - C1- - C2- - C3- - C1- - C2- - C3- - E_r; unravelling
    from the end gives E_l - C1- - C2- - C1- - C2- - E_r, E_l - C1- - C1- - E_r, E_l - E_r,
    and the production process follows that in reverse, starting with loop production."""
    c = recipe("overhand")
    unsigned = " - ".join(["E_l", *(f"C{v >> 2}{'+' if v & 1 else '-'}" for v in c.final.word[0]), "E_r"])
    assert unsigned == "E_l - C1- - C2- - C3- - C1- - C2- - C3- - E_r"
    assert closure_names(c.final)[0] == "3_1*"  # the left-handed trefoil (semantics §2)
    chain, s = [], c.final
    while s is not None:
        chain.append(s)
        s = pull_end(s)
    shapes = [[code_sign(v) for v in s.word[0]] for s in chain]
    assert shapes == [[-1] * 6, [-1] * 4, [-1] * 2, []]
    assert [st.after for st in reversed(c.steps)] == chain[:-1]
    # Yamakawa: the last crossing "should pass under the rope ... can be produced only by
    # performing rope permutation"; the one before it is carried over by the arm
    assert [st.step.skill for st in c.steps] == ["loop production", "rope moving", "rope permutation"]


@pytest.mark.parametrize("stem", ["overhand", "figure-eight", "stevedore", "double-overhand"])
def test_yamakawa_one_rope_knots_unravel_from_the_end(stem):
    """§3.3.1: "the eight knot and the stevedore's knot can be produced based on skill
    synthesis in the same way": removing the crossing nearest E_r, again and again, unties
    them, so the production process is that sequence reversed."""
    s, n = recipe(stem).final, 0
    while s.n_crossings:
        s = pull_end(s)
        assert s is not None and s.realizable
        n += 1
    assert n == recipe(stem).final.n_crossings
    if stem in ("stevedore", "figure-eight", "double-overhand"):
        # made "in the same way" as the overhand: a loop, then the end carried over strands by the
        # arm (rope moving) and passed under them between the fingers (rope permutation)
        steps = recipe(stem).steps
        assert steps[0].step.skill == "loop production"
        for st in steps[1:]:
            assert st.step.skill == ("rope moving" if st.move.raw.over else "rope permutation"), st.step


def test_yamakawa_half_hitch_on_an_object():
    """§3.3.2: a knot of one rope and one object; C1+ by rope permutation, the wrap round
    the stick by rope moving (C2+), then the loop and two rope permutations."""
    c = recipe("half-hitch")
    assert [comp.kind for comp in c.components] == ["rope", "object"]
    final = c.final
    signs = [code_sign(v) for comp in final.word for v in comp]
    assert final.n_crossings == 5 and set(signs) == {1}
    rod = {v >> 2 for v in final.word[1]}
    first_two = {final.number(lab) for st in c.steps[:2] for lab in st.move.crossings}
    assert first_two == rod  # permutation and moving take the rope round the rod
    assert [st.step.skill for st in c.steps] == ["rope permutation", "rope moving", "rope moving",
                                                  "rope permutation", "rope permutation"]


def test_yamakawa_square_knot_with_two_ropes():
    """§3.3.3: C1-, C2-, C3- by three rope permutations, then C4+, C5+, C6+ by three more."""
    c = recipe("square-two-ropes")
    final = c.final
    assert [comp.kind for comp in final.components] == ["rope", "rope"]
    assert all(st.step.skill == "rope permutation" for st in c.steps) and len(c.steps) == 6
    made = [final.number(st.move.crossings[0]) for st in c.steps]
    sign_of = {v >> 2: code_sign(v) for v in final.word[0]}
    assert sorted(made[:3]) == [1, 2, 3] and sorted(made[3:]) == [4, 5, 6]
    assert [sign_of[n] for n in range(1, 7)] == [-1, -1, -1, 1, 1, 1]
    assert set(final.word[0]) & set(final.word[1]) == set()  # every crossing joins the two ropes
    assert {v >> 2 for v in final.word[0]} == {v >> 2 for v in final.word[1]}


# --------------------------------------------------------------------------
# knots that are other knots in disguise
# --------------------------------------------------------------------------

def _reverse(state: State, comp: int) -> State:
    """Read one component from its other end: its visits reversed, the sign of every
    crossing with another component flipped (one strand's direction changes)."""
    own = {v >> 2 for v in state.word[comp]}
    other = {v >> 2 for i, c in enumerate(state.word) if i != comp for v in c}
    flip = own & other

    def f(v):
        return v ^ 1 if (v >> 2) in flip else v
    word = [tuple(f(v) for v in c) for c in state.word]
    word[comp] = tuple(reversed(word[comp]))
    return State(tuple(word), state.components)


def test_thief_is_the_square_knot_with_one_ropes_ends_exchanged():
    square, thief = recipe("square-two-ropes").final, recipe("thief").final
    assert thief != square
    assert _reverse(thief, 1) == square


def test_sheet_bend_is_the_bowline_with_its_eye_cut():
    """Cut the eye of the bowline (its tail brought back inside the eye) and the two
    pieces are the sheet bend: the nipping rope and the bight."""
    bowline, bend = recipe("bowline").final, recipe("sheet-bend").final
    inside = pull_end(bowline)  # the tail back off the eye
    word = inside.word[0]
    cuts = []
    for k in range(1, len(word)):
        nip, bight = word[:k], word[k:]
        if {v >> 2 for v in nip} & {v >> 2 for v in bight}:
            cuts.append(State((bight, nip), bend.components))
    assert bend in cuts


@pytest.mark.parametrize("stem,rope_alone,linking", [
    ("half-hitch", "3_1", 1), ("two-half-hitches", "3_1#3_1", 1),
    ("clove-hitch", "0_1", 2), ("cow-hitch", "0_1", 0)])
def test_hitches_round_the_rod(stem, rope_alone, linking):
    """Take the rod away: a half hitch is an overhand knot tied round it, clove and cow
    hitches fall apart. The rope winds round the rod once (half hitch), twice the same
    way (clove hitch) or once each way (cow hitch)."""
    final = recipe(stem).final
    rod = {v >> 2 for v in final.word[1]}
    alone = State((remove_crossings(final.word, rod)[0],))
    assert closure_names(alone)[0].replace("*", "") == rope_alone
    assert abs(sum(code_sign(v) for v in final.word[1])) // 2 == linking


def test_docs_table_lists_every_recipe():
    doc = (ROOT / "docs" / "recipes.md").read_text(encoding="utf-8")
    for stem in STEMS:
        assert f"recipes/{stem}.knot" in doc
