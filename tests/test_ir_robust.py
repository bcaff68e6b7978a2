"""The IR's outcome does not hang on rounding: a start layout moved by a nanometre gives the
same result (compiled, or refused at the same step). Session 9 found two knife edges this way:
a crossing on a vertex of the strand it lies on (restack matched per edge: the clove hitch
compiled on one CPU and not another) and a path sample lying exactly on the segment it crosses
(the cheap chord test counted the chord to it as a hit or not by rounding: the overhand was
refused under a 1e-9 m jitter). Session 10 found a third: on the straight start layout a grasp
point lies exactly as far from the pin behind it as the rope between them, and the cheap reach
test refused the slipknot's first carry (one jittered start in three) when rounding put it
2e-10 m farther. Admitting those carries everywhere sent the double overhand's search down a
dead end (a loop too small for the second pass) until alternatives that leave the same rope
between crossings counted as one. ``benchmarks/bench_ir_robust.py`` runs this for every recipe."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from knotlang.ir import lower as lowering
from knotlang.recipe import check_text

ROOT = Path(__file__).resolve().parents[1]


def jittered(straight, noise: float, seed: int):
    """``straight`` (the lowering's start-layout builder) with every rope point moved by a seeded
    uniform jitter of at most ``noise`` (m); rigid objects stay put. The benchmark uses it too."""
    rng = np.random.default_rng(seed)

    def build(*a, **k):
        shape = straight(*a, **k)
        return replace(shape, xy=tuple(p + rng.uniform(-noise, noise, p.shape) if kind == "rope" else p
                                       for p, kind in zip(shape.xy, shape.kinds)))
    return build


def _outcome(name: str, monkeypatch, seed: int | None, noise: float = 1e-9) -> str:
    path = ROOT / "recipes" / f"{name}.knot"
    text = path.read_text(encoding="utf-8")
    (checked,) = check_text(text, path.name).recipes
    if seed is not None:
        monkeypatch.setattr(lowering, "straight", jittered(lowering.straight, noise, seed))
    try:
        lowering.lower(checked, path.name, text, lowering.Options())
        return "compiled"
    except lowering.LoweringError as e:
        return f"refused at line {e.diagnostics[0].line}"
    finally:
        monkeypatch.undo()


@pytest.mark.parametrize("name", ["overhand", "figure-eight", "slipknot", "double-overhand"])
def test_a_nanometre_jitter_of_the_start_does_not_change_the_outcome(name, monkeypatch):
    base = _outcome(name, monkeypatch, None)
    assert base == "compiled"
    assert [_outcome(name, monkeypatch, seed) for seed in (1, 2, 3)] == [base] * 3
