"""A loop step's `at` and `size` reach the IR: the realized kink is where and as big as asked.

`at` is the middle of the rope between the new crossing's two visits (a fraction of the
segment the kink is made in), `size` that rope's length over the rope's; the IR's
object_level reports both the same way (docs/language.md, docs/ir.md), which is also what
`knotc learn` measures on a demonstration.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang.ir.lower import LoweringError, Options, lower
from knotlang.recipe import check_text

RECIPE = """knot t "t" {{
  rope r length 0.8 m diameter 6 mm
  fix r.E_l clamp
  steps {{
    loop r {params} sign - first over as A
  }}
}}
"""


def _loop(params: str, front: bool = False):
    text = RECIPE.format(params=params)
    rep = check_text(text, "t.knot")
    assert rep.ok, [d.message for d in rep.diagnostics]
    opts = Options(front=frozenset({"loop production"})) if front else Options()
    doc = lower(rep.recipes[0], "t.knot", text, opts)
    (step,) = [s for s in doc.steps if s.kind == "move"]
    return step.object_level


@settings(max_examples=12, deadline=None)
@given(at=st.sampled_from([0.4, 0.5, 0.6]), size=st.sampled_from([0.2, 0.3, 0.45, 0.55]))
def test_loop_lies_where_and_is_as_big_as_asked(at, size):
    ol = _loop(f"at {at} size {size}")
    assert abs(ol.position - at) <= 0.05
    assert abs(ol.length - size) <= max(0.25 * size, 0.03)


@pytest.mark.parametrize("front", [False, True])
@pytest.mark.parametrize("at", [0.3, 0.45, 0.6, 0.7])
def test_loop_asked_only_where_is_centred_there(at, front):
    """`at` alone: the kink's middle lands within 3 % of the segment of it (a swung kink's
    middle lies past the point held, which the realizer allows for; it used to land 5-7 %
    past `at`, and a learned recipe then laid its loop further along than its demonstration)."""
    assert abs(_loop(f"at {at}", front=front).position - at) <= 0.03


@pytest.mark.parametrize("size", [0.2, 0.45])
def test_front_loop_honours_size_too(size):
    ol = _loop(f"at 0.5 size {size}", front=True)
    assert abs(ol.length - size) <= max(0.25 * size, 0.03)


def test_size_changes_the_loop():
    small, big = _loop("size 0.2"), _loop("size 0.55")
    assert big.length > small.length + 0.2


def test_loop_too_big_for_the_rope_is_refused_with_the_reason():
    with pytest.raises(LoweringError) as e:
        _loop("at 0.5 size 0.95")
    (d,) = e.value.diagnostics
    assert d.code == "I100" and "`size`" in d.message and d.line == 5


@pytest.mark.parametrize("front", [False, True])
def test_a_loop_without_a_size_leaves_room_to_pass_an_end_through(front):
    """Without `size`, the layouts kept score the loop's opening (Quality.loop, LOOP_ROOM):
    of the kinks the rope allows, a loop with rope enough for an end to pass is kept
    before a tighter one that only leaves a longer tail (the moves to come thread it)."""
    from knotlang.ir.realize import LOOP_ROOM

    ol = _loop("at 0.5", front)
    assert ol.length * 0.8 >= 0.8 * LOOP_ROOM  # within the kink families' rope steps


def test_quality_measures_the_loop_as_the_language_does():
    """Quality.loop is the rope between the kink's two visits: what `size` means."""
    from knotlang.ir.layout import Layout
    from knotlang.ir.realize import loop_place, quality, realize
    from knotlang.ir.rope_model import straight

    text = RECIPE.format(params="at 0.5")
    ck = check_text(text, "t.knot").recipes[0]
    lay = Layout(straight(["r"], ["rope"], [0.8], [0.006], 0.004))
    move = ck.steps[0].move
    got = realize(lay, move, ck.steps[0].step, frozenset({(0, "E_l")}))
    _, size = loop_place(lay, got.after, move)
    assert quality(got.after).loop == pytest.approx(size * 0.8, abs=1e-9)
    assert quality(lay).loop == float("inf")  # no loop: nothing to pass through yet
