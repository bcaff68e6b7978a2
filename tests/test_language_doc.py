"""The examples in docs/language.md are recipes that check: a reader copies them."""

from __future__ import annotations

import re
from pathlib import Path

from knotlang.recipe import check_text

DOC = (Path(__file__).resolve().parent.parent / "docs" / "language.md").read_text(encoding="utf-8")
BLOCKS = re.findall(r"```\n(.*?)```", DOC, flags=re.S)


def _block(starting: str) -> list[str]:
    (b,) = [b for b in BLOCKS if b.startswith(starting)]
    return [ln for ln in b.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]


def _codes(text: str, lint: bool = True) -> list[str]:
    return [d.code for d in check_text(text, "<doc>", lint=lint).diagnostics]


def test_the_overhand_example_is_lint_clean():
    (b,) = [b for b in BLOCKS if b.startswith("# The overhand knot")]
    assert _codes(b) == []


def test_the_parameter_examples_check():
    lines = _block("loop r at 0.4")
    overhand = "\n".join(ln.split("#")[0] for ln in lines[:3])
    rep = check_text(f"knot k {{\n  fix r.E_l clamp\n  steps {{\n{overhand}\n  }}\n  closure 3_1\n  tighten auto\n}}\n",
                     "<doc>", lint=True)
    assert rep.ok and rep.diagnostics == [], [d.code for d in rep.diagnostics]
    bight = lines[3].split("#")[0]
    slip = (Path(__file__).resolve().parent.parent / "recipes" / "slipknot.knot").read_text(encoding="utf-8")
    assert bight.strip() in slip


def test_the_claim_examples_check():
    closure, auto, pull = (ln.split("#")[0].strip() for ln in _block("closure 0_1 under"))
    two_steps = "loop r sign - first over as A\n    move r.E_r over A.over -> A as B"
    assert _codes(f"knot k {{\n  fix r.E_l clamp\n  steps {{\n    {two_steps}\n  }}\n  {closure}\n}}\n", lint=False) == []
    assert auto == "tighten auto"
    slip = (Path(__file__).resolve().parent.parent / "recipes" / "slipknot.knot").read_text(encoding="utf-8")
    assert pull in slip


def test_a_state_runs_to_the_end_of_its_line():
    """As the doc says: on one line, the rest of the line is read as part of the state."""
    assert not check_text("knot k { start E_l - E_r steps { loop r } }\n").ok
    assert check_text("knot k {\n  start E_l - E_r\n  steps { loop r sign - first over }\n}\n").ok
