"""The `.knot` parser: the syntax tree users' tools rely on, and the parse-level codes K000-K003.

Every code has a fixture that triggers it (``tests/fixtures/diagnostics/<CODE>_bad.knot``,
reported at the line:col in :data:`PARSE_CODES`) and one that does not (``<CODE>_good.knot``).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from knotlang.recipe import check_bytes, check_text, parse

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = Path(__file__).resolve().parent / "fixtures" / "diagnostics"

# code -> (line, column) where the bad fixture reports it
PARSE_CODES = {
    "K000": (3, 31),  # the Latin-1 byte 0xe7 in the title
    "K001": (3, 10),  # `lenth`
    "K002": (4, 15),  # `at 1.5`
    "K003": (6, 3),  # the second `closure`
}


def documented_codes(prefix: str) -> set[str]:
    """Codes listed in docs/diagnostics.md whose name starts with ``prefix``."""
    text = (ROOT / "docs" / "diagnostics.md").read_text(encoding="utf-8")
    return set(re.findall(rf"^\| ({prefix}\d+) \|", text, flags=re.M))


def report(path: Path, *, lint: bool = False):
    return check_bytes(path.read_bytes(), str(path), lint=lint)


def test_table_covers_every_documented_parse_code():
    assert set(PARSE_CODES) == documented_codes("K00")
    for code in PARSE_CODES:
        assert (FIXTURES / f"{code}_bad.knot").is_file()
        assert (FIXTURES / f"{code}_good.knot").is_file()


@pytest.mark.parametrize("code", sorted(PARSE_CODES))
def test_bad_fixture_reports_code_at_its_place(code):
    path = FIXTURES / f"{code}_bad.knot"
    rep = report(path)
    assert not rep.ok
    found = [(d.line, d.column) for d in rep.diagnostics if d.code == code]
    assert PARSE_CODES[code] in found, (code, [(d.code, d.line, d.column) for d in rep.diagnostics])
    d = next(d for d in rep.diagnostics if d.code == code and (d.line, d.column) == PARSE_CODES[code])
    assert d.severity == "error"
    line, col = PARSE_CODES[code]
    assert d.render(str(path), rep.text).startswith(f"{path}:{line}:{col}: error[{code}]: ")


@pytest.mark.parametrize("code", sorted(PARSE_CODES))
def test_good_fixture_does_not_report_code(code):
    rep = report(FIXTURES / f"{code}_good.knot", lint=True)
    assert code not in {d.code for d in rep.diagnostics}
    assert rep.ok, [(d.code, d.line, d.column, d.message) for d in rep.diagnostics]


# -- the tree ---------------------------------------------------------------------

def test_overhand_tree_keeps_values_and_positions():
    src = (ROOT / "recipes" / "overhand.knot").read_text(encoding="utf-8")
    f, diags = parse(src, "overhand.knot")
    assert diags == [] and f is not None
    (r,) = f.recipes
    assert (r.name, r.title) == ("overhand", "Overhand knot")
    assert r.aliases == ["thumb knot", "simple knot"] and r.abok == [514]
    assert r.tags == ["stopper", "basic"]
    (rope,) = r.components
    assert (rope.kind, rope.name) == ("rope", "r")
    assert rope.length.si == pytest.approx(0.8) and rope.diameter.si == pytest.approx(0.006)
    assert [(fx.point.text(), fx.how) for fx in r.fixes] == [("r.E_l", "clamp")]
    lines = src.splitlines()
    for s in r.steps:  # every step's span points at its own text
        assert lines[s.span.line - 1][s.span.column - 1:].startswith(s.keyword)
    assert [s.kind for s in r.steps] == ["loop", "cross", "cross"]
    assert [s.skill for s in r.steps] == ["loop production", "rope moving", "rope permutation"]
    loop = r.steps[0]
    assert (loop.at, loop.sign, loop.first, [p.name for p in loop.labels]) == (0.5, -1, "over", ["A"])
    assert loop.expect.text == "E_l - C1u- - C1l- - E_r"
    assert lines[loop.expect.span.line - 1][loop.expect.span.column - 1:].startswith("E_l - C1u-")
    assert r.steps[1].target.text() == "A.over -> A" and r.steps[1].level == "over"
    assert r.goal.text == "E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r"
    assert r.closure.over == "3_1" and r.closure.under is None
    assert [p.text() for p in r.tighten.pull] == ["r.E_l", "r.E_r"]
    assert [c[2] for c in f.comments][:2] == [lines[0], lines[1]]


ALL_CONSTRUCTS = """\
knot demo "Demo" {
  note "one" note "two"
  source "here"
  rope r length 80 cm diameter 6 mm material "nylon" stiffness 0.002
  post p diameter 20 mm at (0.4 m, 0.2 m) angle 90 deg
  ring q
  rope s
  fix s.E_r weight 50 g
  hands 1
  approach front
  start r: E_l - E_r; object p: E_l - E_r; object q: E_l - E_r; s: E_l - E_r
  steps {
    CO_I r sign - first under size 0.2 grasp parallel as A
    CO_IV r.E_r over A.under -> A sign + angle 0.5 rad length 0.1 as B
    UO_IV r.E_r
    permute r.E_l over r.E_l -> A sign + as C
    UO_I A
  }
  closure 0_1 under 0_1
  tighten pull r.E_l hold r.E_r
}
knot auto { steps { loop r sign - first over as K  move r.E_r over K.over -> K  move r.E_r under s2.under -> K }
  tighten auto }
"""


def test_every_construct_parses_into_the_tree():
    f, diags = parse(ALL_CONSTRUCTS)
    assert diags == [] and f is not None
    demo, auto = f.recipes
    assert demo.notes == ["one", "two"] and demo.sources == ["here"]
    r, p, q, s = demo.components
    assert s.is_rope
    assert (r.length.si, r.material, r.stiffness.value) == (pytest.approx(0.8), "nylon", 0.002)
    assert (p.kind, q.kind) == ("post", "ring") and not p.is_rope
    assert [c.si for c in p.at] == [pytest.approx(0.4), pytest.approx(0.2)]
    assert p.angle.si == pytest.approx(3.141592653589793 / 2)
    assert (demo.fixes[0].how, demo.fixes[0].amount.si) == ("weight", pytest.approx(0.05))
    assert (demo.hands, demo.approach) == (1, "front")
    assert [(s.keyword, s.kind) for s in demo.steps] == [
        ("CO_I", "loop"), ("CO_IV", "cross"), ("UO_IV", "pull_out"), ("permute", "cross"), ("UO_I", "pull_kink")]
    co1 = demo.steps[0]
    assert (co1.size, co1.grasp, co1.first) == (0.2, "parallel", "under")
    co4 = demo.steps[1]
    assert co4.angle.si == 0.5 and co4.length.si == pytest.approx(0.1)
    assert demo.steps[3].skill == "rope permutation"
    assert (demo.closure.over, demo.closure.under) == ("0_1", "0_1")
    assert [x.text() for x in demo.tighten.hold] == ["r.E_r"]
    assert auto.tighten.auto and auto.steps[0].labels[0].name == "K"


def test_the_demo_recipe_also_checks():
    """Its steps are legal moves (its claims are only there to be parsed)."""
    rep = check_text(ALL_CONSTRUCTS, claims=False)
    assert rep.ok, [(d.code, d.line, d.column, d.message) for d in rep.diagnostics]
    # A and B are pulled out again; only the kink C made by `permute` is left
    assert str(rep.recipes[0].final) == ("r: E_l - C1u+ - C1l+ - E_r; object p: E_l - E_r; object q: E_l - E_r; "
                                         "s: E_l - E_r")


@pytest.mark.parametrize("word, kind", [("arrange", "arrange"), ("AO_III", "arrange")])
def test_arrange_spellings(word, kind):
    f, diags = parse(f"knot k {{ steps {{ {word} A, B, C }} }}")
    assert diags == []
    step = f.recipes[0].steps[0]
    assert step.kind == kind and [p.name for p in step.crossings] == ["A", "B", "C"]


@pytest.mark.parametrize("text, kind", [("pull r.E_l out", "pull_out"), ("UO_IV r.E_l", "pull_out"),
                                        ("pull kink A", "pull_kink"), ("UO_I A", "pull_kink"),
                                        ("pull A, B apart", "pull_apart"), ("UO_II A, B", "pull_apart")])
def test_pulling_spellings(text, kind):
    f, diags = parse(f"knot k {{ steps {{ {text} }} }}")
    assert diags == []
    assert f.recipes[0].steps[0].kind == kind
    assert f.recipes[0].steps[0].skill == "rope pulling"


def test_composite_knot_names_are_not_comments():
    f, diags = parse("knot k {\n  closure 3_1#3_1* under 3_1#3_1  # the square knot\n goal E_l - E_r\n}\n")
    assert diags == []
    c = f.recipes[0].closure
    assert (c.over, c.under) == ("3_1#3_1*", "3_1#3_1")
    assert [t for _, _, t in f.comments] == ["# the square knot"]


def test_strings_unescape():
    f, diags = parse('knot k { title "a \\"quoted\\" word \\\\ and \\u00e7a" goal E_l - E_r }')
    assert diags == []
    assert f.recipes[0].title == 'a "quoted" word \\ and \u00e7a'


# -- K001: syntax errors phrased for people, several per run ------------------------

SEVERAL_ERRORS = """\
knot a {
  rope r lenth 1 m
  steps {
    loop r sign - first over as A
    move r.E_r ovr A.over -> A
  }
  closure 3-1
}
knot b {
  abok x
}
"""


def test_parser_recovers_and_reports_every_independent_error():
    rep = check_text(SEVERAL_ERRORS, "s.knot")
    got = [(d.code, d.line, d.column) for d in rep.diagnostics]
    assert got == [("K001", 2, 10), ("K001", 5, 16), ("K001", 7, 11), ("K001", 10, 8)]


LARK_WORDS = ("Token(", "Expected one of", "Unexpected", "lark", "Traceback", "$END", "__ANON", "_ITEM")


@pytest.mark.parametrize("src", [
    SEVERAL_ERRORS, "knot", "knot k", "knot k {", "knot k { steps {", "knot k { steps { loop",
    "knot k { rope r length }", "knot k { closure }", "knot 3 { }", "}", "knot k { abok 1, }",
    'knot k { title "unterminated\n}', "knot k { fix r.E_l clamp 3 furlongs }", "knot k { tags a,, b }",
    "knot k { steps { move r.E_r sideways r } }", "knot k { hands two }", "knot k { steps { arrange A B C } }",
])
def test_syntax_errors_say_what_was_expected_in_users_words(src):
    rep = check_text(src, "e.knot")
    errs = [d for d in rep.diagnostics if d.code == "K001"]
    assert errs and rep.file is None
    for d in errs:
        assert "expected" in d.message or "unexpected" in d.message
        for w in LARK_WORDS:
            assert w not in d.message, d.message
        lines = src.split("\n")
        assert 1 <= d.line <= len(lines)
        assert 1 <= d.column <= len(lines[d.line - 1]) + 1


def test_expected_tokens_are_the_ones_really_accepted():
    rep = check_text("knot k {\n  steps {\n    loop r sign x\n  }\n}\n")
    (d,) = rep.diagnostics
    assert (d.code, d.line, d.column) == ("K001", 3, 17)
    assert d.message == "unexpected `x`; expected `+` or `-`"


def test_nul_byte_is_located():
    rep = check_bytes(b"knot k {\n  title \"a\x00\"\n}\n", "n.knot")
    (d,) = rep.diagnostics
    assert (d.code, d.line, d.column) == ("K001", 2, 11)


def test_empty_file_is_fine():
    rep = check_text("")
    assert rep.ok and rep.recipes == []
    rep = check_text("# only a comment\n\n")
    assert rep.ok and rep.recipes == []


# -- K000 ----------------------------------------------------------------------------

def test_not_utf8_reports_the_first_bad_byte():
    rep = check_bytes("knot k {\n  # ok: é\n  note \"".encode() + b"\xff\xfe\"\n}\n", "b.knot")
    (d,) = rep.diagnostics
    assert (d.code, d.line, d.column) == ("K000", 3, 9)
    assert "0xff" in d.message


def test_byte_order_mark_is_not_a_column():
    rep = check_bytes("\ufeffknot k {\n  steps { loop r sign x }\n}\n".encode(), "bom.knot")
    assert [(d.code, d.line, d.column) for d in rep.diagnostics] == [("K001", 2, 23)]


# -- K002 / K003 variants ------------------------------------------------------------

@pytest.mark.parametrize("item, col", [
    ("rope r length 3 kg", 17),
    ("rope r length 0.8 m diameter 6", 32),  # a bare number would be 6 m: a unit is required
    ("rod p length 20", 16),
    ("rope r diameter -1 mm", 19),
    ("rope r length 1e999 m", 17),
    ("rod p length 0 m", 16),
    ("hands 3", 3),
    ("steps { loop r size 1.5 sign - first over }", 23),
    ("steps { loop r at -0.1 sign - first over }", 21),
    ("steps { loop r sign - first over as A\n move r.E_r over A.over -> A angle 3 m }", None),
    ("steps { loop r sign - first over as A\n move r.E_r over A.over -> A length 2 kg }", None),
])
def test_values_that_make_no_sense_are_K002(item, col):
    src = "knot k {\n  " + item + "\n}\n"
    rep = check_text(src)
    k002 = [d for d in rep.diagnostics if d.code == "K002"]
    assert k002, [(d.code, d.message) for d in rep.diagnostics]
    if col is not None:
        assert (k002[0].line, k002[0].column) == (2, col)
    assert not rep.ok


@pytest.mark.parametrize("src, line, col", [
    ("knot k {\n  rope r\n  rope r\n  goal E_l - E_r\n}\n", 3, 3),
    ("knot k { goal E_l - E_r }\nknot k { goal E_l - E_r }\n", 2, 1),
    ("knot k {\n  steps {\n    loop r sign - sign + first over\n  }\n}\n", 3, 19),
    ("knot k {\n  steps {\n    loop r sign - first over\n    expect E_l - C1u- - C1l- - E_r\n"
     "    expect E_l - C1u- - C1l- - E_r\n  }\n}\n", 5, 12),
    ("knot k \"A\" {\n  title \"B\"\n  goal E_l - E_r\n}\n", 2, 3),
    ("knot k {\n  steps { loop r sign - first over }\n  steps { loop r sign - first over }\n}\n", 3, 3),
])
def test_things_given_twice_are_K003(src, line, col):
    rep = check_text(src)
    assert ("K003", line, col) in [(d.code, d.line, d.column) for d in rep.diagnostics]


def test_expect_before_any_step_is_rejected():
    rep = check_text("knot k {\n  steps {\n    expect E_l - E_r\n    loop r sign - first over\n  }\n}\n")
    assert [(d.code, d.line, d.column) for d in rep.diagnostics] == [("K002", 3, 12)]


# -- bugs found while writing these tests ---------------------------------------------

def test_braced_visit_spelling_is_accepted_in_recipes():
    rep = check_text("knot k {\n  start E_l - C1^{u-} - C1^{l-} - E_r\n  steps { pull kink C1 }\n}\n")
    assert rep.ok, [(d.code, d.line, d.column, d.message) for d in rep.diagnostics]


@pytest.mark.parametrize("escape", ["\\x", "\\u12", "\\N{nope}", "\\U99999999"])
def test_bad_string_escape_is_a_located_diagnostic(escape):
    rep = check_text('knot k {\n  title "' + escape + '"\n  steps { loop r sign - first over }\n}\n')
    assert [(d.code, d.line) for d in rep.diagnostics if d.severity == "error"] == [("K002", 2)]


@pytest.mark.parametrize("item", ["abok " + "9" * 5000, "hands " + "9" * 5000])
def test_huge_integers_are_K002(item):
    rep = check_text("knot k {\n  " + item + "\n  steps { loop r sign - first over }\n}\n")
    assert [(d.code, d.line, d.column) for d in rep.diagnostics] == [("K002", 2, 3 + item.index(" ") + 1)]


def test_fix_hold_parses():
    f, diags = parse("knot k {\n  fix r.E_r hold\n  steps { loop r sign - first over }\n}\n")
    assert diags == [] and f.recipes[0].fixes[0].how == "hold"


def test_a_misspelt_unit_is_pointed_at_whole():
    """`6 mn` is not `6 m` followed by a stray `n`: the caret covers the word."""
    rep = check_text("knot k {\n  rope r length 0.8 m diameter 6 mn\n}\n")
    (d,) = [d for d in rep.diagnostics if d.severity == "error"]
    assert (d.code, d.line, d.column, d.length) == ("K001", 2, 34, 2)
    assert "`mn`" in d.message


@pytest.mark.parametrize("src, word, want", [
    ("knot k {\n  rope r length 0.8 m diameter 6 mm\n  closur 3_1\n}\n", "closur", "closure"),
    ("knot k {\n  steps {\n    mvoe r.E_r over r\n  }\n}\n", "mvoe", "move"),
])
def test_a_misspelt_keyword_gets_a_suggestion(src, word, want):
    rep = check_text(src)
    d = next(d for d in rep.diagnostics if d.code == "K001" and f"`{word}`" in d.message)
    assert d.hint == f"did you mean `{want}`?"


def test_no_suggestion_for_a_word_like_no_keyword():
    rep = check_text("knot k {\n  rope r length 0.8 m diameter 6 mm\n  zzzqx 3_1\n}\n")
    (d,) = [d for d in rep.diagnostics if d.code == "K001"]
    assert d.hint is None or "did you mean" not in d.hint


def test_an_unclosed_brace_is_named_at_the_end_of_the_file():
    src = 'knot my_stopper "t" {\n  rope r length 0.8 m diameter 6 mm  # a } in a comment\n  note "a { in a string"\n  steps { loop r sign - first over }\n'
    rep = check_text(src)
    (d,) = [d for d in rep.diagnostics if d.code == "K001"]
    assert "end of file" in d.message
    assert d.hint == "a `}` is missing: the `{` at 1:21 (`knot my_stopper`) is never closed"


def test_a_backquote_is_quoted_readably():
    (d, *_) = check_text("knot k {\n  abok `\n}\n").diagnostics
    assert d.code == "K001" and d.message.startswith("unexpected `` ` ``;")
