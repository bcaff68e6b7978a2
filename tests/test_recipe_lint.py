"""`knotc lint` warnings K101-K110: each has a fixture that triggers it at the line:col in
:data:`LINT_CODES` and one that does not. Warnings never make `check` fail."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from knotlang.recipe import check_bytes, check_text

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = Path(__file__).resolve().parent / "fixtures" / "diagnostics"

STEPS = "steps"  # K102/K103: somewhere inside the recipe's steps block (not implemented yet)
LINT_CODES = {
    "K101": (5, 5),  # the `pull r.E_r out` that undoes line 4
    "K102": STEPS,
    "K103": STEPS,
    "K104": (7, 8),  # at the goal
    "K105": (2, 3),  # at the steps block (no goal)
    "K106": (5, 38),  # the unused `C`
    "K107": (1, 1),
    "K108": (3, 10),  # `r.S0` (and `r.S1` on line 4)
    "K109": (1, 1),
    "K110": (8, 3),  # the closure claim (and the tighten claim on line 9)
    "K111": (1, 1),  # a file with no knot
}

PLANNER = ("knotlang.plan", "plan_between")
NEEDS = {"K102": [PLANNER], "K103": [PLANNER], "K105": [("knotlang.tighten", "tighten")],
         "K110": [("knotlang.identify", "identify"), ("knotlang.tighten", "tighten")]}


def need(module: str, attr: str) -> None:
    mod = pytest.importorskip(module)
    if not hasattr(mod, attr):
        pytest.skip(f"{module}.{attr} is not available yet")


def without_layers(monkeypatch, *modules: str) -> None:
    """Make ``import knotlang.<layer>`` fail, as on an installation without that layer."""
    for m in modules:
        monkeypatch.setitem(sys.modules, m, None)


def lint(path: Path):
    return check_bytes(path.read_bytes(), str(path), lint=True)


def codes(rep):
    return [(d.code, d.line, d.column) for d in rep.diagnostics]


def test_table_covers_every_documented_warning():
    text = (ROOT / "docs" / "diagnostics.md").read_text(encoding="utf-8")
    assert set(LINT_CODES) == set(re.findall(r"^\| (K1\d\d) \|", text, flags=re.M))
    for code in LINT_CODES:
        assert (FIXTURES / f"{code}_bad.knot").is_file() and (FIXTURES / f"{code}_good.knot").is_file()


@pytest.mark.parametrize("code", sorted(LINT_CODES))
def test_bad_fixture_warns_at_its_place(code, monkeypatch):
    if code == "K110":
        without_layers(monkeypatch, "knotlang.identify", "knotlang.tighten")
    else:
        for n in NEEDS.get(code, []):
            need(*n)
    path = FIXTURES / f"{code}_bad.knot"
    rep = lint(path)
    assert rep.ok, codes(rep)  # a warning is not an error
    hits = [d for d in rep.diagnostics if d.code == code]
    assert hits, codes(rep)
    assert all(d.severity == "warning" for d in hits)
    if not rep.recipes:  # K111: nothing to point into but the file's start
        assert [(d.line, d.column) for d in hits] == [LINT_CODES[code]]
        return
    if LINT_CODES[code] == STEPS:
        span = rep.recipes[0].recipe.steps_span
        assert any(span.line <= d.line <= span.end_line for d in hits), codes(rep)
    else:
        assert LINT_CODES[code] in [(d.line, d.column) for d in hits], codes(rep)
        d = next(d for d in hits if (d.line, d.column) == LINT_CODES[code])
        assert d.render(str(path), rep.text).startswith(f"{path}:{d.line}:{d.column}: warning[{code}]: ")


@pytest.mark.parametrize("code", sorted(LINT_CODES))
def test_good_fixture_does_not_warn(code):
    for n in NEEDS.get(code, []):
        need(*n)
    rep = lint(FIXTURES / f"{code}_good.knot")
    assert rep.ok, codes(rep)
    assert code not in {d.code for d in rep.diagnostics}, codes(rep)


@pytest.mark.parametrize("code", sorted(LINT_CODES))
def test_check_reports_no_warnings(code):
    path = FIXTURES / f"{code}_bad.knot"
    rep = check_bytes(path.read_bytes(), str(path))
    assert rep.ok and rep.warnings == 0, codes(rep)


def test_every_numbered_segment_is_reported():
    rep = lint(FIXTURES / "K108_bad.knot")
    assert [c for c in codes(rep) if c[0] == "K108"] == [("K108", 3, 10), ("K108", 4, 21)]


def test_unchecked_claims_name_the_missing_layer(monkeypatch):
    without_layers(monkeypatch, "knotlang.identify")
    rep = lint(FIXTURES / "K110_bad.knot")
    (d,) = [d for d in rep.diagnostics if d.code == "K110"]
    assert (d.line, d.column) == (8, 3) and "closure" in d.message
    without_layers(monkeypatch, "knotlang.tighten")
    rep = lint(FIXTURES / "K110_bad.knot")
    assert [(c, line) for c, line, _ in codes(rep) if c == "K110"] == [("K110", 8), ("K110", 9)]
    assert "tighten" in [d for d in rep.diagnostics if d.code == "K110"][1].message


def test_without_the_tightening_layer_no_untightenable_warning_is_guessed(monkeypatch):
    without_layers(monkeypatch, "knotlang.tighten")
    rep = lint(FIXTURES / "K105_bad.knot")
    assert "K105" not in {d.code for d in rep.diagnostics}


def test_recipe_without_claims_never_gets_K110(monkeypatch):
    without_layers(monkeypatch, "knotlang.identify", "knotlang.tighten")
    rep = lint(FIXTURES / "K107_bad.knot")  # has a tighten claim but no closure claim
    assert [c for c in codes(rep) if c[0] == "K110"] == [("K110", 8, 3)]
    rep = check_text("knot k {\n  steps { loop r sign - first over as A\n pull kink A }\n}\n", lint=True)
    assert "K110" not in {d.code for d in rep.diagnostics}


def test_undone_step_says_which_step_made_it():
    rep = lint(FIXTURES / "K101_bad.knot")
    (d,) = [d for d in rep.diagnostics if d.code == "K101"]
    assert "crossing `B`" in d.message and "line 4" in d.message


def test_ends_apart_without_a_goal_points_at_the_steps():
    rep = check_text("knot k {\n  steps {\n    loop r sign + first over as A\n"
                     "    move r.E_r over A.over -> A sign + as B\n  }\n  closure 0_1\n}\n", lint=True)
    assert ("K104", 2, 3) in codes(rep)


def test_no_claim_warnings_for_a_rope_without_crossings():
    rep = check_text("knot k {\n  steps {\n    loop r sign + first over as A\n    pull kink A\n  }\n}\n", lint=True)
    # the two steps cancel out (K101), so the planner's minimum is no step at all (K102)
    assert {d.code for d in rep.diagnostics} == {"K101", "K102"}


def test_a_recipe_with_errors_gets_no_warnings():
    rep = check_text("knot k {\n  steps {\n    loop r.S0 sign + first over as A\n    pull kink B\n  }\n}\n", lint=True)
    assert codes(rep) == [("K011", 4, 15)]


def test_warnings_come_sorted_by_place():
    rep = lint(FIXTURES / "K103_bad.knot")
    keys = [(d.line, d.column, d.code) for d in rep.diagnostics]
    assert keys == sorted(keys) and len(keys) >= 3


def test_a_file_without_a_knot_is_a_lint_warning():
    from knotlang.recipe import check_text

    rep = check_text("# only a comment\n", "empty.knot", lint=True)
    assert [(d.code, d.severity, d.line) for d in rep.diagnostics] == [("K111", "warning", 1)]
    assert check_text("# only a comment\n", "empty.knot").diagnostics == []  # `check`: errors only


def test_allow_comment_silences_that_warning_on_its_line_only():
    from knotlang.recipe import check_text

    base = "knot k {\n  steps {%s\n    loop r sign - first over as A\n  }\n}\n"
    codes = lambda text: [d.code for d in check_text(text, "k.knot", lint=True).diagnostics]  # noqa: E731
    assert "K106" in codes(base % "")  # label A is never used
    text = "knot k {\n  steps {\n    loop r sign - first over as A  # knotc: allow K106\n  }\n}\n"
    assert "K106" not in codes(text)
    assert "K106" in codes(text.replace("allow K106", "allow K107"))
    assert "K106" not in codes(text.replace("allow K106", "allow K103, K106"))
    # an error is never allowed away
    bad = "knot k {\n  steps {\n    loop q sign - first over  # knotc: allow K020\n  }\n}\n"
    assert [d for d in check_text(bad, "k.knot", lint=True).diagnostics if d.severity == "error"]


LONG_WITH_CLAMP = """\
knot long_one {
  rope r length 1 m diameter 6 mm
  fix r.E_l clamp
  steps {
    CO_I r sign + first over
    CO_IV r.E_r over r.S1 sign + as B
    CO_I r.S2 sign - first under as C
    CO_IV r.E_r over r.S3 sign + as D
    AO_III B, C, D
  }
  goal E_l - C1u+ - C2l- - C3l+ - C2u- - C4l+ - C1l+ - C4u+ - C3u+ - E_r
}
"""


def test_longer_than_minimum_with_a_clamped_end():
    """Every 3-move plan to this goal carries the clamped E_l; the shortest that never does has
    4 moves, so 5 steps are still one too many (K102 said nothing when the fixed end ruled out
    every unconstrained minimal plan)."""
    pytest.importorskip("knotlang.plan")
    rep = check_text(LONG_WITH_CLAMP, lint=True)
    (d,) = [d for d in rep.diagnostics if d.code == "K102"]
    assert "5 steps can be done in 4" in d.message


ER_CLAMPED = """\
knot er {
  rope r length 0.8 m diameter 6 mm
  fix r.E_r clamp
  hands 1
  steps {
    move r.E_l over r sign - as C3
    move r.E_l under C3.over -> C3 sign - as C2
    move r.E_l over C3.over -> C2 sign - as C1  # knotc: allow K106
  }
  goal E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r
  closure 3_1
  tighten pull r.E_l, r.E_r
}
"""


def test_regrasps_are_compared_with_plans_that_keep_the_clamped_end_still():
    """The one-regrasp plans to this overhand carry the clamped E_r (the compiler refuses them,
    I101); the plans that keep it still need 2 regrasps, as these steps do: no K103."""
    pytest.importorskip("knotlang.plan")
    rep = check_text(ER_CLAMPED, lint=True)
    assert rep.ok and [d.code for d in rep.diagnostics] == []
