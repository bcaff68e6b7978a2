"""A strand laid across a segment (CO_II): the step's `at` and `length` reach the IR or the step
is refused saying where the ways to do it lie.

`at` is where the first new crossing lies along the crossed segment, `length` the moved rope
between the two new crossings (a fraction of the rope, or in metres); the IR's object_level
reports both the same way. Not every carry that makes the crossings is steered by them (the end
carried across and back is not), so the realizer measures them on the result: within 0.1 of
`at` and 25 % (or 0.03 of the rope) of `length`, as for a loop (docs/language.md). Until
session 14 the slipknot's first step gave the same IR whatever `at` or `length` it asked.
"""

from __future__ import annotations

import pytest

from knotlang.ir.lower import LoweringError, Options, lower
from knotlang.recipe import check_text

ROPE = 1.2
RECIPE = """knot t "t" {{
  rope r length 1.2 m diameter 6 mm
  fix r.E_l clamp
  steps {{
    move r under r sign - order same {params} as A, B
  }}
}}
"""


def _lower(params: str):
    text = RECIPE.format(params=params)
    rep = check_text(text, "t.knot")
    assert rep.ok, [d.message for d in rep.diagnostics]
    return lower(rep.recipes[0], "t.knot", text, Options())


def _laid(params: str):
    (step,) = [s for s in _lower(params).steps if s.kind == "move"]
    assert step.move.op == "CO_II"
    return step.object_level


@pytest.mark.parametrize("at", [0.2, 0.3, 0.4])
def test_the_first_crossing_lies_where_asked(at):
    assert abs(_laid(f"at {at}").position - at) <= 0.1


@pytest.mark.parametrize("length, metres", [("0.15", 0.15 * ROPE), ("0.12 m", 0.12), ("0.08", 0.08 * ROPE)])
def test_the_strand_holds_the_rope_asked_between_its_crossings(length, metres):
    got = _laid(f"length {length}").length * ROPE
    assert abs(got - metres) <= max(0.25 * metres, 0.03 * ROPE)


def test_asking_for_a_place_no_way_reaches_is_refused_with_where_they_lie():
    with pytest.raises(LoweringError) as e:
        _lower("at 0.7")
    (d,) = e.value.diagnostics
    assert d.code == "I100" and d.line == 5  # the step's line
    assert "step 1 (CO_II)" in d.message
    assert "lie elsewhere" in d.message and "of the segment" in d.message
    assert "`at`" in d.hint and "leave it to the compiler" in d.hint
