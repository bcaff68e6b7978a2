"""Every shipped recipe: IR whose geometry is verified, or a refusal located on its step."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from knotlang.ir.lower import LoweringError, Options, lower
from knotlang.ir.schema import to_data
from knotlang.ir.validate import validate
from knotlang.recipe import check_text
from knotlang.topology.projection import project

ROOT = Path(__file__).resolve().parents[1]
RECIPES = sorted((ROOT / "recipes").glob("*.knot"))
#: recipes whose every step the geometry realizes today (a regression guard: only grows)
MUST_COMPILE = {"overhand", "double-overhand", "figure-eight", "slipknot", "half-hitch", "granny", "square",
                "stevedore", "square-two-ropes", "clove-hitch", "cow-hitch"}


@pytest.mark.parametrize("path", RECIPES, ids=[p.stem for p in RECIPES])
def test_recipe_compiles_or_refuses_a_step(path):
    text = path.read_text(encoding="utf-8")
    rep = check_text(text, path.name)
    if not rep.ok:
        pytest.skip("the recipe itself does not check (the recipe layer's tests cover it)")
    # a recipe not yet realized is only checked for a located refusal: a smaller search will do
    opts = Options() if path.stem in MUST_COMPILE else Options(drags=250)
    for checked in rep.recipes:
        try:
            doc = lower(checked, path.name, text, opts)
        except LoweringError as e:
            assert path.stem not in MUST_COMPILE, [d.message for d in e.diagnostics]
            lines = text.splitlines()
            for d in e.diagnostics:
                assert d.code.startswith("I1")
                step_lines = {st.step.span.line for st in checked.steps if st.step is not None}
                assert d.line in step_lines or d.line == checked.recipe.span.line, (d.line, d.message)
                assert 1 <= d.column <= len(lines[d.line - 1]) + 1
            continue
        data = to_data(doc)
        assert validate(data, deep=True) == []
        moves = [s for s in doc.steps if s.kind == "move"]
        assert len(moves) == len(checked.steps)
        for st in moves:
            # what the rope model left projects to the planned state, K-data included
            polys = [c.points for c in st.kdata_after.components]
            kinds = ["rope" if c.kind == "rope" else "object" for c in checked.components]
            seen = project(polys, kinds, [c.name for c in checked.components])
            assert seen.text == st.state_after or seen == checked.steps[st.index - 1].after
            # rope is laid out, not bunched: it keeps its length, but where the IR says a step left
            # some piled (a later carry lays it out)
            for comp, part in zip(st.kdata_after.components, checked.components):
                if part.kind == "rope":
                    laid = float(np.linalg.norm(np.diff(np.asarray(comp.points, dtype=float), axis=0), axis=1).sum())
                    said = [n.split()[3] for n in doc.notes if n.startswith(f"step {st.index} draws ")
                            and n.split()[7] == comp.name]
                    short = float(said[0]) if said else 0.0
                    assert laid >= 0.99 * comp.length - short, (st.index, laid, comp.length, short)
            assert st.path.clearance >= st.path.lift_height - 1e-9
            ol = st.object_level
            assert ol.direction in ("over", "under")
            if st.move.op == "CO_IV":
                assert ol.terminal in ("start_terminal", "end_terminal") and 0 <= ol.position <= 1
                assert 0 < ol.length < 1
