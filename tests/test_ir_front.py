"""The IR realized for a robot above the table: every carried part passes over what it
crosses (Wakamatsu's front approach), so the SCARA and the dual-arm robot can do it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang.backends.base import get_backend
from knotlang.backends.compile import compile_recipe, recipe_ir
from knotlang.ir.realize import _twisted
from knotlang.ir.rope_model import crossings
from knotlang.recipe.ast import SKILLS

RECIPES = Path(__file__).resolve().parents[1] / "recipes"


@pytest.fixture(scope="module")
def scara_overhand():
    return compile_recipe(RECIPES / "overhand.knot", get_backend("scara"))


def test_scara_ties_the_overhand_knot(scara_overhand):
    """The brief's own command: `knotc compile recipes/overhand.knot --backend scara`."""
    assert scara_overhand.report.ok
    assert scara_overhand.program.trajectories


def test_front_ir_never_carries_rope_under_rope():
    ir, _ = recipe_ir(RECIPES / "overhand.knot", backend=get_backend("scara"))
    moves = [s for s in ir.steps if s.kind == "move"]
    assert moves
    for s in moves:
        carry = [g for g in s.action.grasps if g.role == "carry"]
        assert carry and all(g.approach == "front" for g in carry), (s.index, s.action.family)
        assert s.action.level == "over"
    # the loop of step 1 is first over with E_l clamped: from above, only a twist makes it
    assert moves[0].action.family == "twist"
    assert moves[0].state_after == "E_l - C1u- - C1l- - E_r"


def test_backends_declare_what_they_do_from_above():
    assert get_backend("scara").front_skills == frozenset(SKILLS)
    assert get_backend("dual-arm").front_skills == frozenset(SKILLS)
    # the hand's fingers pass a strand under another (rope permutation); its arm stays above
    assert get_backend("hand").front_skills == frozenset({"rope moving"})


@settings(max_examples=60, deadline=None)
@given(st.floats(0.15, 0.55), st.sampled_from([1, -1]), st.sampled_from(["E_r", "E_l"]),
       st.floats(-0.6, 0.6), st.sampled_from([24, 30, 38]))
def test_a_twist_makes_one_crossing_and_keeps_the_rope_length(s_a, sigma, free, bend, m):
    """Real rope shapes: a gently curved rope of 0.8 m; the curl keeps every link's length
    (the rope neither stretches nor shrinks) and crosses itself exactly once."""
    h = 0.005
    n = 161
    s = np.arange(n) * h
    heading = bend * (s - 0.4)  # a rope lying in a gentle arc
    steps = np.column_stack([np.cos(heading), np.sin(heading)]) * h
    X = np.vstack([np.zeros(2), np.cumsum(steps[:-1], axis=0)])
    out = _twisted(X, h, s_a, m, sigma, free)
    if out is None:
        return
    xy, (a, b), p = out
    links = np.hypot(*np.diff(xy, axis=0).T)
    assert np.allclose(links, h, atol=1e-9)
    found = crossings([xy])
    assert len(found) == 1
    assert a < b and float(np.hypot(*(found[0].point - p))) < 1e-6
    # the rope on the clamped side has not moved
    ia, ib = round(s_a / h), round(s_a / h) + m  # the curl's rope: [s_a, s_a + m h]
    keep = slice(0, ia + 1) if free == "E_r" else slice(ib, n)
    assert ia <= a < b <= ib
    assert np.array_equal(xy[keep], X[keep])
    assert math.isfinite(float(xy.sum()))


def test_compile_emits_the_ir_a_backend_lowers(tmp_path):
    """`knotc compile --emit ir --for scara` writes the IR that `--backend scara` lowers: the
    loop twisted in from above, every carry from the front."""
    from knotlang.cli import main
    from knotlang.ir.schema import from_data
    from knotlang.ir.serialize import loads

    out = tmp_path / "oh.json"
    assert main(["compile", str(RECIPES / "overhand.knot"), "--emit", "ir", "--for", "scara",
                 "--format", "json", "-o", str(out)]) == 0
    doc = from_data(loads(out.read_text()))
    assert [s.action.family for s in doc.steps if s.kind == "move"][0] == "twist"
    assert all(g.approach != "rear" for s in doc.steps if s.kind == "move" for g in s.action.grasps)
    assert main(["compile", str(RECIPES / "overhand.knot"), "--emit", "ir", "--for", "no-such",
                 "-o", str(out)]) == 2
    assert main(["compile", str(RECIPES / "overhand.knot"), "--backend", "scara", "--for", "scara",
                 "-o", str(out)]) == 2


def test_a_family_that_meets_unmeasurable_rope_ends_without_ending_the_search():
    """A link folded to a point has no tangent (ValueError): that candidate family stops, the
    others go on (random 4-move plans hit this; it was an internal error)."""
    from knotlang.ir.realize import _interleave

    def broken():
        yield "a"
        raise ValueError("degenerate rope")

    def fine():
        yield from ("b", "c", "d")

    assert list(_interleave(broken(), fine())) == ["a", "b", "c", "d"]


@pytest.mark.parametrize("first", ["under", "over"])
def test_end_under_a_free_strand_is_done_by_carrying_that_strand_s_end_over(first):
    """From above, `move r.E_r under r.E_l -> A` with E_l free: the gripper carries E_l over
    E_r's terminal segment instead (the same crossing, the same state), never rope under rope."""
    from knotlang.ir.lower import Options, lower
    from knotlang.recipe import check_text

    text = ("knot k {\n  rope r length 0.8 m diameter 6 mm\n  steps {\n"
            f"    loop r sign + first {first} as A\n    move r.E_r under r.E_l -> A sign +\n  }}\n}}\n")
    rep = check_text(text, "k.knot")
    assert rep.ok, [d.message for d in rep.diagnostics]
    doc = lower(rep.recipes[0], "k.knot", text, Options(front=frozenset(SKILLS)))
    step = [s for s in doc.steps if s.kind == "move"][1]
    assert step.state_after == rep.recipes[0].final.text
    assert step.action.level == "over"
    carry = next(g for g in step.action.grasps if g.role == "carry")
    assert carry.approach == "front"
    # the carried point lies on E_l's side of the old crossing: E_l's end was carried
    assert carry.arc_length < doc.steps[0].kdata_after.components[0].length / 2


def test_a_refusal_counts_the_candidates_left_out_before_dragging():
    """An I100 that says "0 candidate paths tried" must not hide the paths that were drawn and
    rejected by the cheap tests (meeting other rope on the way): the user is told how many."""
    from knotlang.ir.realize import Tally

    msg = Tally(seen=7, tried=2, wrong=2).reason()
    assert "2 candidate paths tried" in msg
    assert "2 give another crossing state" in msg
    assert "5 more left out before dragging" in msg
    assert "left out" not in Tally(seen=3, tried=3, wrong=3).reason()


def test_a_bight_too_short_to_reach_is_told_with_its_figures(tmp_path, capsys):
    """From above, the slipknot's second step lays a bight of the standing part between the two
    crossings step 1 made across the bow; when no bight can be generated the refusal says how much
    rope that strand has and how far each leg would have to reach (docs/backends.md)."""
    from knotlang.cli import main
    from knotlang.ir.realize import Tally

    msg = Tally(short_bight=(0.06, 0.025, 0.046)).reason()
    assert "0 candidate paths tried" in msg
    assert "has 0.06 m of rope between its crossings or clamp" in msg
    assert "each leg would need more than 0.05 m" in msg
    out = tmp_path / "slip.json"
    assert main(["compile", str(RECIPES / "slipknot.knot"), "--backend", "scara", "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "error[I100]: step 2 (CO_II)" in err and "a bight of the strand to carry has" in err
    assert not out.exists()
