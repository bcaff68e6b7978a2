"""Learning from demonstrations made of the IR's own rope shapes (tools/make_demo.py --from-ir).

A stop-motion demonstration holds the compiled rope at rest before the first move and after
each move. Its geometry is the kinematic rope model's, so what `knotc learn` measures on it
can be checked against what the IR says it did: the states, the clamped end, and KPO's
object-level parameters of every step. Where the learned recipe compiles, its IR goes
through the demonstration's states (the round trip of issue 10).
"""

from __future__ import annotations

import sys
from functools import lru_cache
from pathlib import Path

import pytest

from knotlang.ir.lower import lower
from knotlang.learn import learn, read_demo, write_demo
from knotlang.recipe import check_text

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import make_demo  # noqa: E402

D = 0.006
#: the learned recipes whose IR the geometry realizes today (a regression guard: only grows)
ROUND_TRIP = ("overhand", "figure-eight", "double-overhand", "slipknot")


@lru_cache(maxsize=None)
def _learned(knot: str, backend: str | None = None):
    demo = make_demo.stop_motion(knot, backend=backend, noise=0.0005, seed=3)
    frames = read_demo("demo.npy", write_demo(demo.frames, "npy", D))
    got = learn(frames, diameter=D)
    from knotlang.backends.base import get_backend
    from knotlang.backends.compile import recipe_ir

    ir, _ = recipe_ir(ROOT / "recipes" / f"{knot}.knot", backend=get_backend(backend) if backend else None)
    return demo, got, ir


@pytest.mark.parametrize("knot", ["overhand", "figure-eight", "double-overhand", "slipknot"])
def test_learner_recovers_states_clamp_and_the_ir_s_parameters(knot):
    demo, got, ir = _learned(knot)
    moves = [s for s in ir.steps if s.kind == "move"]
    assert [st.move.result.text for st in got.steps] == [s.state_after for s in moves]
    assert got.fixed == ("E_l",)  # every shipped one-rope recipe clamps E_l; the IR never moves it
    for st, s in zip(got.steps, moves):
        p, ol = st.params, s.object_level
        if s.move.op == "CO_I":
            assert abs(p["position"] - ol.position) <= 0.02 and abs(p["size"] - ol.length) <= 0.02
        elif s.move.op == "CO_IV" and s.action.part == "end":
            assert abs(p["position"] - ol.position) <= 0.05  # the realizer steers within 0.05 of `at`
            assert abs(p["length"] - ol.length) <= 0.025  # 2 cm of a 0.8 m rope: tangents and noise
            # the IR's argument is counter-clockwise in [0, 360); the language's angle is unsigned
            assert abs(p["argument"] - min(ol.argument, 360.0 - ol.argument)) <= 12.0


@pytest.mark.parametrize("knot", ROUND_TRIP)
def test_learned_recipe_compiles_and_replays_its_demonstration(knot):
    demo, got, _ = _learned(knot)
    text = got.text
    rep = check_text(text, f"{knot}.knot")
    assert rep.ok, [d.message for d in rep.diagnostics]
    doc = lower(rep.recipes[0], f"{knot}.knot", text)
    replayed = [s.state_after for s in doc.steps if s.kind == "move"]
    assert replayed == [str(s) for s in demo.distinct_states()[1:]]
