"""``knotc graph`` and ``knotc plan``: JSON shapes, bounds, files, exit codes, and
byte-identical output under any PYTHONHASHSEED."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import networkx as nx
import pytest

from knotlang.cli import main

SLIPKNOT = "E_l - C1l- - C2u- - C3u+ - C4l+ - C5u+ - C3l+ - C2l- - C1u- - C4u+ - C5l+ - E_r"
OVERHAND = "E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r"
NOT_A_ROPE = "E_l - C1u+ - C2u+ - C1l+ - C2l+ - E_r"


def run(capsys, *argv) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_graph_json_figures(capsys):
    code, out, _ = run(capsys, "graph", SLIPKNOT, "--json")
    d = json.loads(out)
    assert code == 0
    assert (d["states"], d["transitions"]) == (17, 47)
    assert set(d) == {"state", "states", "transitions", "seconds"}
    code, out, _ = run(capsys, "graph", SLIPKNOT, "--arrange", "--json")
    assert (json.loads(out)["states"], json.loads(out)["transitions"]) == (25, 79)


def test_graph_bounded_reports_complete_and_partial_figures(capsys):
    code, out, err = run(capsys, "graph", SLIPKNOT, "--json", "--max-states", "5")
    d = json.loads(out)
    assert code == 0 and d["complete"] is False and d["states"] <= 5
    assert "stopped by --max-states 5" in err and "partial" in err
    code, out, err = run(capsys, "graph", SLIPKNOT, "--json", "--max-states", "1000")
    assert json.loads(out)["complete"] is True and err == ""


def test_graph_batch_and_bad_words(capsys):
    code, out, err = run(capsys, "graph", SLIPKNOT, NOT_A_ROPE, OVERHAND, "--json")
    lines = [json.loads(x) for x in out.splitlines()]
    assert code == 1 and len(lines) == 3
    assert lines[1]["states"] is None and lines[1]["errors"][0]["code"] == "S007"
    assert lines[2]["states"] == 6
    code, out, err = run(capsys, "graph", NOT_A_ROPE)
    assert code == 1 and "error[S007]" in err and "Traceback" not in err


@pytest.mark.parametrize("ext", ["graphml", "dot", "json"])
def test_graph_files(capsys, tmp_path, ext):
    path = tmp_path / f"slip.{ext}"
    code, out, _ = run(capsys, "graph", SLIPKNOT, "-o", str(path))
    assert code == 0 and path.exists()
    text = path.read_text(encoding="utf-8")
    if ext == "graphml":
        g = nx.parse_graphml(text)
        assert (g.number_of_nodes(), g.number_of_edges()) == (17, 47)
    elif ext == "json":
        assert len(json.loads(text)["transitions"]) == 47
    else:
        assert text.count(" -> ") == 47
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temp file left


def test_graph_usage_errors(capsys, tmp_path):
    for argv in (["graph", SLIPKNOT, "-o", str(tmp_path / "x.png")],
                 ["graph", SLIPKNOT, OVERHAND, "-o", str(tmp_path / "x.json")],
                 ["graph", SLIPKNOT, "--max-states", "0"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
    code, _, err = run(capsys, "graph", SLIPKNOT, "-o", str(tmp_path / "no" / "x.json"))
    assert code == 2 and "cannot write" in err


def test_plan_tying_json(capsys):
    code, out, _ = run(capsys, "plan", OVERHAND, "--json")
    d = json.loads(out)
    assert code == 0
    assert (d["kind"], d["from"], d["to"], d["transitions"]) == ("tying", "E_l - E_r", OVERHAND, 3)
    assert d["minimal"] is True and d["selection"]["robot"] == "scara"
    steps = d["plan"]
    assert steps[0]["before"] == "E_l - E_r" and steps[-1]["after"] == OVERHAND
    assert all(s["op"].startswith("CO_") for s in steps)
    assert all(a["after"] == b["before"] for a, b in zip(steps, steps[1:]))
    assert all("action" in s for s in steps)  # chosen by the selector (N_r)


def test_plan_untying_general_and_no_select(capsys):
    code, out, _ = run(capsys, "plan", SLIPKNOT, "E_l - E_r", "--json", "--no-select")
    d = json.loads(out)
    assert d["kind"] == "untying" and d["transitions"] == 3 and d["selection"] is None
    code, out, _ = run(capsys, "plan", SLIPKNOT, OVERHAND, "--json")
    d = json.loads(out)
    assert d["kind"] == "general" and d["transitions"] == 5 and d["minimal"] is True
    code, out, _ = run(capsys, "plan", SLIPKNOT, "--method", "iterative")
    assert code == 0 and "tying plan: 3 transitions" in out


def test_plan_errors(capsys):
    code, out, err = run(capsys, "plan", NOT_A_ROPE)
    assert code == 1 and "error[S007]" in err
    code, out, err = run(capsys, "plan", OVERHAND, "--robot", "no-such-robot")
    assert code == 2 and "--robot" in err  # a usage error, as for every command
    with pytest.raises(SystemExit) as exc:
        main(["plan", "E_l - E_r", OVERHAND, SLIPKNOT])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        main(["plan", OVERHAND, "--method", "iterative", "--arrange"])
    assert exc.value.code == 2


def _run_seeded(seed: str, *argv: str) -> bytes:
    env = {**os.environ, "PYTHONHASHSEED": seed}
    out = subprocess.run([sys.executable, "-m", "knotlang", *argv], env=env, capture_output=True,
                         check=True).stdout
    return re.sub(rb'"seconds": [0-9.e-]+', b'"seconds": 0', out)


def test_output_bytes_do_not_depend_on_the_hash_seed(tmp_path):
    for argv in (["graph", SLIPKNOT, OVERHAND, "--arrange", "--json"],
                 ["plan", SLIPKNOT, "--json", "--all"],
                 ["plan", SLIPKNOT, OVERHAND, "--json"]):
        assert _run_seeded("1", *argv) == _run_seeded("12345", *argv)
    files = []
    for seed in ("2", "999"):
        path = tmp_path / f"g{seed}.graphml"
        _run_seeded(seed, "graph", SLIPKNOT, "--arrange", "-o", str(path))
        files.append(path.read_bytes())
    assert files[0] == files[1]


def test_plan_to_the_same_state_is_empty(capsys):
    code, out, _ = run(capsys, "plan", OVERHAND, OVERHAND, "--json")
    d = json.loads(out)
    assert code == 0 and d["kind"] == "none" and d["transitions"] == 0 and d["plan"] == []
    code, out, _ = run(capsys, "plan", "E_l - E_r")
    assert code == 0 and "no moves needed" in out


def test_a_robot_with_a_clamped_end_gets_the_shortest_plan_that_keeps_it_still(tmp_path, capsys):
    robot = tmp_path / "clamp.yaml"
    robot.write_text("preset: scara\nfixed_ends:\n  r.E_l: clamp\n")
    eight = "E_l - C1u+ - C2l+ - C3u- - C4l- - C2u+ - C1l+ - C4u- - C3l- - E_r"
    code, out, _ = run(capsys, "plan", eight, "--robot", str(robot), "--json")
    d = json.loads(out)
    assert code == 0 and d["transitions"] == 4 and d["selection"]["still"] == ["r.E_l"]
    assert d["selection"]["minimal_moves"] == 3 and d["selection"]["realized"] > 0
    assert all(s.get("end") != "E_l" for s in d["plan"])


def test_a_robot_that_is_neither_preset_nor_file_is_a_usage_error(tmp_path, capsys):
    code, _, err = run(capsys, "plan", OVERHAND, "--robot", str(tmp_path / "missing.yaml"))
    assert code == 2 and "neither a preset" in err and "Traceback" not in err
    bad = tmp_path / "bad.yaml"
    bad.write_text("preset: scara\nhands: many\n")
    code, _, err = run(capsys, "plan", OVERHAND, "--robot", str(bad))
    assert code == 1 and str(bad) in err and "Traceback" not in err


def test_json_of_an_undecodable_argument_is_valid_utf8():
    """A word given with bytes that are not UTF-8 (argv keeps them as lone surrogates) still
    gets a JSON line any parser reads, with its error."""
    word = b"E_l - \xff - E_r".decode("utf-8", "surrogateescape")
    out = subprocess.run([sys.executable, "-m", "knotlang", "graph", "--json", os.fsencode(word)],
                         capture_output=True, check=False)
    assert out.returncode == 1
    doc = json.loads(out.stdout.decode("utf-8"))
    assert doc["errors"][0]["code"] == "S001"


def test_graph_workers_drop_to_one_on_a_busy_machine(monkeypatch):
    from knotlang.plan import graph

    monkeypatch.setattr(graph.os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    monkeypatch.setattr(graph.os, "getloadavg", lambda: (0.5, 0.5, 0.5))
    assert graph.default_jobs() == 2
    monkeypatch.setattr(graph.os, "getloadavg", lambda: (4.5, 4.0, 3.0))
    assert graph.default_jobs() == 1
