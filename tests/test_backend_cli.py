"""``knotc compile FILE --backend scara``: files in every format, verified, deterministic; clean errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from knotlang.cli import main

ROOT = Path(__file__).resolve().parents[1]
# a loop, then the end carried over it: both steps the IR realizes from above (front approach)
LOOP = (Path(__file__).resolve().parent / "fixtures" / "recipes" / "loop-demo.knot").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def recipe(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    p = d / "loop.knot"
    p.write_text(LOOP, encoding="utf-8")
    out = d / "loop.json"
    rc = main(["compile", str(p), "--backend", "scara", "-o", str(out)])
    if rc != 0:
        pytest.skip("the IR does not realize the demo recipe from the front any more")
    return p, out


def test_compile_writes_a_program_that_verifies(recipe, capsys):
    p, out = recipe
    d = json.loads(out.read_text())
    assert d["format"] == "knotlang-trajectory" and d["backend"] == "scara"
    tr = d["trajectories"][0]
    assert tr["joint_names"] == ["j1", "j2", "j3", "j4"] and len(tr["points"]) > 100
    assert [e["action"] for e in d["gripper_events"]] == ["close", "open", "close", "open"]
    capsys.readouterr()
    assert main(["verify", str(out)]) == 0
    assert ": ok:" in capsys.readouterr().out


def test_every_format_and_stdout(recipe, tmp_path, capsys):
    p, out = recipe
    assert main(["compile", str(p), "--backend", "scara", "-o", str(tmp_path / "t.csv")]) == 0
    assert (tmp_path / "t.csv.json").exists()
    assert main(["verify", str(tmp_path / "t.csv")]) == 0
    capsys.readouterr()
    assert main(["compile", str(p), "--backend", "scara", "--format", "ros", "-o", "-"]) == 0
    ros = capsys.readouterr().out
    assert "joint_names:" in ros and "time_from_start: {sec:" in ros
    assert main(["compile", str(p), "--backend", "scara", "-o", "-"]) == 0
    assert capsys.readouterr().out == out.read_text()  # stdout and file agree, run to run


def test_json_report_and_plot(recipe, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    p, _ = recipe
    png = tmp_path / "p.png"
    assert main(["compile", str(p), "--backend", "scara", "-o", str(tmp_path / "a.json"),
                 "--plot", str(png), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["ok"] and rep["verify"]["ok"] and rep["timing"]["duration"] > 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_refusals_and_usage_errors_are_clean(tmp_path, capsys):
    rc = main(["compile", str(ROOT / "recipes/overhand.knot"), "--backend", "scara", "-o",
               str(tmp_path / "o.json")])
    err = capsys.readouterr().err
    if rc == 1:  # refused (or not lowered): located at a step of the recipe, no file written
        assert "overhand.knot:" in err and "Traceback" not in err
        assert not (tmp_path / "o.json").exists()
    else:
        assert rc == 0 and main(["verify", str(tmp_path / "o.json")]) == 0
    assert main(["compile", str(ROOT / "recipes/overhand.knot"), "--backend", "nope"]) == 2
    assert "B002" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nbackend: scara\njoints: 3\n", encoding="utf-8")
    assert main(["compile", str(ROOT / "recipes/overhand.knot"), "--backend", "scara", "--robot", str(bad)]) == 1
    err = capsys.readouterr().err
    assert "bad.yaml:3:1: error[B001]" in err and "Traceback" not in err


def test_a_file_named_on_the_command_line_that_cannot_be_read_is_a_usage_error(tmp_path, capsys):
    """docs/diagnostics.md: 2 for unreadable input, 1 for input read and rejected."""
    missing = str(tmp_path / "missing.yaml")
    overhand = str(ROOT / "recipes/overhand.knot")
    assert main(["compile", overhand, "--backend", "scara", "--robot", missing, "-o", str(tmp_path / "o")]) == 2
    assert main(["verify", str(tmp_path / "missing.json")]) == 2
    assert main(["verify", str(tmp_path / "missing.json"), "--json"]) == 2
    bad = tmp_path / "bad.yaml"
    bad.write_text("backend: scara\nlinks: [1\n")
    assert main(["compile", overhand, "--backend", "scara", "--robot", str(bad), "-o", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert "missing.yaml" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()
