"""``knotc compile --emit ir`` and ``knotc ir check``: exit codes, outputs, located messages."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from knotlang.cli import main

ROOT = Path(__file__).resolve().parents[1]
OVERHAND = str(ROOT / "recipes" / "overhand.knot")

TWO = """knot a { steps { loop r sign - first over as A } }
knot b { steps { loop r sign + first over as A } }
"""

CLAMPED_END_MOVED = """knot k {
  rope r length 0.8 m diameter 6 mm
  fix r.E_l clamp
  steps {
    move r.E_l over r sign +
  }
}
"""


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def overhand_ir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ir") / "overhand.ir.yaml"
    assert main(["compile", OVERHAND, "-o", str(out)]) == 0
    return out


def test_compile_writes_the_ir_file(overhand_ir):
    text = overhand_ir.read_text()
    assert "format: knotlang-ir" in text and "version: 1" in text
    assert not [p for p in overhand_ir.parent.iterdir() if p.name.endswith(".tmp")]


def test_compile_to_stdout_in_json(capsys, overhand_ir):
    code, out, err = run(capsys, "compile", OVERHAND, "--emit", "ir", "-o", "-", "--format", "json")
    assert code == 0 and err == ""
    d = json.loads(out)
    assert d["version"] == 1 and len(d["steps"]) == 4  # three moves and the tightening
    assert [s["kind"] for s in d["steps"]] == ["move", "move", "move", "tighten"]


def test_ir_check_accepts_a_compiled_file(capsys, overhand_ir):
    code, out, err = run(capsys, "ir", "check", str(overhand_ir))
    assert code == 0 and out.strip() == f"{overhand_ir}: ok"
    code, out, _ = run(capsys, "ir", "check", "--json", "--shallow", str(overhand_ir))
    assert code == 0 and json.loads(out) == {"files": [{"path": str(overhand_ir), "ok": True,
                                                       "diagnostics": []}], "errors": 0}


def test_ir_check_rejects_and_locates(capsys, overhand_ir, tmp_path):
    bad = tmp_path / "bad.yaml"
    lines = overhand_ir.read_text().splitlines()
    at = next(i for i, line in enumerate(lines) if line.strip().startswith("fraction:"))
    lines[at] = lines[at].split(":")[0] + ": 1.75"
    bad.write_text("\n".join(lines) + "\n")
    code, out, err = run(capsys, "ir", "check", str(bad))
    assert code == 1
    assert f"{bad}:{at + 1}:" in err and "error[I021]" in err and "1.75 is outside [0, 1]" in err


def test_ir_check_unreadable_is_a_usage_error(capsys, tmp_path):
    code, _, err = run(capsys, "ir", "check", str(tmp_path / "missing.yaml"))
    assert code == 2 and "cannot read" in err


def test_compile_rejects_a_bad_recipe(capsys, tmp_path):
    src = tmp_path / "bad.knot"
    src.write_text("knot k { steps { loop r sign - first over as A\n")
    out = tmp_path / "o.yaml"
    code, _, err = run(capsys, "compile", str(src), "-o", str(out))
    assert code == 1 and f"{src}:" in err and not out.exists()


def test_compile_refuses_to_move_a_clamped_end(capsys, tmp_path):
    src = tmp_path / "k.knot"
    src.write_text(CLAMPED_END_MOVED)
    out = tmp_path / "o.yaml"
    code, _, err = run(capsys, "compile", str(src), "-o", str(out))
    assert code == 1 and not out.exists()
    # the recipe checker may already refuse it (K052); lowering refuses it in any case (I101)
    assert (f"{src}:5:5: error[I101]" in err or "error[K052]" in err) and "r.E_l" in err


def test_compile_json_report(capsys, tmp_path):
    src = tmp_path / "k.knot"
    src.write_text(CLAMPED_END_MOVED)
    code, out, _ = run(capsys, "compile", str(src), "-o", str(tmp_path / "o.yaml"), "--json")
    rep = json.loads(out)
    assert code == 1 and rep["ok"] is False and rep["diagnostics"][0]["code"] in ("I101", "K052")
    assert rep["diagnostics"][0]["line"] == 5


def test_several_knots_need_recipe(capsys, tmp_path):
    src = tmp_path / "two.knot"
    src.write_text(TWO)
    code, _, err = run(capsys, "compile", str(src), "-o", str(tmp_path / "o.yaml"))
    assert code == 2 and "--recipe" in err
    code, _, err = run(capsys, "compile", str(src), "--recipe", "c", "-o", str(tmp_path / "o.yaml"))
    assert code == 2 and "no knot `c`" in err


def test_usage_errors(capsys, tmp_path):
    assert run(capsys, "compile", OVERHAND, "--json")[0] == 2  # the report and the IR both on stdout
    assert run(capsys, "compile", OVERHAND, "--format", "csv", "-o", str(tmp_path / "x"))[0] == 2
    assert run(capsys, "compile", OVERHAND, "--lift-height", "0", "-o", str(tmp_path / "x"))[0] == 2


def test_lift_height_reaches_the_paths(capsys, tmp_path):
    out = tmp_path / "o.json"
    assert run(capsys, "compile", OVERHAND, "--lift-height", "0.05", "--format", "json", "-o", str(out))[0] == 0
    d = json.loads(out.read_text())
    assert d["lift_height"] == 0.05
    for st in d["steps"]:
        if st["path"]:
            assert st["path"]["lift_height"] == 0.05 and st["path"]["clearance"] >= 0.05 - 1e-9


def test_compile_from_stdin():
    text = Path(OVERHAND).read_text()
    r = subprocess.run([sys.executable, "-m", "knotlang", "compile", "-", "--format", "json"], input=text,
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["recipe"]["file"] == "<stdin>"


def test_compile_does_not_write_ir_its_own_validator_rejects(capsys, tmp_path, monkeypatch):
    # a compiler bug (IR the validator rejects) is reported, located on the recipe, not written
    from knotlang.diagnostics import Diagnostic
    from knotlang.ir import validate as V

    monkeypatch.setattr(V, "validate", lambda data, deep=True: [Diagnostic("I002", "steps[0].x: bad")])
    out = tmp_path / "o.yaml"
    code, _, err = run(capsys, "compile", OVERHAND, "-o", str(out))
    assert code == 1 and not out.exists()
    assert "error[I199]" in err and "steps[0].x: bad" in err and "Traceback" not in err


def test_an_end_without_rope_enough_is_refused_saying_how_much_it_has(capsys, tmp_path):
    # the overhand on a 0.35 m rope: after the loop the end has 6 cm, too little to cross the loop
    src = tmp_path / "short.knot"
    src.write_text((ROOT / "recipes" / "overhand.knot").read_text(encoding="utf-8")
                   .replace("rope r length 0.8 m", "rope r length 0.35 m"), encoding="utf-8")
    out = tmp_path / "o.yaml"
    code, _, err = run(capsys, "compile", str(src), "-o", str(out))
    assert code == 1 and not out.exists()
    head = err.splitlines()[0]
    assert "error[I100]: step 2 (CO_IV)" in head
    rope, gap = (float(x) for x in re.search(r"the end has ([\d.]+) m of rope past its last crossing, and "
                                             r"the segment it must cross lies ([\d.]+) m from there", head).groups())
    assert rope < gap + 0.06 and 0.0 < rope < 0.35
    assert "hint: the steps before used the end's rope up" in err and "`at`" in err


SHORT_HITCH = """knot short_hitch "Short hitch" {
  rope r length 1.2 m diameter 6 mm
  rod rod length 0.21 m diameter 20 mm
  fix r.E_l clamp
  steps {
    move r.E_r under rod sign + as under_rod
    move r.E_r over rod.E_l -> under_rod sign + as over_rod
    move r.E_r over r.E_l -> under_rod sign + as cross1
    move r.E_r under cross1.under -> under_rod sign +
  }
}
"""


def test_a_short_end_refusal_says_what_each_earlier_carry_left_it():
    """The first half hitch of recipes/two-half-hitches.knot: the tuck (step 4) finds the end short,
    and the hint says how much rope past its new crossing each earlier carry of that end left,
    so the user knows which step to give a `length` (the last figure is the one the message
    measures: the same layout)."""
    from knotlang.ir.lower import LoweringError, Options, lower
    from knotlang.recipe import check_text

    (checked,) = check_text(SHORT_HITCH, "short.knot").recipes
    with pytest.raises(LoweringError) as e:
        lower(checked, "short.knot", SHORT_HITCH, Options(drags=100))
    (d,) = e.value.diagnostics
    step = int(re.search(r"step (\d) \(CO_IV\) cannot be done", d.message).group(1))  # 4 here
    assert step >= 2 and d.line == 5 + step
    has = float(re.search(r"the end has ([\d.]+) m of rope past its last crossing", d.message).group(1))
    kept = re.search(r"past its new crossing it kept (.*?\)):", d.hint).group(1)
    pairs = [(int(n), float(m)) for m, n in re.findall(r"([\d.]+) m after step (\d)", kept)]
    assert [n for n, _ in pairs] == list(range(1, step))  # every earlier carry of r.E_r, in order
    assert all(0.0 < m < 1.2 for _, m in pairs)
    assert abs(pairs[-1][1] - has) <= 0.005


def test_an_end_with_no_way_across_is_refused_saying_why_each_was_left_out(capsys, tmp_path):
    """The end has rope enough, but every way across was left out before any carry was made:
    the diagnostic counts why, most common first (here the step asks for 0.45 m past the
    crossing, which lands the end past the loop it must be laid into)."""
    src = tmp_path / "long.knot"
    src.write_text((ROOT / "recipes" / "overhand.knot").read_text(encoding="utf-8")
                   .replace("move r.E_r over A.over -> A as B", "move r.E_r over A.over -> A length 0.45 m as B"),
                   encoding="utf-8")
    out = tmp_path / "o.yaml"
    code, _, err = run(capsys, "compile", str(src), "-o", str(out))
    assert code == 1 and not out.exists()
    head = err.splitlines()[0]
    assert "error[I100]: step 2 (CO_IV)" in head and "the end has" not in head
    why = head.split("no carry of the end was made: ", 1)[1]
    counts = [int(m) for m in re.findall(r"(?:^|, )(\d+) ", why)]
    assert counts and counts == sorted(counts, reverse=True)
    assert "face beyond the strand too small" in why.split(", ")[0]
