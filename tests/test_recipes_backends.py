"""Every shipped recipe for every backend: a verified program, or a refusal a robot engineer can
act on (located on the recipe step, saying why). The table of what compiles only grows."""

from __future__ import annotations

from pathlib import Path

import pytest

from knotlang.backends.base import BackendRefusal, available, get_backend
from knotlang.backends.compile import compile_ir
from knotlang.ir.lower import LoweringError, Options, lower
from knotlang.recipe import check_text

ROOT = Path(__file__).resolve().parents[1]
RECIPES = sorted((ROOT / "recipes").glob("*.knot"))
BACKENDS = ("scara", "dual-arm", "hand")
#: (recipe, backend) pairs that compile and verify today (a regression guard)
COMPILES = {("overhand", "scara"), ("overhand", "dual-arm"), ("overhand", "hand"), ("figure-eight", "hand"),
            ("half-hitch", "hand"), ("granny", "hand"), ("square", "hand"), ("stevedore", "hand"),
            ("double-overhand", "hand"), ("square-two-ropes", "hand"), ("clove-hitch", "hand"),
            ("cow-hitch", "hand")}


_LOWERED: dict = {}


def _lower(path: Path, checked, text: str, opts: Options):
    """The IR (or the LoweringError) once per recipe and lowering options: SCARA and dual-arm
    share their front skills, so they share the IR too."""
    key = (path.stem, opts)
    if key not in _LOWERED:
        try:
            _LOWERED[key] = lower(checked, path.name, text, opts)
        except LoweringError as e:
            _LOWERED[key] = e
    return _LOWERED[key]


def test_the_shipped_backends_are_the_ones_tested():
    assert set(BACKENDS) <= set(available())


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("path", RECIPES, ids=[p.stem for p in RECIPES])
def test_recipe_compiles_or_is_refused_with_its_reason(path, backend):
    text = path.read_text(encoding="utf-8")
    rep = check_text(text, path.name)
    assert rep.ok, [d.message for d in rep.diagnostics]
    (checked,) = rep.recipes
    be = get_backend(backend)
    must = (path.stem, backend) in COMPILES
    # the IR as this robot does the steps; a recipe not compiled today gets a smaller search
    opts = Options(front=be.front_skills) if must else Options(front=be.front_skills, drags=250)
    step_lines = {st.step.span.line for st in checked.steps if st.step is not None}
    doc = _lower(path, checked, text, opts)
    if isinstance(doc, LoweringError):
        e = doc
        assert not must, [d.message for d in e.diagnostics]
        (d,) = e.diagnostics
        assert d.code in ("I100", "I101") and d.line in step_lines
        assert d.message.startswith("step ") and "cannot be done" in d.message or d.code == "I101"
        assert d.hint
        return
    try:
        result = compile_ir(doc, be)
    except BackendRefusal as e:
        assert not must, [d.message for d in e.diagnostics]
        d = e.diagnostics[0]
        assert d.code in ("B010", "B011") and d.message.startswith("step ")
        assert d.line in step_lines or d.line == checked.recipe.span.line
        return
    assert result.report.ok
    assert must, f"{path.stem} now compiles for {backend}: add it to COMPILES"


def test_a_robot_above_the_table_says_it_cannot_pass_an_end_under_a_rod():
    # the half hitch starts with the end under the rod: the refusal names the rod as what the
    # gripper cannot pass under (not a strand that might be laid over the end instead)
    path = ROOT / "recipes" / "half-hitch.knot"
    text = path.read_text(encoding="utf-8")
    (checked,) = check_text(text, path.name).recipes
    with pytest.raises(LoweringError) as e:
        lower(checked, path.name, text, Options(front=get_backend("scara").front_skills))
    (d,) = e.value.diagnostics
    assert d.code == "I100" and d.message.startswith("step 1 ")
    assert "under `rod`, a rigid object" in d.message and "bight" not in d.message
