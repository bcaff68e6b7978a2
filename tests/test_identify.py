"""Knot identity: known answers, the Jones polynomial, the table, ``knotc identify``."""

from __future__ import annotations

import ast
import importlib
import json
import os
import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_alexander import pd_word

from knotlang.cli import main
from knotlang.identify import PD, default_table, format_jones, identify, jones
from knotlang.identify.jones import signs_from_labels, state_sum_bracket, tangle_bracket
from knotlang.identify.laurent import divide, mul
from knotlang.topology import State

OVERHAND = "E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r"  # Yamakawa's: left-handed
FIGURE_EIGHT = "E_l - C1u- - C2l+ - C3u+ - C1l- - C4u- - C3l+ - C2u+ - C4l- - E_r"  # projected curve
SLIPKNOT = "E_l - C1l- - C2u- - C3u+ - C4l+ - C5u+ - C3l+ - C2l- - C1u- - C4u+ - C5l+ - E_r"
GRANNY = ("E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - "
          "C4u- - C5l- - C6u- - C4l- - C5u- - C6l- - E_r")
SQUARE = ("E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - "
          "C4l+ - C5u+ - C6l+ - C4u+ - C5l+ - C6u+ - E_r")
END_IN_LOOP = "E_l - C1u+ - C2l+ - C1l+ - C2u+ - E_r"  # semantics §3: its end lies inside the loop


def _mirror_word(text: str) -> str:
    """The mirror image (z -> -z) seen from above: every crossing changes."""
    st_ = State.parse(text)
    word = tuple(tuple(code ^ 3 for code in comp) for comp in st_.word)  # flip level and sign
    return State(word, st_.components).text


def t_poly(terms: dict[int, int]) -> dict[int, int]:
    """A polynomial in t given as {power of t: coefficient}, in the module's s = t^(1/2)."""
    return {2 * e: c for e, c in terms.items()}


# -- known answers -----------------------------------------------------------

def test_overhand_is_the_left_handed_trefoil():
    r = identify(State.parse(OVERHAND))
    assert r.ends_same_face
    assert r.over.name == "3_1" and r.over.factors == (("3_1", True),)
    assert r.over.jones == t_poly({-4: -1, -3: 1, -1: 1})
    assert format_jones(r.over.jones) == "-t^-4 + t^-3 + t^-1"
    assert r.over.crossings == 3
    assert r.under == r.over


def test_mirror_images_flip_mirror():
    for text in (OVERHAND, GRANNY, SQUARE, FIGURE_EIGHT):
        a = identify(State.parse(text)).over
        b = identify(State.parse(_mirror_word(text))).over
        assert a.name == b.name
        assert sorted((n, not m) for n, m in a.factors) == sorted(b.factors) or a.jones == b.jones
    assert identify(State.parse(_mirror_word(OVERHAND))).over.factors == (("3_1", False),)


def test_figure_eight_is_4_1():
    state = State.parse(FIGURE_EIGHT)
    r = identify(state)
    assert (r.over.name, r.over.factors, r.over.crossings) == ("4_1", (("4_1", False),), 4)


def test_slipknot_and_unknot_are_0_1():
    for text in (SLIPKNOT, "E_l - E_r"):
        r = identify(State.parse(text))
        assert r.over.name == r.under.name == "0_1"
        assert r.over.crossings == 0 and r.over.factors == () and r.over.jones == {0: 1}


def test_granny_and_square_differ():
    g = identify(State.parse(GRANNY)).over
    s = identify(State.parse(SQUARE)).over
    assert g.name == s.name == "3_1#3_1"
    assert g.factors == (("3_1", True), ("3_1", True))
    assert s.factors == (("3_1", False), ("3_1", True))
    assert g.jones != s.jones and g.crossings == s.crossings == 6


def test_granny_and_square_share_alexander_and_are_named_by_both_invariants():
    g = identify(State.parse(GRANNY)).over
    s = identify(State.parse(SQUARE)).over
    assert g.alexander == s.alexander == {-2: 1, -1: -2, 0: 3, 1: -2, 2: 1}  # (t^-1 - 1 + t)^2
    assert g.invariants == s.invariants == ("jones", "alexander")
    assert g.describe() == "3_1*#3_1*" and s.describe() == "3_1#3_1*"


# The 11-crossing knot 11n_19 (KnotInfo's diagram) shares 4_1's Jones polynomial.
K11N19 = ("E_l - C1u+ - C2l- - C3u- - C1l+ - C4u+ - C5u+ - C6l+ - C3l- - C2u- - C4l+ - C7l- - "
          "C8u- - C9l- - C10u- - C11l- - C6u+ - C5l+ - C7u- - C8l- - C9u- - C10l- - C11u- - E_r")


def test_a_knot_outside_the_table_with_a_table_jones_is_not_named():
    r = identify(State.parse(K11N19)).over
    assert r.jones == default_table().by_name["4_1"].jones and r.crossings == 11
    assert r.name is None and r.factors == () and r.candidates == ()
    assert r.ruled_out == ((("4_1", False),),)
    assert r.alexander != default_table().by_name["4_1"].alexander
    assert r.invariants == ("jones", "alexander")
    assert "not in the table" in r.describe() and "4_1's" in r.describe()


def test_four_overhands_in_a_row_are_a_sum_of_four():
    four = " - ".join(["E_l", *(f"C{3 * i + x}{lv}-" for i in range(4)
                                for lv, x in zip("ululul", (1, 2, 3, 1, 2, 3))), "E_r"])
    r = identify(State.parse(four)).over
    assert r.crossings == 12
    assert r.name == "3_1#3_1#3_1#3_1"
    assert r.factors == (("3_1", True),) * 4  # four left-handed trefoils
    assert r.invariants == ("jones", "alexander")
    assert r.describe().startswith("3_1*#3_1*#3_1*#3_1* (by Jones and Alexander; with 12 crossings")
    assert r.to_json()["certain"] is False  # 12 crossings: a knot beyond the table could share both
    assert identify(State.parse(OVERHAND)).over.to_json()["certain"] is True


def test_names_rest_on_jones_alone_above_the_alexander_bound(monkeypatch):
    monkeypatch.setattr(importlib.import_module("knotlang.identify.knot_type"), "ALEXANDER_MAX_CROSSINGS", 3)
    r = identify(State.parse(FIGURE_EIGHT)).over
    assert r.name == "4_1" and r.alexander is None and r.invariants == ("jones",)
    assert "by Jones alone" in r.describe()
    assert identify(State.parse(OVERHAND)).over.invariants == ("jones", "alexander")  # 3 crossings


def test_ends_in_different_faces_give_two_closures():
    r = identify(State.parse(END_IN_LOOP))
    assert not r.ends_same_face
    assert r.over.name == "0_1"
    assert r.under.name == "3_1" and r.under.factors == (("3_1", False),)


def torus_2(n: int) -> str:
    """The (2, n) torus knot as an open word (n odd): each strand alternates over/under."""
    first = [f"C{i}{'u' if i % 2 else 'l'}+" for i in range(1, n + 1)]
    second = [f"C{i}{'l' if i % 2 else 'u'}+" for i in range(1, n + 1)]
    return " - ".join(["E_l", *first, *second, "E_r"])


@pytest.mark.parametrize("n", [3, 5, 7, 11, 21, 41])
def test_torus_knots_match_the_closed_form(n):
    """V(T(2,n)) = t^((n-1)/2) (1 + t^2 - t^3 + ... - t^n): exact for 41 crossings, which
    a 2^41 state sum could not do."""
    r = identify(State.parse(torus_2(n)))
    terms = {0: 1, **{k: (-1) ** k for k in range(2, n + 1)}}
    assert r.over.jones == t_poly({e + (n - 1) // 2: c for e, c in terms.items()})
    assert r.over.crossings == n
    if n == 3:
        assert r.over.factors == (("3_1", False),)
    if n == 5:
        assert r.over.factors == (("5_1", False),)  # 10_132 shares V, but has 10 crossings
    if n == 7:
        assert r.over.factors == (("7_1", False),)
    if n >= 11:  # beyond the table: reported by its invariant only
        assert r.over.name is None and r.over.candidates == ()


def test_rope_round_a_post_is_a_link_reported_by_jones():
    # a round turn: the rope passes over, under, over, under a rod
    r = identify(State.parse("r: E_l - C1u+ - C2l- - E_r; object rod: E_l - C1l+ - C2u- - E_r"))
    assert r.over.name is None and r.over.components == 2
    assert r.over.candidates == ()
    assert "t^(" in format_jones(r.over.jones)  # two components: half-integer powers


# -- the bracket --------------------------------------------------------------

def test_every_table_pd_code_reproduces_its_jones():
    table = default_table()
    assert len(table.knots) == 250
    for k in table.knots:
        if k.pd:
            pd = PD(k.pd, signs_from_labels(k.pd))
            assert jones(pd) == k.jones, k.name


def test_tangle_bracket_equals_state_sum_on_table_knots():
    for k in default_table().knots[1:40]:  # up to 8 crossings
        pd = PD(k.pd, signs_from_labels(k.pd))
        assert tangle_bracket(pd) == state_sum_bracket(pd), k.name


polys = st.dictionaries(st.integers(-6, 6), st.integers(-4, 4).filter(bool), min_size=1, max_size=5)


@settings(max_examples=150, deadline=None)
@given(polys, polys)
def test_exact_division_undoes_multiplication(p, q):
    assert divide(mul(p, q), q) == p
    r = dict(p)
    r[max(r) + 1] = 1  # p + x^k is not a multiple of p*q in general; never a wrong quotient
    got = divide(r, q)
    assert got is None or mul(got, q) == r


# -- the table -----------------------------------------------------------------

def test_table_reports_jones_twins_honestly():
    table = default_table()
    j51 = table.by_name["5_1"].jones
    j10 = table.by_name["10_132"].jones
    assert {-e: c for e, c in j10.items()} == j51 or j10 == j51  # the classic pair
    both = table.candidates(j51, diagram_crossings=10)
    assert {c[0][0] for c in both} == {"5_1", "10_132"}
    assert [c[0][0] for c in table.candidates(j51, diagram_crossings=5)] == ["5_1"]


def test_table_names_sums_and_chirality():
    table = default_table()
    j = table.by_name["3_1"].jones
    jm = {-e: c for e, c in j.items()}
    assert table.candidates(mul(j, j), 6) == [(("3_1", False), ("3_1", False))]
    assert table.candidates(mul(j, jm), 6) == [(("3_1", False), ("3_1", True))]
    j41 = table.by_name["4_1"].jones
    assert table.candidates(mul(mul(j, j41), jm), 10) == [(("3_1", False), ("3_1", True), ("4_1", False))]
    assert table.candidates({0: 1}) == [()]


def test_table_finds_sums_of_any_number_of_factors():
    table = default_table()
    j = table.by_name["3_1"].jones
    jm = {-e: c for e, c in j.items()}
    p = {0: 1}
    for _ in range(6):
        p = mul(p, jm)
    assert table.candidates(p, 18) == [(("3_1", True),) * 6]
    assert table.candidates(p, 18, max_factors=5) == []
    assert table.candidates(mul(p, j), 21) == [(("3_1", False),) + (("3_1", True),) * 6]
    j41 = table.by_name["4_1"].jones
    q = {0: 1}
    for _ in range(4):
        q = mul(q, j41)
    # 8_9 shares 4_1#4_1's Jones polynomial: three ways by Jones, one by Alexander too
    assert [tuple(n for n, _ in c) for c in table.candidates(q, 16)] == [
        ("8_9", "8_9"), ("4_1", "4_1", "8_9"), ("4_1", "4_1", "4_1", "4_1")]
    a41 = table.by_name["4_1"].alexander
    a = mul(mul(a41, a41), mul(a41, a41))
    assert table.candidates(q, 16, alexander=a) == [(("4_1", False),) * 4]


def test_factor_names_are_in_table_order():
    table = default_table()
    j = mul(table.by_name["10_1"].jones, table.by_name["3_1"].jones)
    assert [tuple(n for n, _ in c) for c in table.candidates(j, 13)] == [("3_1", "10_1")]


def test_chiral_knot_with_symmetric_jones_has_unknown_mirror():
    table = default_table()
    k = table.by_name["9_42"]
    assert not k.amphicheiral and {-e: c for e, c in k.jones.items()} == k.jones
    assert table.candidates(k.jones, 9) == [(("9_42", None),)]


# -- the table's own diagrams ------------------------------------------------------

# Measured (docs/identify.md): from its own KnotInfo diagram every table knot is named
# correctly except these, whose Jones and Alexander polynomials both agree with another
# table knot's (or sum's) and whose diagram has enough crossings for either.
STILL_TWINS = {"9_12": {"9_12", "4_1#5_2"}, "10_25": {"10_25", "10_56"}, "10_56": {"10_25", "10_56"},
               "10_40": {"10_40", "10_103"}, "10_103": {"10_40", "10_103"},
               "10_129": {"8_8", "10_129"}, "10_132": {"5_1", "10_132"}, "10_156": {"8_16", "10_156"}}


def test_every_table_knot_from_its_own_diagram():
    named = 0
    for k in default_table().knots[1:]:
        ident = identify(State.parse(pd_word(k.pd)))
        r = ident.over
        assert ident.ends_same_face and r.invariants == ("jones", "alexander"), k.name
        if k.name in STILL_TWINS:
            assert r.name is None, k.name
            assert {"#".join(n for n, _ in c) for c in r.candidates} == STILL_TWINS[k.name], k.name
            continue
        assert r.name == k.name, (k.name, r.describe())  # never another knot's name
        assert r.factors == ((k.name, False if k.amphicheiral or
                              {-e: c for e, c in k.jones.items()} != k.jones else None),), k.name
        named += 1
    assert named == 241


def test_alexander_separates_jones_twins():
    """8_9 / 4_1#4_1, 10_14 / 3_1#7_6, 10_48 / 5_2#5_2*, 10_22 / 10_35 share Jones only."""
    table = default_table()
    for name, twin in (("8_9", "4_1#4_1"), ("10_14", "3_1#7_6"), ("10_48", "5_2#5_2"),
                       ("10_22", "10_35"), ("10_35", "10_22")):
        r = identify(State.parse(pd_word(table.by_name[name].pd))).over
        assert r.name == name
        assert twin in {"#".join(n for n, _ in c) for c in r.ruled_out}, name


def test_knots_with_11_crossings_named_from_a_table_are_flagged():
    """Of KnotInfo's 552 knots with 11 crossings (none in the table), from their own
    diagrams, only 3 share both polynomials with a table knot or sum; their names say
    that the diagram has more crossings than the table (docs/identify.md)."""
    knotinfo = pytest.importorskip("database_knotinfo")
    named = {}
    n = 0
    for rec in knotinfo.link_list()[1:]:
        if rec["crossing_number"] != "11":
            continue
        n += 1
        r = identify(State.parse(pd_word(ast.literal_eval(rec["pd_notation"])))).over
        assert r.crossings == 11
        # no Jones match: nothing to check the Alexander polynomial against
        assert r.invariants == (("jones", "alexander") if r.candidates or r.ruled_out else ("jones",))
        if r.name is not None:
            named[rec["name"]] = r.name
            assert "with 11 crossings it could still be a knot outside the table" in r.describe()
    assert n == 552
    assert named == {"11a_176": "3_1#8_17", "11a_220": "4_1#7_5", "11n_37": "10_155"}


# -- knotc identify -------------------------------------------------------------

def run_cli(args: list[str], capsys, stdin: str | None = None, monkeypatch=None) -> tuple[int, str]:
    if stdin is not None:
        import io
        monkeypatch.setattr(sys, "stdin", io.StringIO(stdin))
    code = main(["identify", *args])
    return code, capsys.readouterr().out


def test_cli_json_shape(capsys):
    code, out = run_cli(["--json", OVERHAND], capsys)
    assert code == 0
    obj = json.loads(out)
    assert set(obj) == {"over", "under", "ends_same_face", "library"}
    assert {"name", "factors", "jones", "crossings"} <= set(obj["over"])
    assert obj["over"]["name"] == "3_1"
    assert obj["over"]["factors"] == [{"name": "3_1", "mirror": True}]
    assert obj["over"]["jones"] == "-t^-4 + t^-3 + t^-1" and obj["over"]["crossings"] == 3
    assert obj["over"]["invariants"] == ["jones", "alexander"]
    assert obj["over"]["alexander"] == "t^-1 - 1 + t" and obj["over"]["ruled_out"] == []
    assert obj["ends_same_face"] is True


def test_cli_reports_a_knot_outside_the_table_honestly(capsys):
    code, out = run_cli([K11N19], capsys)
    assert code == 0
    assert ("not in the table: its Jones polynomial equals 4_1's, but its Alexander polynomial "
            "differs; 11 crossings") in out
    code, out = run_cli(["--json", K11N19], capsys)
    obj = json.loads(out)["over"]
    assert obj["name"] is None and obj["candidates"] == []
    assert obj["ruled_out"] == [{"name": "4_1", "factors": [{"name": "4_1", "mirror": False}]}]
    assert obj["invariants"] == ["jones", "alexander"]
    assert obj["alexander"] == "-t^-3 + 2t^-2 - 1 + 2t^2 - t^3"


def test_cli_batch_with_stdin_and_a_bad_word(capsys, monkeypatch):
    code, out = run_cli(["--json", GRANNY, "-"], capsys,
                        stdin=f"{SQUARE}\n# comment\nE_l - C1u+ - E_r\n{END_IN_LOOP}\n",
                        monkeypatch=monkeypatch)
    assert code == 1
    lines = [json.loads(x) for x in out.splitlines()]
    assert len(lines) == 4
    assert [x["over"]["name"] if x["over"] else None for x in lines] == ["3_1#3_1", "3_1#3_1", None, "0_1"]
    assert lines[2]["errors"][0]["code"] == "S003" and lines[2]["over"] is None
    assert lines[3]["under"]["name"] == "3_1" and lines[3]["ends_same_face"] is False


def test_cli_text_output_and_diagnostics(capsys):
    code = main(["identify", SQUARE, "E_l - C1x - E_r"])
    cap = capsys.readouterr()
    assert code == 1
    assert "3_1#3_1*" in cap.out and "6 crossings" in cap.out
    assert "error[S001]" in cap.err and "Traceback" not in cap.err


def test_cli_output_does_not_depend_on_hash_seed():
    outs = set()
    for seed in ("0", "1", "12345"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        res = subprocess.run([sys.executable, "-m", "knotlang", "identify", "--json", GRANNY, SLIPKNOT,
                              END_IN_LOOP], capture_output=True, text=True, env=env, check=True)
        outs.add(res.stdout)
    assert len(outs) == 1
