"""`knotc fmt`: the canonical layout is idempotent, keeps every comment, and changes no meaning.

Checked on every shipped recipe and fixture, and on hypothesis-built recipes that use every
construct of the grammar (random metadata, components, fixes, claims, comments in random places,
random layout) with steps written by ``emit.step_text`` from random moves of
``State.moves(crossing=True)``.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knotlang import Component, State
from knotlang.recipe import check_text, decode, parse
from knotlang.recipe.emit import step_text
from knotlang.recipe.fmt import format_file

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = Path(__file__).resolve().parent / "fixtures" / "diagnostics"
RECIPES = sorted((ROOT / "recipes").glob("*.knot"))


def fmt(text: str) -> str:
    f, diags = parse(text)
    assert f is not None and not [d for d in diags if d.severity == "error"], diags
    return format_file(f)


def meaning(text: str) -> list:
    """Everything a recipe says, as plain values: the tree without positions, and the replay."""
    rep = check_text(text, claims=False)
    out = []
    for c in rep.recipes:
        r = c.recipe
        comps = [(x.kind, x.name, _q(x.length), _q(x.diameter), x.material, _q(x.stiffness),
                  x.at and tuple(_q(a) for a in x.at), _q(x.angle)) for x in r.components]
        steps = None if r.steps is None else [
            (s.keyword, s.kind, _seg(s.segment), s.level, _seg(s.target), tuple(p.text() for p in s.crossings),
             s.at, s.sign, s.first, s.size, s.grasp, _q(s.angle), _q(s.length), tuple(p.name for p in s.labels),
             s.expect and s.expect.text) for s in r.steps]
        out.append({
            "name": r.name, "title": r.title, "aliases": r.aliases, "abok": r.abok, "tags": r.tags,
            "notes": r.notes, "sources": r.sources, "components": comps,
            "fixes": [(f.point.text(), f.how, _q(f.amount)) for f in r.fixes], "hands": r.hands,
            "approach": r.approach, "start": r.start and r.start.text, "goal": r.goal and r.goal.text,
            "closure": r.closure and (r.closure.over, r.closure.under),
            "tighten": r.tighten and (r.tighten.auto, [_seg(x) for x in r.tighten.pull],
                                      [_seg(x) for x in r.tighten.hold]),
            "steps": steps, "items": [k for k, _, _ in r.items],
            "final": c.final and c.final.text, "moves": [(s.move.op, s.move.crossings, s.after.text) for s in c.steps],
            "ok": c.ok,
        })
    return out


def _q(q):
    return None if q is None else (q.value, q.unit)


def _seg(ref):
    return None if ref is None else ref.text()


def comment_texts(text: str) -> Counter:
    f, _ = parse(text)
    return Counter(t for _, _, t in f.comments)


def strip_comment(line: str) -> str:
    """The line without its comment (a `#` outside strings, after a space or at the start)."""
    in_str = esc = False
    for i, ch in enumerate(line):
        if in_str:
            esc, in_str = (False, in_str) if esc else (ch == "\\", ch != '"')
        elif ch == '"':
            in_str = True
        elif ch == "#" and (i == 0 or line[i - 1] in " \t"):
            return line[:i]
    return line


def assert_canonical_layout(out: str) -> None:
    """No trailing blanks, one final newline, two spaces per block level."""
    assert out == "" or out.endswith("\n") and not out.endswith("\n\n")
    depth = 0
    for line in out.split("\n")[:-1]:
        assert line == line.rstrip(), repr(line)
        assert "\t" not in line[: len(line) - len(line.lstrip())]
        if line.lstrip().startswith("}"):
            depth -= 1
        if line.strip() and not line.lstrip().startswith("#"):
            assert line.startswith("  " * depth) and not line.startswith("  " * depth + " "), (depth, line)
        if strip_comment(line).rstrip().endswith("{"):
            depth += 1
    assert depth == 0


# -- shipped recipes and fixtures ----------------------------------------------------

def parseable_files() -> list[Path]:
    """The files `knotc fmt` formats: decodable, and no parse-level error (K001-K003)."""
    out = []
    for p in RECIPES + sorted(FIXTURES.glob("*.knot")):
        text, _ = decode(p.read_bytes())
        if text is None:
            continue
        f, diags = parse(text)
        if f is not None and not any(d.severity == "error" for d in diags):
            out.append(p)
    return out


FILES = parseable_files()


def test_enough_files_to_format():
    assert len(RECIPES) >= 3 and len(FILES) >= 50


@pytest.mark.parametrize("path", RECIPES, ids=lambda p: p.name)
def test_shipped_recipes_are_already_canonical(path):
    text = path.read_text(encoding="utf-8")
    assert fmt(text) == text


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_fmt_is_idempotent_and_keeps_meaning_and_comments(path):
    text, _ = decode(path.read_bytes())
    out = fmt(text)
    assert fmt(out) == out
    assert meaning(out) == meaning(text)
    assert comment_texts(out) == comment_texts(text)
    assert_canonical_layout(out)


@pytest.mark.parametrize("path", RECIPES, ids=lambda p: p.name)
def test_a_squashed_recipe_formats_back_to_the_shipped_one(path):
    """Put every item on one line, comments dropped: fmt restores the layout of the rest."""
    text = path.read_text(encoding="utf-8")
    code = [ln.split(" #")[0].strip() for ln in text.splitlines() if ln.strip() and not ln.strip().startswith("#")]
    squashed = ""
    for ln in code:  # states run to the end of their line; everything else may share one
        squashed += ln + ("\n" if ln.split(" ")[0] in ("goal", "start", "expect") else " ")
    out = fmt(squashed)
    want = "\n".join(ln.split("  #")[0].rstrip() for ln in text.splitlines() if not ln.strip().startswith("#"))
    assert [ln for ln in out.splitlines() if ln] == [ln for ln in want.splitlines() if ln]
    assert meaning(out) == meaning(text)


# -- hypothesis-built recipes -----------------------------------------------------

LINE_BREAKS = "\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"
NOT_TEXT = "\x00"  # a NUL makes the file binary (K001)
plain = st.characters(blacklist_categories=("Cs",), blacklist_characters=LINE_BREAKS + NOT_TEXT)
free_text = st.text(plain, max_size=12)
names = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,6}", fullmatch=True).filter(
    lambda s: s not in KEYWORDS and s not in ("r", "p"))
KEYWORDS = {"knot", "title", "aliases", "abok", "tags", "note", "source", "rope", "rod", "ring", "post", "fix",
            "hands", "approach", "start", "steps", "goal", "closure", "tighten", "expect", "as", "loop", "move",
            "permute", "arrange", "pull", "out", "kink", "apart", "at", "sign", "first", "size", "grasp",
            "angle", "length", "diameter", "material", "stiffness", "over", "under", "hold", "auto", "clamp",
            "weight", "front", "rear", "any", "parallel", "orthogonal", "CO_I", "CO_II", "CO_IV", "AO_III",
            "UO_I", "UO_II", "UO_IV"}
numbers = st.one_of(st.integers(1, 10**6).map(float),
                    st.floats(1e-6, 1e6, allow_nan=False, allow_infinity=False))
fractions = st.floats(0.0, 1.0, allow_nan=False)


def num(x: float) -> str:
    return str(int(x)) if x.is_integer() and abs(x) < 1e15 else repr(x)


def quoted(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def qty(draw, units) -> str:
    unit = draw(st.sampled_from(units))
    return num(draw(numbers)) + (f" {unit}" if unit else "")


@st.composite
def walk_steps(draw, comps) -> list[list[str]]:
    """Step lines (plus their expect lines) for a random sequence of legal moves."""
    state = State.unknot(comps)
    out, fresh = [], 0
    for k in draw(st.lists(st.integers(0, 10**6), max_size=6)):
        options = state.moves(crossing=state.n_crossings < 6, arrange=True)
        if not options:
            break
        m = options[k % len(options)]
        if m.op.startswith("CO"):
            labels = [f"L{fresh + i + 1}" for i in range(len(m.crossings))]
            fresh += len(labels)
            m = state.apply(m.raw, labels)
        text = step_text(m)
        extra = []
        if m.op == "CO_I":
            extra = draw(st.sampled_from([[], ["size", "0.25"], ["grasp", "orthogonal"], ["at", num(draw(fractions))]]))
        elif m.op in ("CO_II", "CO_IV"):
            extra = draw(st.sampled_from([[], ["angle", qty(draw, ["deg", "rad", None])],
                                          ["length", qty(draw, ["m", "cm", "mm", None])]]))
        head, _, labels_part = text.partition(" as ")
        tokens = head.split(" ") + extra + (["as", *labels_part.replace(",", " ,").split(" ")] if labels_part else [])
        group = [tokens]
        if m.op == "CO_II" or draw(st.booleans()):
            group.append(["expect", *str(m.result).split(" ")])
        out.append(group)
        state = m.result
    return out


@st.composite
def recipe_files(draw) -> tuple[str, list[str]]:
    """(source text, the comments put in it)."""
    comments: list[str] = []

    def comment() -> str:
        c = f"#c{len(comments)}:" + draw(free_text).rstrip()
        comments.append(c)
        return c

    n_knots = draw(st.integers(1, 3))
    knot_names = draw(st.lists(names, min_size=n_knots, max_size=n_knots, unique=True))
    knots = []
    for name in knot_names:
        items: list[list[str]] = []
        with_object = draw(st.booleans())
        comps = [Component("r")] + ([Component("p", "object")] if with_object else [])
        title_in_head = draw(st.booleans())
        head = ["knot", name] + ([quoted(draw(free_text))] if title_in_head else []) + ["{"]
        if not title_in_head and draw(st.booleans()):
            items.append(["title", quoted(draw(free_text))])
        if draw(st.booleans()):
            aliases = [quoted(a) for a in draw(st.lists(free_text, min_size=1, max_size=3))]
            items.append(["aliases", *[a + "," for a in aliases[:-1]], aliases[-1]])
        if draw(st.booleans()):
            items.append(["abok", ",".join(str(n) for n in draw(st.lists(st.integers(0, 4000), min_size=1, max_size=3)))])
        if draw(st.booleans()):
            tags = draw(st.lists(st.from_regex(r"[A-Za-z_][A-Za-z0-9_-]{0,8}", fullmatch=True).filter(
                lambda t: t not in KEYWORDS), min_size=1, max_size=3))
            items.append(["tags", ", ".join(tags)])
        for kw in draw(st.lists(st.sampled_from(["note", "source"]), max_size=2)):
            items.append([kw, quoted(draw(free_text))])
        rope = ["rope", "r"]
        for prop, units in draw(st.lists(st.sampled_from([("length", ("m", "cm", "mm")),  # a unit is required
                                                          ("diameter", ("mm", "cm")),
                                                          ("stiffness", (None, "N", "Nm2"))]),
                                         unique=True, max_size=3)):
            rope += [prop, qty(draw, units)]
        if draw(st.booleans()):
            rope += ["material", quoted(draw(free_text))]
        items.append(rope)
        if with_object:
            obj = [draw(st.sampled_from(["rod", "ring", "post"])), "p"]
            if draw(st.booleans()):
                obj += ["at", "(", qty(draw, ["m", None]), ",", qty(draw, ["cm", None]), ")"]
            if draw(st.booleans()):
                obj += ["angle", qty(draw, ["deg", "rad"])]
            items.append(obj)
        steps = draw(walk_steps(comps))
        # an end a step moves cannot be fixed (K052)
        moved = {g[0][1] for g in steps if len(g[0]) > 1 and g[0][0] in ("move", "permute", "CO_IV", "pull", "UO_IV")}
        free_ends = [e for e in ("r.E_l", "r.E_r") if e not in moved]
        for end in (draw(st.lists(st.sampled_from(free_ends), unique=True, max_size=2)) if free_ends else []):
            how = draw(st.sampled_from([[], ["clamp"], ["hold"], ["weight", qty(draw, ["g", "kg"])]]))
            items.append(["fix", end, *how])
        if draw(st.booleans()):
            items.append(["hands", str(draw(st.integers(1, 2)))])
        if draw(st.booleans()):
            items.append(["approach", draw(st.sampled_from(["front", "rear", "any"]))])
        items.append(["__steps__"])
        if draw(st.booleans()):
            items.append(["closure", draw(st.sampled_from(["0_1", "3_1", "4_1", "3_1#3_1*", "3_1 under 0_1"]))])
        if draw(st.booleans()):
            items.append(draw(st.sampled_from([["tighten", "auto"], ["tighten", "pull", "r.E_l,", "r.E_r"],
                                               ["tighten", "pull", "r.E_r", "hold", "r.E_l"]])))
        items = draw(st.permutations(items))
        knots.append((head, items, steps))

    # Items are not broken across lines here (test_comment_on_the_last_line_of_a_multiline_item_is_stable
    # covers that). Several items may share a line.
    sep = st.sampled_from([" ", " ", "  ", "\t"])

    def line(tokens: list[str], state: bool = False) -> str:
        """One item: tokens with random spacing (a state's words stay on one line), maybe a comment."""
        out = tokens[0]
        for t in tokens[1:]:
            out += (" " if state else draw(sep)) + t
        if draw(st.integers(0, 3)) == 0:
            out += draw(st.sampled_from([" ", "  ", "\t"])) + comment()
            return out + "\n"
        return out + ("\n" if state or draw(st.booleans()) else " ")

    text = ""
    for head, items, steps in knots:
        if draw(st.integers(0, 2)) == 0:
            text += comment() + "\n"
        text += line(head)
        for it in items:
            if draw(st.integers(0, 4)) == 0:
                text += draw(st.sampled_from(["", "  ", "\n"])) + comment() + "\n"
            if it == ["__steps__"]:
                text += line(["steps", "{"])
                for group in steps:
                    text += line(group[0])
                    if len(group) > 1:
                        text += line(group[1], state=True)
                    if draw(st.integers(0, 5)) == 0:
                        text += comment() + "\n"
                text += line(["}"])
            else:
                text += line(it, state=it[0] == "start")
        text += line(["}"]) + draw(st.sampled_from(["", "\n", "\n\n"]))
    if draw(st.booleans()):
        text += comment() + "\n"
    return text, comments


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(recipe_files())
def test_fmt_of_generated_recipes_is_idempotent_and_keeps_meaning_and_comments(generated):
    text, comments = generated
    f, diags = parse(text)
    assert f is not None and diags == [], (text, diags)
    before = meaning(text)
    assert all(r["ok"] for r in before), (text, check_text(text, claims=False).diagnostics)
    out = format_file(f)
    assert fmt(out) == out, (text, out)
    assert meaning(out) == before
    assert Counter(t for _, _, t in parse(out)[0].comments) == Counter(c.rstrip() for c in comments)
    for c in comments:
        assert out.count(c.rstrip()) >= 1
    assert_canonical_layout(out)


# -- bugs found while writing these tests ---------------------------------------------

def test_comment_glued_to_a_token_is_kept():
    text = "knot k {\n  abok 514# one\n  steps {\n    loop r sign - first over# two\n  }\n  closure 0_1#three\n}\n"
    out = fmt(text)
    for c in ("# one", "# two", "#three"):
        assert c in out


def test_string_with_escaped_newline_formats_to_a_parseable_file():
    text = 'knot k {\n  note "two\\nlines"\n  steps { loop r sign - first over }\n}\n'
    out = format_file(parse(text)[0])
    assert meaning(out) == meaning(text)


@pytest.mark.parametrize("sep", ["\u2028", "\x0c", "\x1c", "\r"])
def test_comment_with_a_unicode_line_separator_is_kept_whole(sep):
    text = f"knot k {{\n  # one{sep}two\n  steps {{ loop r sign - first over }}\n  # three\n}}\n"
    out = fmt(text)
    assert f"# one{sep}two" in out and "\n  # three\n}" in out


@pytest.mark.parametrize("text", [
    "knot k {\n  steps {\n    loop r\n      sign - first over  # c\n  }\n}\n",
    "knot k {\n  steps { loop r sign - first over }\n  closure\n    0_1 }  # c\n",
])
def test_comment_on_the_last_line_of_a_multiline_item_is_stable(text):
    once = fmt(text)
    assert fmt(once) == once


@pytest.mark.parametrize("text, line", [
    ("knot k {\n  steps { loop r sign - first over as A  # knotc: allow K106\n  }\n}\n",
     "    loop r sign - first over as A  # knotc: allow K106"),
    ("knot k { abok 514  # the ABOK number\n  steps { loop r sign - first over }\n}\n", "  abok 514  # the ABOK number"),
])
def test_comment_trails_the_last_item_of_its_line(text, line):
    """A trailing comment belongs to what ends its line, not to the block opened earlier on it:
    a `# knotc: allow` comment moved onto another line would stop silencing its lint."""
    out = fmt(text)
    assert line in out.splitlines(), out
    assert fmt(out) == out
    lint = [d.code for d in check_text(text, lint=True).diagnostics]
    assert [d.code for d in check_text(out, lint=True).diagnostics] == lint
