"""`knotc learn`: synthetic demonstrations of the shipped knots in, checked recipes out.

The demonstrations are follow-the-leader motions (tools/make_demo.py): a straight rope
whose end is dragged along the drawn knot, lifted over the strands it crosses, frame by
frame, with Gaussian noise on every point. Their noise-free states are the ground truth.
"""

from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang.cli import COMMANDS, main
from knotlang.learn import explain, learn, read_demo, write_demo
from knotlang.recipe import check_text

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import make_demo  # noqa: E402

D = 0.006
KNOTS = ("overhand", "figure-eight", "slipknot")


@functools.lru_cache(maxsize=None)
def clean(knot: str) -> make_demo.Demonstration:
    return make_demo.demo(knot, noise=0.0, diameter=D)


def noisy(knot: str, sigma: float, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [f + rng.normal(0.0, sigma, f.shape) for f in clean(knot).clean]


@functools.lru_cache(maxsize=None)
def goal(knot: str):
    rep = check_text((ROOT / "recipes" / f"{knot}.knot").read_text(), knot)
    return rep.recipes[0].goal


def replay(text: str):
    """States of a recipe's replay: start, then after every step (it must check clean)."""
    rep = check_text(text, "<learned>")
    assert rep.ok, [d.message for d in rep.diagnostics]
    c = rep.recipes[0]
    return [c.start] + [s.after for s in c.steps]


def write(tmp_path: Path, frames, fmt: str, name: str = "demo") -> Path:
    p = tmp_path / f"{name}.{fmt}"
    p.write_bytes(write_demo(frames, fmt, D if fmt in ("json", "npz") else None))
    return p


def run(*argv: str) -> int:
    return main(["learn", *argv])


@pytest.mark.parametrize("knot, fmt", [("overhand", "csv"), ("overhand", "npy"), ("figure-eight", "npz"),
                                       ("slipknot", "json")])
def test_learns_the_knot_from_a_noisy_demonstration(tmp_path, knot, fmt, capsys):
    demo = write(tmp_path, noisy(knot, 0.001, 7), fmt)
    out = tmp_path / "learned.knot"
    assert run(str(demo), "-o", str(out), "--diameter", str(D)) == 0
    assert main(["check", str(out)]) == 0
    states = replay(out.read_text())
    assert states[-1] == goal(knot)  # the recipe's goal
    assert states == clean(knot).distinct_states()  # it re-plays its demonstration
    assert "-> " in capsys.readouterr().out


@settings(max_examples=8, deadline=None)
@given(st.sampled_from(KNOTS), st.floats(0.0, 0.002), st.integers(0, 2**16))
def test_noise_up_to_a_third_of_the_diameter_changes_nothing(knot, sigma, seed):
    learned = learn(read_demo("d.npy", write_demo(noisy(knot, sigma, seed), "npy")), diameter=D)
    assert replay(learned.text) == clean(knot).distinct_states()
    assert learned.final == goal(knot)


def _params(learned):
    return [s.params for s in learned.steps]


def test_parameters_are_the_demonstration_s_geometry():
    """KPO's object-level parameters: the same with or without noise, and what the
    clean frames show (the drawing crosses strands at 75-90 degrees)."""
    exact = learn(read_demo("d.npy", write_demo(clean("figure-eight").clean, "npy")), diameter=D)
    rough = learn(read_demo("d.npy", write_demo(noisy("figure-eight", 0.0015, 3), "npy")), diameter=D)
    assert [s.move.op for s in exact.steps] == ["CO_I", "CO_IV", "CO_IV", "CO_IV"]
    for a, b, st_ in zip(_params(exact), _params(rough), exact.steps):
        assert a.keys() == b.keys()
        assert abs(a["position"] - b["position"]) < 0.05
        if st_.move.op == "CO_IV":
            assert a["terminal"] == "E_r" and a["direction"] in ("over", "under")
            assert 70 <= a["argument"] <= 110 and abs(a["argument"] - b["argument"]) < 10
            assert 0 < a["length"] < 0.05 and abs(a["length"] - b["length"]) < 0.01
        else:
            assert 0 < a["size"] < 1 and abs(a["size"] - b["size"]) < 0.02


def test_parameters_are_written_into_the_steps():
    learned = learn(read_demo("d.npy", write_demo(noisy("overhand", 0.001, 1), "npy")), diameter=D)
    rep = check_text(learned.text, "<learned>")
    for written, st_ in zip(rep.recipes[0].steps, learned.steps):
        step, p = written.step, st_.params
        assert step.at == pytest.approx(p["position"], abs=0.005)
        if st_.move.op == "CO_IV":
            assert step.level == p["direction"]
            assert step.angle.unit == "deg" and step.angle.value == pytest.approx(p["argument"], abs=0.5)
            assert step.length.unit is None and step.length.value == pytest.approx(p["length"], abs=0.0005)
        else:
            assert step.size == pytest.approx(p["size"], abs=0.0005)


def _drop(knot: str, which: tuple[int, ...], seed: int = 5) -> list[np.ndarray]:
    """The noisy frames without those of the given states (as a camera that stalled)."""
    truth = clean(knot).distinct_states()
    gone = {truth[i] for i in which}
    return [f for f, s in zip(noisy(knot, 0.001, seed), clean(knot).states) if s not in gone]


@pytest.mark.parametrize("knot, which", [("overhand", (2,)), ("figure-eight", (2,)), ("figure-eight", (2, 3)),
                                         ("slipknot", (1, 3))])
def test_skipped_frames_are_explained_by_the_shortest_sequence(knot, which):
    learned = learn(read_demo("d.npy", write_demo(_drop(knot, which), "npy")), diameter=D)
    states = replay(learned.text)
    truth = clean(knot).distinct_states()
    observed = [h.state for h in learned.held]
    assert observed == [s for i, s in enumerate(truth) if i not in which]
    assert states[-1] == goal(knot)
    # shortest: each change takes as many steps as the shortest explanation (found here by
    # the search alone, not the planner)
    need = [explain(a, b, 3, use_planner=False).length for a, b in zip(observed, observed[1:])]
    assert [len([s for s in learned.steps if s.before == p.last]) for p in learned.held[:-1]] == need
    # where that is as long as the demonstration's own path, the frames pick its states
    k = 0
    for a, n in zip(observed, need):
        i = truth.index(a)
        if truth.index(observed[observed.index(a) + 1]) - i == n:
            assert states[k:k + n + 1] == truth[i:i + n + 1]
        k += n
    assert states[k] == observed[-1]


@pytest.mark.parametrize("knot, which, moves", [("figure-eight", (2, 3), 3), ("slipknot", (1,), 1),
                                                ("slipknot", (3,), 2)])
def test_skipped_states_need_these_moves(knot, which, moves):
    learned = learn(read_demo("d.npy", write_demo(_drop(knot, which), "npy")), diameter=D)
    parts = [s.part for s in learned.steps]
    assert sorted({p[1] for p in parts} - {1}) == ([moves] if moves > 1 else [])
    if moves == 1:  # the slipknot's loop and first crossing come from one bight: CO_II
        assert learned.steps[0].move.op == "CO_II" and learned.steps[0].text.startswith("move r over r")


def test_a_teleport_is_refused_with_the_frame_and_both_states(tmp_path, capsys):
    f8 = noisy("figure-eight", 0.001, 2)
    oh = noisy("overhand", 0.001, 3)
    frames = f8[:180] + oh[-20:]  # the rope jumps to another knot at frame 180
    demo = write(tmp_path, frames, "csv")
    out = tmp_path / "learned.knot"
    assert run(str(demo), "-o", str(out), "--diameter", str(D)) == 1
    assert not out.exists()
    err = capsys.readouterr().err
    before = clean("figure-eight").states[179]  # the state the rope was in
    assert "error[L020]: frame 180:" in err
    assert f"`{before}`" in err and f"`{goal('overhand')}`" in err
    assert f"{demo}:{1 + 180 * 160 + 1}:1:" in err  # the frame's first row
    assert run(str(demo), "-o", str(out), "--diameter", str(D), "--json") == 1
    rep = json.loads(capsys.readouterr().out)
    assert rep["ok"] is False and rep["errors"][0]["code"] == "L020" and rep["recipe"] is None


def test_the_bound_on_moves_decides(tmp_path, capsys):
    """A straight rope that jumps to the overhand knot: 3 moves (the planner proves it)."""
    frames = noisy("overhand", 0.001, 3)
    jump = frames[:20] + frames[-20:]
    demo = write(tmp_path, jump, "npy")
    out = tmp_path / "learned.knot"
    assert run(str(demo), "-o", str(out), "--diameter", str(D), "--max-moves", "2") == 1
    err = capsys.readouterr().err
    assert "error[L020]: frame 20:" in err and "has 3 moves" in err
    assert run(str(demo), "-o", str(out), "--diameter", str(D)) == 0
    states = replay(out.read_text())
    assert len(states) == 4 and states[-1] == goal("overhand")


def test_non_realizable_frames_are_reported(tmp_path, capsys):
    frames = noisy("overhand", 0.001, 4)
    for k in (40, 41, 120):
        frames[k] = np.array([[0, 0, 0], [0.3, 0, 0], [0.3, 0.2, 0], [0.15, 0.2, 0], [0.15, -0.2, 0]], float)
    demo = write(tmp_path, frames, "csv")
    out = tmp_path / "learned.knot"
    out.write_text("keep me\n")
    assert run(str(demo), "-o", str(out)) == 1
    assert out.read_text() == "keep me\n"  # nothing written, nothing clobbered
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if "error[" in ln]
    assert len(lines) == 3 and all("error[L003]" in ln and "meet in 3D" in ln for ln in lines)
    row = 1 + sum(len(f) for f in frames[:40]) + 1
    assert lines[0].startswith(f"{demo}:{row}:1: error[L003]: frame 40:")
    assert "frame 120:" in lines[2]


def test_malformed_rows_are_located(tmp_path, capsys):
    demo = write(tmp_path, noisy("overhand", 0.001, 4)[:30], "csv")
    rows = demo.read_text().splitlines()
    rows[500] = rows[500].replace(",", ",x", 1)
    rows[900] = ",".join(rows[900].split(",")[:3])
    demo.write_text("\n".join(rows) + "\n")
    out = tmp_path / "learned.knot"
    assert run(str(demo), "-o", str(out)) == 1
    assert not out.exists()
    err = capsys.readouterr().err
    assert f"{demo}:501:" in err and "is not a number" in err
    assert f"{demo}:901:1: error[L001]: expected 4 fields, found 3" in err


def test_json_report(tmp_path, capsys):
    demo = write(tmp_path, noisy("overhand", 0.001, 9), "json")
    out = tmp_path / "learned.knot"
    assert run(str(demo), "-o", str(out), "--json") == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["ok"] is True and rep["errors"] == [] and rep["diameter"] == D  # from the file
    assert [s["state"] for s in rep["states"]] == [s.text for s in clean("overhand").distinct_states()]
    assert [s["op"] for s in rep["steps"]] == ["CO_I", "CO_IV", "CO_IV"]
    assert [s["skill"] for s in rep["steps"]] == ["loop production", "rope moving", "rope moving"]
    cross = rep["steps"][1]["parameters"]
    assert set(cross) == {"terminal", "segment", "position", "direction", "argument", "length"}
    assert rep["goal"] == goal("overhand").text and rep["recipe"] == str(out)
    assert out.read_text().count("expect ") == 3


def test_stays_unknotted(tmp_path, capsys):
    frames = [clean("overhand").clean[0]] * 10
    out = tmp_path / "learned.knot"
    assert run(str(write(tmp_path, frames, "npy")), "-o", str(out), "--diameter", str(D)) == 0
    assert replay(out.read_text()) == [goal("overhand").unknot()]


def test_nothing_held(tmp_path, capsys):
    demo = write(tmp_path, noisy("overhand", 0.001, 4)[:4], "npy")
    assert run(str(demo), "-o", str(tmp_path / "x.knot"), "--min-frames", "5") == 1
    assert "error[L010]" in capsys.readouterr().err


def test_usage_errors(tmp_path, capsys):
    demo = write(tmp_path, noisy("overhand", 0.001, 4)[:5], "npy")
    with pytest.raises(SystemExit) as e:
        run(str(demo), "-o", "x.knot", "--min-frames", "0")
    assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        run(str(demo), "-o", "x.knot", "--diameter", "-1")
    assert e.value.code == 2
    assert run(str(demo), "-o", "-", "--json") == 2
    assert run(str(tmp_path / "missing.csv"), "-o", "x.knot") == 2


def test_deterministic_output(tmp_path):
    demo = write(tmp_path, _drop("slipknot", (2,)), "npz")
    texts = []
    for seed in ("0", "12345"):
        out = tmp_path / f"out{seed}.knot"
        env = dict(os.environ, PYTHONHASHSEED=seed)
        r = subprocess.run([sys.executable, "-m", "knotlang", "learn", str(demo), "-o", str(out)],
                           env=env, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        texts.append(out.read_text())
    assert texts[0] == texts[1]


@pytest.mark.xfail(strict=True, reason="follow-the-leader demonstrations slide their crossings along the rope "
                   "(measured tails of 1-2 cm, a loop of half the rope), which the IR's own layout cannot match: "
                   "I100 at the first Cross move; the learned slipknot fails at step 4 even without parameters. "
                   "Stop-motion demonstrations of the IR round-trip: tests/test_learn_from_ir.py (issue 10 notes)")
def test_learned_recipes_compile_for_every_backend(tmp_path):
    """Once `knotc compile` lands: every learned recipe compiles for every backend."""
    pytest.importorskip("knotlang.cli.compile_cmd")
    if "compile" not in COMMANDS:
        pytest.skip("knotc compile is not registered yet")
    from knotlang.backends.base import available

    for knot in KNOTS:
        out = tmp_path / f"{knot}.knot"
        assert run(str(write(tmp_path, noisy(knot, 0.001, 11), "npy", knot)), "-o", str(out),
                   "--diameter", str(D)) == 0
        for backend in available():
            assert main(["compile", str(out), "--backend", backend, "-o", str(tmp_path / f"{knot}.{backend}.json")]) == 0


def test_standard_input_and_name(tmp_path, monkeypatch, capsys):
    import io

    data = write_demo(noisy("overhand", 0.001, 8), "csv")
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data)))
    out = tmp_path / "learned.knot"
    assert run("-", "-o", str(out), "--diameter", str(D), "--name", "my knot 2") == 0
    text = out.read_text()
    assert 'knot my_knot_2 "Learned from standard input"' in text
    assert replay(text)[-1] == goal("overhand")
