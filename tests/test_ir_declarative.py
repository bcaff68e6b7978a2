"""Declarative recipes (a goal, no steps) in the IR: the planner's plans are tried in turn,
and planned steps obey the robot's front-only rule like written ones."""

from __future__ import annotations

from functools import lru_cache

import pytest

from knotlang.ir.lower import LoweringError, Options, lower
from knotlang.recipe import check_text
from knotlang.recipe.ast import SKILLS

SLIPKNOT = """knot slip "Slipknot from its goal" {{
  rope r length {length} m diameter 6 mm
  fix r.E_l clamp
  goal E_l - C1l- - C2u- - C3u+ - C4l+ - C5u+ - C3l+ - C2l- - C1u- - C4u+ - C5l+ - E_r
  closure 0_1
  tighten auto
}}
"""


@lru_cache(maxsize=None)
def _checked(length: float):
    text = SLIPKNOT.format(length=length)
    rep = check_text(text, "slip.knot")
    assert rep.ok, [d.message for d in rep.diagnostics]
    return rep.recipes[0], text


def test_the_planner_gives_ranked_alternatives():
    checked, _ = _checked(1.2)
    assert checked.planned and checked.alternatives
    for alt in checked.alternatives:
        assert alt[0].before == checked.start and alt[-1].after == checked.goal


def test_a_later_plan_compiles_when_the_first_does_not_work_out_on_the_rope():
    checked, text = _checked(1.2)
    first = [st.move.op for st in checked.steps]
    doc = lower(checked, "slip.knot", text)
    moves = [s for s in doc.steps if s.kind == "move"]
    assert [s.move.op for s in moves] != first  # the first plan's loop step leaves no room
    assert moves[0].state_before == checked.start.text
    assert moves[-1].state_after == checked.goal.text


def test_planned_steps_are_done_from_the_front_when_the_robot_asks():
    checked, text = _checked(1.2)
    try:
        doc = lower(checked, "slip.knot", text, Options(front=frozenset(SKILLS)))
    except LoweringError as e:  # refusing is right too; carrying a part under is not
        (d,) = e.diagnostics
        assert d.code == "I100" and "plans" in d.message
        return
    for s in doc.steps:
        if s.kind == "move":
            assert s.action.level == "over", s.move.text


def test_failure_names_how_many_plans_were_tried():
    checked, text = _checked(0.8)
    with pytest.raises(LoweringError) as e:
        lower(checked, "slip.knot", text)
    (d,) = e.value.diagnostics
    assert d.code == "I100" and f"{1 + len(checked.alternatives)} plans" in d.message


def test_a_rope_too_long_for_the_model_is_refused_not_a_memory_error():
    from knotlang.ir.lower import MAX_POINTS

    text = ('knot t "t" {\n  rope r length 1000000 m diameter 6 mm\n  steps {\n'
            '    loop r sign - first over as A\n  }\n}\n')
    rep = check_text(text, "t.knot")
    assert rep.ok
    with pytest.raises(LoweringError) as e:
        lower(rep.recipes[0], "t.knot", text)
    (d,) = e.value.diagnostics
    assert d.code == "I104" and f"{MAX_POINTS:,}" in d.message


def test_the_search_is_bounded_and_says_so(monkeypatch):
    """Every plan and start layout share one drag budget (RECIPE_DRAGS x Options.drags)."""
    import knotlang.ir.lower as L

    checked, text = _checked(0.8)
    seen = []
    with pytest.raises(LoweringError):
        lower(checked, "slip.knot", text, Options(drags=20), progress=seen.append)
    assert seen and all("drags left" in m for m in seen)
    lefts = [int(m.split(", ")[-1].split()[0]) for m in seen]
    assert min(lefts) >= 0 and max(lefts) <= 20
    assert L.RECIPE_DRAGS * 20 >= 20
